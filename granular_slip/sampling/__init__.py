"""Coarse-grained profiles in slabs parallel to the base, with mirror particles at walls."""
from granular_slip.sampling.profiles import Profiles, bulk_solid_fraction
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.wall import SHEAR_RATE_BAND, WallSlip, band_floor, band_shear_rate

__all__ = ["Profiles", "SlabGrid", "SHEAR_RATE_BAND", "WallSlip", "band_floor", "band_shear_rate", "bulk_solid_fraction"]
