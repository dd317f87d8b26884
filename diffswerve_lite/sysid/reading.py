"""Opening a SysId log safely: regular files only, their size checked before reading, and which format."""

from __future__ import annotations

import os
import pathlib
import stat

from .data import SysIdError

# The largest log read, bytes. A SysId JSON or a SysIdRoutine WPILOG is a few MB (the shared real logs are
# 0.6-1.3 MB); parsing takes a few times the file's size in memory, so this keeps a read well inside the
# package's bound of diffswerve_lite._checks.MAX_BYTES (1 GiB).
MAX_FILE_BYTES = 100 * 1024**2


def open_log(path: str | os.PathLike) -> tuple[pathlib.Path, bytes]:
    """Check ``path`` is a regular file no larger than ``MAX_FILE_BYTES``; return it and its first 6 bytes.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    path : pathlib.Path
        The file.
    head : bytes
        Its first 6 bytes (b"WPILOG" for a WPILOG).

    Raises
    ------
    SysIdError
        If it cannot be read, is not a regular file (a folder, a FIFO, a device) or is too large.
    TypeError
        If path is not a str or path-like.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or path-like, got {type(path).__name__}")
    path = pathlib.Path(path)
    try:
        info = os.stat(path)  # before opening: opening a FIFO would block
    except OSError as error:
        raise SysIdError(f"cannot read {path}: {error.strerror or error}") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file (a FIFO, a device or a socket)"
        raise SysIdError(f"cannot read {path}: it is {kind}; a SysId log is a regular file")
    if info.st_size > MAX_FILE_BYTES:
        raise SysIdError(f"cannot read {path}: {info.st_size / 1024**2:.1f} MiB is more than the bound of "
                         f"{MAX_FILE_BYTES / 1024**2:g} MiB (diffswerve_lite.sysid.MAX_FILE_BYTES); a SysId log is a "
                         "few MB: cut the log to the SysId routine")
    try:
        with open(path, "rb") as f:
            head = f.read(6)
    except OSError as error:
        raise SysIdError(f"cannot read {path}: {error.strerror or error}") from None
    return path, head


def read_bytes(path: pathlib.Path) -> bytes:
    """The whole file, at most ``MAX_FILE_BYTES`` (it may have grown since ``open_log``).

    Parameters
    ----------
    path : pathlib.Path
        A file ``open_log`` accepted.

    Returns
    -------
    bytes
        Its contents.

    Raises
    ------
    SysIdError
        If it cannot be read or has grown past the bound.
    """
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise SysIdError(f"cannot read {path}: {error.strerror or error}") from None
    if len(data) > MAX_FILE_BYTES:
        raise SysIdError(f"cannot read {path}: it grew past the bound of {MAX_FILE_BYTES / 1024**2:g} MiB while read")
    return data
