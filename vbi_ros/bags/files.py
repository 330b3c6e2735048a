"""Reading the files of a bag directory safely: only regular files, with size limits, every
refusal a one-line :class:`~vbi_ros.errors.BagError` naming the file. Every bag reader
(``load``, ``bag info``, ``plot``, ``play``, ``recover``) opens bag files through here, so a
metadata.yaml that is a symlink to ``/dev/zero``, a FIFO or a directory is refused instead of
read until memory runs out, hanging, or crashing."""
from __future__ import annotations

from pathlib import Path

from vbi_ros import _files
from vbi_ros.errors import BagError

#: metadata.yaml larger than this is not a rosbag2 metadata file (ours are ~10-200 kB)
METADATA_MAX_BYTES = 64 * 1024 * 1024


def open_bag_file(path, max_bytes: int | None = None, *, follow_symlinks: bool = True):
    """A binary file object of the regular file ``path`` (a symlink to one is fine, unless
    ``follow_symlinks=False``: ``bag recover`` rewrites the files it reads).

    Raises:
        FileNotFoundError: nothing at ``path`` (callers say what is missing).
        BagError: not a regular file (device, FIFO, socket, directory; a symlink if not
            followed), unreadable, or larger than ``max_bytes``."""
    return _files.open_regular(Path(path), BagError, max_bytes, what="bag file",
                               follow_symlinks=follow_symlinks)


def read_bag_text(path, max_bytes: int = METADATA_MAX_BYTES) -> str:
    """The UTF-8 text of the regular file ``path``, at most ``max_bytes``.

    Raises:
        FileNotFoundError: nothing at ``path``.
        BagError: as :func:`open_bag_file`, or not UTF-8."""
    return _files.read_text(Path(path), BagError, max_bytes, what="bag file")


__all__ = ["open_bag_file", "read_bag_text", "METADATA_MAX_BYTES"]
