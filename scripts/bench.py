#!/usr/bin/env python3
"""Benchmarks. Each figure is printed next to an anchor measured in the same run, as a ratio, because
absolute times depend on the machine. Every time is the median of ``--repeat`` runs.

    python scripts/bench.py [--repeat N] [--only GROUP [GROUP ...]] [--recipe ID [ID ...]] [--json]
    python scripts/bench.py --list

Output: by default a table, one row per figure (label, value, anchor label, anchor value, ratio, sizes).
``--json`` writes one JSON object per figure and line instead (keys: group, name, value, unit, anchor,
anchor_value, ratio, sizes); ``ratio`` is null when the anchor took no measurable time. ``--list`` writes the
group names, one a line, without starting Blender. Only figures go to stdout: progress and everything Blender
prints go to stderr.

``--only`` runs just the named groups. ``--recipe`` limits the per-recipe figures to the named recipes (ids
from the add-on's registry): the rows of ``recipes`` and of ``post``, and the groups tied to a recipe (each
names its ids; ``--help`` shows them), which are skipped when none of theirs is named. Groups that measure
every recipe together (node_groups, enable, panel) run as they do without it.

The groups are the modules of scripts/benches/groups/, found there (one new file is a new group; that
package's docstring says what a module defines), each documenting its own figures and declaring its own options
(grass: ``--blades N``); ``--help`` prints them. scripts/benches/framework.py holds Figure, timing and Context,
scripts/benches/runner.py the discovery, this command line and the output.
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from benches.framework import Context, Figure, timing  # noqa: E402,F401  (for scripts that import the bench)
from benches.runner import discover, json_record, main, table_row  # noqa: E402,F401

if __name__ == "__main__":
    from _cli import run_main

    run_main(lambda: main(description=__doc__), "bench.py")
