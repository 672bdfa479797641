"""The add-on: registry-driven properties, operators and UI. Registering adds types only, never data.

Importing this package loads nothing else, so ``addon.registry`` and ``addon.recipes`` can be read without bpy
(the CLI, tests and tools); ``register()`` imports the Blender side.
"""


def _modules():
    from . import operators, properties, ui

    return (properties, operators, ui)


def register():
    for module in _modules():
        module.register()


def unregister():
    for module in reversed(_modules()):
        module.unregister()
