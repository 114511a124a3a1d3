"""Contact solver: Moreau-Jean impulses by nonlinear Gauss-Seidel."""
from granular_slip.solver.nlgs import GaussSeidel, SolverSettings, SolveReport, local_solve

__all__ = ["GaussSeidel", "SolveReport", "SolverSettings", "local_solve"]
