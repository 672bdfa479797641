"""Run in a fresh process without the add-on: open .blend files and render each in the given engines.

    python tests/render_saved_file.py OUTDIR FILE=eevee,cycles [FILE=cycles ...]
    python tests/render_saved_file.py OUTDIR -          the jobs come on standard input, a line each, until it ends

Writes OUTDIR/reopened_<file stem>_<engine>.<the file's own image format extension>. With ``-`` a test can hand
over each file as soon as it is saved, so this process renders one while the test builds the next.
"""

import os
import pathlib
import sys
import tempfile
import time

# An empty user folder: no extension installed, so nothing of the add-on can help the file render.
os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="urp_clean_user_")

import bpy  # noqa: E402
import addon_utils  # noqa: E402  (importable once bpy is)
import helpers  # noqa: E402  (this folder is on sys.path: the script runs from it)

out_dir, *jobs = sys.argv[1:]
for job in (line.strip() for line in sys.stdin if line.strip()) if jobs == ["-"] else jobs:
    blend, _, engines = job.partition("=")
    bpy.ops.wm.open_mainfile(filepath=blend)
    enabled = [m.__name__ for m in addon_utils.modules() if addon_utils.check(m.__name__)[1]]
    assert not any("urp" in name for name in enabled), enabled
    assert not hasattr(bpy.types.Scene, "urp")
    scene = bpy.context.scene
    ext = {"PNG": "png", "OPEN_EXR": "exr"}[scene.render.image_settings.file_format]
    seconds = []
    for engine in engines.split(","):
        scene.render.engine = helpers.ENGINES[engine]
        scene.render.filepath = os.path.join(out_dir, f"reopened_{pathlib.Path(blend).stem}_{engine}.{ext}")
        start = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        seconds.append(f"{engine} {time.perf_counter() - start:.1f} s")
    print("RENDERED", blend, engines, f"({', '.join(seconds)})", flush=True)
