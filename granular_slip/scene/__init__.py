"""What a scene contains: bodies, walls, periodicity, gravity and contact laws."""
from granular_slip.scene.scene import Scene

__all__ = ["Scene"]
