"""The shape database: the study's eight objects and seven placing areas as parameterized
families of convex parts, and any OBJ/STL/PLY mesh loaded as an object or an area."""

from placebot.shapes.base import Grasp, Shape, ShapeFamily
from placebot.shapes.registry import AREA_NAMES, OBJECT_NAMES, families, get_family, get_shape, names

__all__ = [
    "AREA_NAMES",
    "OBJECT_NAMES",
    "Grasp",
    "Shape",
    "ShapeFamily",
    "families",
    "get_family",
    "get_shape",
    "names",
]
