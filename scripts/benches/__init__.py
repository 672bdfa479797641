"""The bench behind ``scripts/bench.py``: ``framework`` (Figure, timing, Context), ``runner`` (finding the groups,
the command line, the output), ``bakes`` (the simulation bakes' figures) and ``groups`` (one module per group)."""
