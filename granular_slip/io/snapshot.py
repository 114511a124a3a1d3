"""One frame as a small ``.npz``: a snapshot to commit beside the processed data.

Layout: one entry per field of `granular_slip.frame.Frame` (``periodic_length`` NaN
when the frame is not periodic), in the units of the run file
(`granular_slip.io.runfile`); ``units``, lines ``name=unit``; ``config``, the TOML
text of the run the frame comes from; ``provenance``, a JSON object (as made by
`granular_slip.io.runfile.collect_provenance`).
"""
import json
import math
from dataclasses import fields

import numpy as np

from granular_slip.frame import Frame
from granular_slip.io.atomic import atomic_write

#: The unit of every Frame field.
UNITS = {
    "time": "s", "dt": "s", "positions": "m", "angles": "rad", "velocities": "m/s", "omegas": "rad/s",
    "masses": "kg/m", "inertias": "kg m", "diameters": "m", "vertex_offsets": "1", "local_vertices": "m",
    "wall_points": "m", "wall_normals": "1", "periodic_length": "m", "contact_bodies": "1",
    "contact_points": "m", "contact_normals": "1", "contact_impulses": "N s/m", "contact_arms": "m",
}
_SCALARS = ("time", "dt", "periodic_length")


def write_snapshot(path, frame, *, config_toml, provenance):
    """Write one frame, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.npz`` file.
    frame : Frame
    config_toml : str
        The configuration the frame was simulated with.
    provenance : dict
        JSON-serialisable: how the frame was made.
    """
    arrays = {item.name: getattr(frame, item.name) for item in fields(Frame)}
    if arrays["periodic_length"] is None:
        arrays["periodic_length"] = math.nan
    with atomic_write(path) as temporary, open(temporary, "wb") as handle:
        np.savez_compressed(handle, **arrays, units=np.array([f"{name}={unit}" for name, unit in UNITS.items()]),
                            config=np.array(config_toml), provenance=np.array(json.dumps(provenance)))


def read_snapshot(path):
    """Read a snapshot back.

    Returns
    -------
    frame : Frame
    config_toml : str
    provenance : dict
    """
    with np.load(path) as data:
        values = {item.name: data[item.name] for item in fields(Frame)}
        config_toml = str(data["config"])
        provenance = json.loads(str(data["provenance"]))
    for name in _SCALARS:
        values[name] = float(values[name])
    if math.isnan(values["periodic_length"]):
        values["periodic_length"] = None
    return Frame(**values), config_toml, provenance
