#!/usr/bin/env python3
"""Benchmarks. Each figure is printed next to an anchor measured in the same run, as a ratio, because
absolute times depend on the machine.

    python scripts/bench.py [--repeat N]

Figures:
  node groups, cold   building every recipe's node groups in an empty file
                      anchor: copying the same finished groups (Blender's own datablock copy)
  node groups, warm   building them again when they are current (the no-op path every apply takes)
                      anchor: the cold build
  enable add-on       enabling the installed extension (zip built and installed into a temporary user folder)
                      anchor: enabling the bundled Node Wrangler add-on
"""

from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _package  # noqa: E402

os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="urp_bench_user_"))


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def row(label, seconds, anchor_label, anchor_seconds):
    ratio = seconds / anchor_seconds if anchor_seconds > 0 else float("inf")
    print(f"{label:<22} {seconds * 1000:9.3f} ms   {anchor_label:<28} {anchor_seconds * 1000:9.3f} ms   "
          f"ratio {ratio:8.3f}")


def bench_node_groups(pkg, repeat):
    import bpy
    from importlib import import_module

    registry = import_module(f"{pkg.__name__}.addon.registry")
    builder = import_module(f"{pkg.__name__}.node_groups.builder")
    specs = [spec for r in registry.recipes() for spec in r.groups()]

    def cold():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        start = time.perf_counter()
        for spec in specs:
            builder.build(spec)
        return time.perf_counter() - start

    cold_times = [cold() for _ in range(repeat)]
    cold_s = statistics.median(cold_times)
    warm_s = timed(lambda: [builder.build(spec) for spec in specs], repeat)
    groups = [bpy.data.node_groups[spec.name] for spec in specs]
    copy_s = timed(lambda: [g.copy() for g in groups], repeat)
    print(f"{len(specs)} node groups, {sum(len(spec.nodes) for spec in specs)} nodes")
    row("node groups, cold", cold_s, "copy of the same groups", copy_s)
    row("node groups, warm", warm_s, "node groups, cold", cold_s)


def bench_enable(repeat):
    import addon_utils
    import bpy

    cli = pathlib.Path(bpy.utils.system_resource("SCRIPTS")) / "addons_core" / "bl_pkg" / "cli" / "blender_ext.py"
    out = tempfile.mkdtemp(prefix="urp_bench_dist_")
    subprocess.run([sys.executable, str(cli), "build", "--source-dir", str(_package.ROOT), "--output-dir", out],
                   check=True, capture_output=True)
    (zip_path,) = pathlib.Path(out).glob("urp_cookbook-*.zip")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default", enable_on_install=False)
    module = "bl_ext.user_default.urp_cookbook"

    def cycle(name):
        start = time.perf_counter()
        addon_utils.enable(name, default_set=True)
        took = time.perf_counter() - start
        addon_utils.disable(name, default_set=True)
        return took

    first = cycle(module)  # the first enable also imports the modules
    ours = statistics.median([cycle(module) for _ in range(repeat)])
    cycle("node_wrangler")
    anchor = statistics.median([cycle("node_wrangler") for _ in range(repeat)])
    row("enable add-on, first", first, "enable Node Wrangler", anchor)
    row("enable add-on, again", ours, "enable Node Wrangler", anchor)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="URP Cookbook benchmarks")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure (the median is printed)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    pkg = _package.load()
    bench_node_groups(pkg, args.repeat)
    bench_enable(args.repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
