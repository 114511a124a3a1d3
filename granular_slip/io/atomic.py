"""All-or-nothing file writes: every writer of granular_slip goes through `atomic_write`."""
import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_write(path):
    """Write a file so that readers see either the old file or the complete new one.

    Yields a temporary path ``<name>.tmp-<pid>`` in the directory of ``path`` for
    the caller to create and close. On success the temporary file is fsynced and
    moved onto ``path`` with `os.replace`; on an exception it is removed and the
    exception propagates, leaving ``path`` as it was.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.

    Yields
    ------
    pathlib.Path
        The temporary file to write.
    """
    path = Path(path)
    temporary = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    try:
        yield temporary
        _fsync(temporary)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    _fsync(path.parent)


def check_writable(path):
    """Raise OSError unless a file can be created beside ``path``, as `atomic_write` will.

    A file is created in the directory of ``path`` and removed: an actual creation, since a
    permission check passes for root where a read-only mount or a path under a regular file
    still refuses it.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write later.

    Raises
    ------
    OSError
        Its ``filename`` is ``path``, its ``strerror`` says why (a missing directory, a regular
        file in place of one, no permission, a read-only file system).
    """
    path = Path(path)
    probe = path.with_name(f"{path.name}.probe-{os.getpid()}")
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except OSError as exc:
        raise OSError(exc.errno, f"cannot create files in {path.parent} ({exc.strerror})", str(path)) from None
    probe.unlink()


def _fsync(path):
    descriptor = os.open(path, os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)
