"""placebot: learning to place new objects (Jiang, Zheng, Lim, Saxena), as robot software."""

from placebot.errors import PlacebotError

__all__ = ["PlacebotError", "__version__"]
__version__ = "0.1.0"
