"""Atomic file replacement: write beside the target, fsync, ``os.replace``."""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from pathlib import Path

from ..errors import InputError

#: errno values of a failed write: disk full, file-size limit, quota, I/O error
WRITE_ERRORS = {errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EIO}


def resolved(path) -> Path:
    """*path* with symbolic links resolved: the file that is actually written (writing the
    link's name would replace the link by a file and leave its target stale)."""
    return Path(os.path.realpath(path))


def check_replaceable(path, what: str = "") -> None:
    """InputError unless the existing file *path* (if any) is one the user may replace:
    owned by this user and writable by its owner. Replacing a file by ``os.replace`` needs
    only the folder's permission, so a read-only or foreign file would otherwise be
    silently replaced, its mode and owner changed."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    label = f"{what} {path}" if what else str(path)
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{label}: not a regular file")
    if st.st_uid != os.geteuid():
        raise InputError(f"{label}: owned by another user (uid {st.st_uid}); not replaced")
    if not st.st_mode & stat.S_IWUSR:
        raise InputError(f"{label}: read-only (mode {stat.filemode(st.st_mode)}); not replaced")


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".tmp"):
    """Yield a temporary path beside *path*; when the block succeeds, fsync the file and
    move it over *path*, so *path* only ever holds a complete file. The temporary is
    removed on any error. The file gets the usual permissions (umask), not mkstemp's 0600.
    A symbolic link is written through (its target replaced); a file the user could not
    write is refused (:func:`check_replaceable`).
    """
    p = resolved(path)
    check_replaceable(p)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        try:
            yield Path(tmp)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
        except OSError as exc:
            if exc.errno not in WRITE_ERRORS:
                raise
            raise InputError(f"{p}: cannot write ({exc.strerror}); the existing file, if "
                             "any, is unchanged") from None
        os.replace(tmp, p)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
