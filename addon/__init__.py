"""The add-on: registry-driven properties, operators and UI. Registering adds types only, never data.

Importing this package loads nothing else, so ``addon.registry`` and the recipes' declarations can be read
without bpy (the CLI, tests and tools). ``load()`` is the one way in: it imports the declarations and returns the
registry; ``register()`` registers the Blender side (properties, operators, UI, the recipes' tools) from the
recipe catalogue (``addon/catalogue.py``: plain data cached in the extension's user folder), importing no
declaration. A recipe's declaration and its implementation (``addon/impl``) are imported when it is first used.
"""


def load():
    """The registry, filled with every recipe's declaration (importing them needs no bpy)."""
    from . import recipes, registry

    recipes.load()  # importing the declarations fills the registry
    return registry


def _modules():
    from . import operators, preferences, properties, ui

    return (preferences, properties, operators, ui)


def register():
    from . import catalogue

    with catalogue.hold():  # the recipes as plain data, read once: no declaration is imported to register
        for module in _modules():
            module.register()


def unregister():
    for module in reversed(_modules()):
        module.unregister()
