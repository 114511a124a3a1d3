"""Polygon shapes and their mass properties."""
from granular_slip.geometry.generation import polydisperse_polygons
from granular_slip.geometry.polygon import (
    elliptic_polygon,
    equivalent_diameter,
    mass_properties,
    regular_polygon,
    rotate,
    validate_convex,
)

__all__ = [
    "elliptic_polygon",
    "equivalent_diameter",
    "mass_properties",
    "polydisperse_polygons",
    "regular_polygon",
    "rotate",
    "validate_convex",
]
