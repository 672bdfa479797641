"""The recipes' Blender side: one module per chapter, imported when one of its recipes is first used.

Each module imports ``bpy`` and its chapter's declarations (``addon/recipes``), and maps each recipe id to its
``Hooks`` in ``HOOKS``; a module named by a recipe's ``tools`` holds its operators in ``TOOLS``. Nothing imports
these modules but ``Recipe.hooks`` and ``Recipe.operators`` (registry.py), so enabling the add-on loads only the
declarations and the tools.
"""
