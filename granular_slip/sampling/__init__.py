"""Coarse-grained profiles in slabs parallel to the base, with mirror particles at walls."""
from granular_slip.sampling.profiles import Profiles, bulk_solid_fraction
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.wall import WallSlip

__all__ = ["Profiles", "SlabGrid", "WallSlip", "bulk_solid_fraction"]
