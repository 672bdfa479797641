"""Run in a fresh process without the add-on: open a .blend and render it in the given engines.

    python tests/render_saved_file.py FILE OUTDIR eevee cycles
"""

import os
import sys
import tempfile

# An empty user folder: no extension installed, so nothing of the add-on can help the file render.
os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="urp_clean_user_")

import bpy  # noqa: E402
import addon_utils  # noqa: E402  (importable once bpy is)
import helpers  # noqa: E402  (this folder is on sys.path: the script runs from it)

blend, out_dir, *engines = sys.argv[1:]
bpy.ops.wm.open_mainfile(filepath=blend)
enabled = [m.__name__ for m in addon_utils.modules() if addon_utils.check(m.__name__)[1]]
assert not any("urp" in name for name in enabled), enabled
assert not hasattr(bpy.types.Scene, "urp")
scene = bpy.context.scene
for engine in engines:
    scene.render.engine = helpers.ENGINES[engine]
    scene.render.filepath = os.path.join(out_dir, f"reopened_{engine}.exr")
    bpy.ops.render.render(write_still=True)
print("RENDERED", *engines)
