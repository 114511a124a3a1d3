"""granular_slip: 2D non-smooth contact dynamics of rigid polygons, and the
slip-velocity study of Artoni, Santomaso, Go' and Canu."""

__version__ = "0.1.0"

from granular_slip.scene import Scene  # noqa: E402
from granular_slip.simulation import Simulation, SimulationError  # noqa: E402
from granular_slip.solver import SolverSettings  # noqa: E402

__all__ = ["Scene", "Simulation", "SimulationError", "SolverSettings", "__version__"]
