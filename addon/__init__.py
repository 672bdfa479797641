"""The add-on: registry-driven properties, operators and UI. Registering adds types only, never data.

Importing this package loads nothing else, so ``addon.registry`` and the recipes' declarations can be read
without bpy (the CLI, tests and tools). ``load()`` is the one way in: it imports the declarations and returns the
registry; ``register()`` registers the Blender side (preferences, ``Scene.urp``, the shared operators, the
sidebar, the recipes' tools) from the recipe catalogue (``addon/catalogue.py``: plain data cached in the
extension's user folder), importing no declaration and not the registry. A recipe's own classes (its settings
group and Apply operator) are registered when it is first used (``ui.load``; in a background Blender at once),
its declaration and its implementation (``addon/impl``) imported when it is first used.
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

    catalogue.start()  # the recipes as plain data, read once: no declaration is imported to register
    for module in _modules():
        module.register()


def unregister():
    from . import catalogue

    for module in reversed(_modules()):
        module.unregister()
    catalogue.stop()
