"""Recipe modules: importing this package imports each one, and each registers its recipes in the registry.

To add a chapter, add a module here and one import line below.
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
