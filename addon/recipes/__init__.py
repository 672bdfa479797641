"""The recipes' declarations: importing this package imports each module, and each registers its recipes.

A declaration module imports no bpy: the CLI, the tests and the add-on's panel read it without Blender doing any
work. What a recipe does in Blender lives in ``addon/impl/<its impl>.py``. To add a chapter, add a module here
(and its implementation there) and one import line below.
"""

from . import toon  # noqa: F401
from . import sobel  # noqa: F401
from . import lut  # noqa: F401
from . import ssao  # noqa: F401
from . import stencil  # noqa: F401
from . import grass  # noqa: F401
from . import decal  # noqa: F401
from . import terrain  # noqa: F401
from . import wood  # noqa: F401
from . import noise_gallery  # noqa: F401
from . import refraction  # noqa: F401
from . import water  # noqa: F401
from . import cloud  # noqa: F401
from . import probe_volume  # noqa: F401
from . import compute  # noqa: F401
