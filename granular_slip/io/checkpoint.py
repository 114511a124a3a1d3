"""Checkpoints: a flat state dictionary in HDF5, restored bit for bit.

Layout::

    /        attrs: format = "granular_slip.checkpoint", schema_version
    /<key>   one dataset per entry, attr kind: "array", "numpy" (a NumPy scalar),
             "float", "int", "bool", "str" or "none" (an empty dataset)

Numeric arrays and scalars keep their dtype, shape and bytes (NaN payloads
included); Python scalars come back with their type, None as None.
"""
from pathlib import Path

import h5py
import numpy as np

from granular_slip.io.atomic import atomic_write
from granular_slip.io.header import check_header

SCHEMA_VERSION = 1
FORMAT = "granular_slip.checkpoint"
_NUMERIC = "biufc"


class CheckpointError(ValueError):
    """A checkpoint file that is missing, corrupt, foreign or too new; the message names the file."""


def save_checkpoint(path, state):
    """Write ``state`` atomically to ``path``.

    Parameters
    ----------
    path : str or os.PathLike
    state : dict of str to value
        Keys are Python identifiers; values are numeric ndarrays, NumPy numeric
        scalars, float, int (within int64), bool, str or None.

    Raises
    ------
    TypeError
        On a key that is not an identifier or a value of another type.
    ValueError
        On an int outside int64.
    """
    entries = [(key, *_encode(key, value)) for key, value in state.items()]
    with atomic_write(path) as temporary, h5py.File(temporary, "w", track_order=True) as file:
        file.attrs.update({"format": FORMAT, "schema_version": SCHEMA_VERSION})
        for key, kind, data in entries:
            file.create_dataset(key, data=data).attrs["kind"] = kind


def _encode(key, value):
    if not (isinstance(key, str) and key.isidentifier()):
        raise TypeError(f"checkpoint key {key!r} is not a Python identifier")
    if value is None:
        return "none", h5py.Empty("f8")
    if isinstance(value, bool):
        return "bool", np.bool_(value)
    if isinstance(value, (np.ndarray, np.generic)) and value.dtype.kind in _NUMERIC:
        return ("array" if isinstance(value, np.ndarray) else "numpy"), value
    if isinstance(value, int):
        if not np.iinfo(np.int64).min <= value <= np.iinfo(np.int64).max:
            raise ValueError(f"checkpoint entry {key!r} = {value} does not fit in int64")
        return "int", np.int64(value)
    if isinstance(value, float):
        return "float", np.float64(value)
    if isinstance(value, str):
        return "str", value
    raise TypeError(f"checkpoint entry {key!r} has unsupported type {type(value).__name__}")


_DECODE = {
    "array": lambda dataset: dataset[...],
    "numpy": lambda dataset: dataset[()],
    "float": lambda dataset: float(dataset[()]),
    "int": lambda dataset: int(dataset[()]),
    "bool": lambda dataset: bool(dataset[()]),
    "str": lambda dataset: dataset.asstr()[()],
    "none": lambda dataset: None,
}


def load_checkpoint(path):
    """Read a checkpoint written by `save_checkpoint`.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    dict of str to value
        The saved state, in the saved order.

    Raises
    ------
    CheckpointError
        If the file is missing, corrupt, not a granular_slip checkpoint or of a
        newer schema version.
    """
    if not Path(path).is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    try:
        with h5py.File(path, "r") as file:
            check_header(path, file, expected_format=FORMAT, supported_version=SCHEMA_VERSION,
                         kind="checkpoint", error=CheckpointError)
            return {key: _DECODE[dataset.attrs["kind"]](dataset) for key, dataset in file.items()}
    except CheckpointError:
        raise
    except (OSError, KeyError, ValueError) as exc:
        reason = " ".join(str(exc).split())
        raise CheckpointError(f"{path}: unreadable or corrupt checkpoint ({reason})") from exc
