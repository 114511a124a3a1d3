"""Contact detection: broad phase on a cell grid, polygon-polygon and polygon-wall narrow phases."""
from granular_slip.contact.detection import ContactDetector, Contacts

__all__ = ["ContactDetector", "Contacts"]
