"""The benchmark groups: every module here is one, found by the runner (no list to keep); its name is the module's.

A group module defines

    ORDER = 50                  where it runs: groups run by ORDER (the cheap ones first), then by name
    def run(ctx) -> list[Figure]:
                                its figures (``benches.framework``: Figure, timing, Context); it sets up the
                                state it needs itself (an empty file, the add-on enabled or not) and imports bpy
                                inside, so that --list and --help start no Blender

and may define

    RECIPES = ("recipe_id",)    the registry ids of the recipes it measures: with ``--recipe``, it runs only when
                                one of them is named, and ``ctx.wants(id)`` says which figures to measure (a group
                                with per-recipe rows and no RECIPES, like ``recipes``, asks ``ctx.wants`` alone)
    def options(parser): ...    its command-line options, added to its own argparse group; the values are in
                                ``ctx.options``
    def check(options) -> str | None:
                                an error in those values (printed, exit status 2)

Its docstring lists its figures: a first line with the sizes, then the figures (``--help`` prints it).
"""
