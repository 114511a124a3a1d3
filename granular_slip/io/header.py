"""The identity check shared by the project's HDF5 files (run files, checkpoints)."""


def check_header(path, file, *, expected_format, supported_version, kind, error):
    """Raise ``error`` unless ``file`` carries ``expected_format`` and a schema
    version not newer than ``supported_version``.

    Parameters
    ----------
    path : path
        Named in the message.
    file : h5py.File
    expected_format : str
        Value of the root attribute ``format``.
    supported_version : int
        Newest ``schema_version`` this code reads.
    kind : str
        What the file should be, e.g. "run file", for the message.
    error : type
        Exception class raised (a ValueError subclass).
    """
    found = file.attrs.get("format")
    if found != expected_format:
        what = "no format attribute" if found is None else f"format = {found!r}"
        raise error(f"{path}: not a granular_slip {kind} ({what}, expected {expected_format!r})")
    version = int(file.attrs["schema_version"])
    if version > supported_version:
        raise error(f"{path}: {kind} schema_version {version} is newer than the supported "
                    f"{supported_version}; upgrade granular_slip")
