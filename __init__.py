"""URP Cookbook: the recipes of Unity's Universal Render Pipeline cookbook, for EEVEE and Cycles.

The package root only hands over to ``addon``; importing it loads nothing else, so scripts can read the
recipe registry without registering any UI.
"""


def register():
    from .addon import register as _register

    _register()


def unregister():
    from .addon import unregister as _unregister

    _unregister()
