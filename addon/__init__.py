"""The add-on: registry-driven properties, operators and UI. Registering adds types only, never data.

Importing this package loads nothing else, so ``addon.registry`` and the recipes' declarations can be read
without bpy (the CLI, tests and tools). ``load()`` is the one way in: it imports the declarations and returns the
registry; ``register()`` loads them and then the Blender side (properties, operators, UI, the recipes' tools).
A recipe's implementation (``addon/impl``) is imported when the recipe is first used.
"""


def load():
    """The registry, filled with every recipe's declaration (importing them needs no bpy)."""
    from . import recipes, registry  # noqa: F401  (importing the declarations fills the registry)

    return registry


def _modules():
    from . import operators, preferences, properties, ui

    return (preferences, properties, operators, ui)


def register():
    load()
    for module in _modules():
        module.register()


def unregister():
    for module in reversed(_modules()):
        module.unregister()
