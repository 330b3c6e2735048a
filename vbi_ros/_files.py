"""Opening files named by users without trusting what they are (shared below every layer).

:func:`open_regular` opens without blocking (a FIFO would hang a plain ``open``), checks
with ``fstat`` on the open descriptor (no race with a swapped path) that it is a regular
file (a symlink to one is fine; ``/dev/zero``, a FIFO, a socket or a directory are refused)
and not larger than a limit, and only then hands out a blocking binary file object.
Refusals raise the caller's error class with one line naming the file.
"""
from __future__ import annotations

import errno
import os
import stat

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
          (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def open_regular(path, error: type[Exception], max_bytes: int | None = None,
                 what: str = "file", *, follow_symlinks: bool = True):
    """A binary file object of the regular file ``path`` (size <= ``max_bytes`` if given;
    ``follow_symlinks=False``: a symlink is refused too).

    Raises ``FileNotFoundError`` if nothing is there (callers word that themselves), else
    ``error`` for anything that is not a readable regular file within the limit."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) \
        | getattr(os, "O_CLOEXEC", 0) | (0 if follow_symlinks else os.O_NOFOLLOW)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise
    except OSError as exc:
        if exc.errno == errno.ELOOP and not follow_symlinks:
            raise error(f"{path}: a symbolic link, not a regular {what}") from None
        if exc.errno == errno.ENAMETOOLONG:
            raise error(f"{what} name too long ({len(os.fsencode(path))} bytes): "
                        f"{str(path)[:80]}...") from None
        raise error(f"{path}: cannot open ({exc.strerror})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: {_kind(st.st_mode)}, not a regular {what}")
        if max_bytes is not None and st.st_size > max_bytes:
            raise error(f"{path}: {st.st_size:,} bytes, more than the {max_bytes:,} allowed "
                        f"for a {what}")
        if flags & getattr(os, "O_NONBLOCK", 0):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path, error: type[Exception], max_bytes: int, what: str = "file") -> bytes:
    """The bytes of the regular file ``path`` (see :func:`open_regular`), at most
    ``max_bytes`` (a file growing past the limit while read is refused too)."""
    with open_regular(path, error, max_bytes, what) as fh:
        try:
            data = fh.read(max_bytes + 1)
        except OSError as exc:
            raise error(f"{path}: cannot read ({exc.strerror})") from None
    if len(data) > max_bytes:
        raise error(f"{path}: more than the {max_bytes:,} bytes allowed for a {what}")
    return data


def read_text(path, error: type[Exception], max_bytes: int, what: str = "file") -> str:
    """:func:`read_regular` decoded as UTF-8 (``error`` if it is not)."""
    data = read_regular(path, error, max_bytes, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start})") from None
