"""The slip law as the boundary condition of a continuum: the steady chute flow of a mu(I) rheology.

* :mod:`~granular_slip.continuum.model`: the flow of a layer under a boundary condition at its base;
* :mod:`~granular_slip.continuum.calibration`: mu(I), phi(I) and the slip law from a campaign's runs;
* :mod:`~granular_slip.continuum.predictions`: the flow rates of a campaign's runs predicted, in
  sample and held out, written to ``data/processed/<preset>/continuum.json`` by
  ``python -m granular_slip.continuum PRESET ...``;
* :mod:`~granular_slip.continuum.query`: one chute's flow from a preset's committed parameters
  (``granular-slip predict``).
"""
from granular_slip.continuum.model import BOUNDARY_CONDITIONS, ChuteFlow, NoSteadyFlow, Rheology, SlipLaw, chute_flow
from granular_slip.continuum.predictions import CASES, continuum_table, read_continuum, write_continuum

__all__ = ["BOUNDARY_CONDITIONS", "CASES", "ChuteFlow", "NoSteadyFlow", "Rheology", "SlipLaw", "chute_flow",
           "continuum_table", "read_continuum", "write_continuum"]
