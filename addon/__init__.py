"""The add-on: registry-driven properties, operators and UI. Registering adds types only, never data."""

from . import operators, properties, ui

_modules = (properties, operators, ui)


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
