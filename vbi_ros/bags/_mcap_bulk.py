"""One MCAP file for :class:`vbi_ros.bags.writer.BagWriter`: ``mcap.writer.Writer`` plus
runs of prebuilt Message records (:meth:`add_records`) and the size of the open chunk.

Two implementations write the same bytes:

- :class:`BulkFile`, the fast path: a run of records goes into mcap's open chunk in one
  write and its message index as numpy arrays. It works on ``mcap.writer.Writer``'s private
  (name-mangled) state, so it is used only with the mcap versions it was checked against
  (:data:`CHECKED_VERSIONS`; tests/bags/test_mcap_bulk.py compares its bytes with the
  fallback's).
- :class:`PublicFile`, the fallback: every record goes through ``Writer.add_message``, mcap's
  public API; the open chunk's size is counted from the records added and the stream
  positions seen (a chunk is written out exactly when the stream moves).

:func:`file_class` picks one: the bulk path for a checked mcap version, else the fallback,
with one debug line on the ``vbi_ros.bags`` logger saying why (not a user warning: the bag
is the same, only slower to write). ``VBI_ROS_MCAP_BULK=0`` in the environment forces the
fallback (diagnosis).
"""
from __future__ import annotations

import functools
import logging
import os
import struct
from importlib.metadata import PackageNotFoundError, version

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import Channel, MessageIndex, Schema
from mcap.writer import Writer

#: mcap versions whose Writer internals BulkFile was checked against (pyproject pins one)
CHECKED_VERSIONS = ("1.6.0",)
#: environment variable: "0" forces the public-API fallback
ENV_SWITCH = "VBI_ROS_MCAP_BULK"

_log = logging.getLogger("vbi_ros.bags")
_MSG_HEAD = struct.Struct("<BQHIQQ")   # opcode, length, channel, sequence, log, publish time
_REC_HEAD = _MSG_HEAD.size             # 31
_INDEX_HEAD = struct.Struct("<BQHI")   # opcode, record length, channel id, entries bytes
_MESSAGE_INDEX = int(Opcode.MESSAGE_INDEX)


@functools.lru_cache(maxsize=1)
def installed_version() -> str:
    """The installed mcap distribution's version ("unknown" if it has no metadata); looked
    up once per process (the lookup scans the installed distributions: ~2.5 ms)."""
    try:
        return version("mcap")
    except PackageNotFoundError:
        return "unknown"


def file_class(mcap_version: str | None = None) -> type[PublicFile]:
    """:class:`BulkFile` if ``mcap_version`` (default: the installed one) is in
    :data:`CHECKED_VERSIONS` and ``VBI_ROS_MCAP_BULK`` is not "0", else :class:`PublicFile`."""
    forced = os.environ.get(ENV_SWITCH, "").strip() == "0"
    return _choose(installed_version() if mcap_version is None else mcap_version, forced)


@functools.lru_cache(maxsize=8)
def _choose(mcap_version: str, forced: bool) -> type[PublicFile]:
    if forced:
        _log.debug("mcap bulk path off (%s=0): per-message writes through mcap's public API",
                   ENV_SWITCH)
        return PublicFile
    if mcap_version not in CHECKED_VERSIONS:
        _log.debug("mcap %s is not one the bulk path was checked against (%s): per-message "
                   "writes through mcap's public API (same bytes, slower)", mcap_version,
                   ", ".join(CHECKED_VERSIONS))
        return PublicFile
    return BulkFile


def _record_size(record) -> int:
    b = RecordBuilder()
    record.write(b)
    return b.count


class PublicFile(Writer):
    """``mcap.writer.Writer`` (chunked, all indexes) on ``sink`` (an object with ``write``
    and ``tell``, e.g. the bag writer's unbuffered file), through mcap's public API only."""

    def __init__(self, sink, *, chunk_size: int, compression):
        super().__init__(sink, chunk_size=chunk_size, compression=compression)
        self._sink = sink
        self.chunk_size = chunk_size
        self._pending = 0          # bytes in the open chunk
        self._messages = 0         # messages in the open chunk
        self._chunks = 0           # chunks written

    # -- what the bag writer asks --------------------------------------------------------
    def pending_bytes(self) -> int:
        """Bytes of records in the open (unwritten) chunk."""
        return self._pending

    def pending_messages(self) -> int:
        """Messages in the open chunk."""
        return self._messages

    def chunk_count(self) -> int:
        """Chunks written so far."""
        return self._chunks

    def add_records(self, records, by_channel: list, n: int, lo: int, hi: int) -> None:
        """Append ``n`` prebuilt Message records (bytes-like ``records``, log times ``lo``
        .. ``hi``) that all fit in the open chunk (it is written out after the last one if
        that takes it past ``chunk_size``). ``by_channel``: ``[(channel id, log times,
        record starts relative to records)]`` in order of first appearance (the bulk path's
        message index; here mcap builds it)."""
        view = memoryview(records).cast("B")
        pos = 0
        for _ in range(n):
            _, length, channel, seq, log, pub = _MSG_HEAD.unpack_from(view, pos)
            end = pos + 9 + length
            self.add_message(channel, log, bytes(view[pos + _REC_HEAD:end]), pub, seq)
            pos = end
        if pos != len(view):
            raise ValueError(f"add_records: {len(view)} bytes, {pos} in {n} records")

    # -- tracking the open chunk around mcap's public calls --------------------------------
    def _track(self, size: int, messages: int, before: int) -> None:
        if self._sink.tell() != before:          # mcap wrote the chunk (with this record)
            self._pending = self._messages = 0
            self._chunks += 1
        else:
            self._pending += size
            self._messages += messages

    def add_message(self, channel_id, log_time, data, publish_time, sequence=0):
        before = self._sink.tell()
        super().add_message(channel_id, log_time, data, publish_time, sequence)
        self._track(_REC_HEAD + len(data), 1, before)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        before = self._sink.tell()
        sid = super().register_schema(name, encoding, data)
        self._track(_record_size(Schema(id=sid, name=name, encoding=encoding, data=data)),
                    0, before)
        return sid

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        metadata = {} if metadata is None else metadata
        before = self._sink.tell()
        cid = super().register_channel(topic, message_encoding, schema_id, metadata)
        self._track(_record_size(Channel(id=cid, topic=topic, message_encoding=message_encoding,
                                         schema_id=schema_id, metadata=metadata)), 0, before)
        return cid

    def flush(self) -> None:
        """Write the open chunk out (mcap writes none without messages)."""
        super().flush()
        if self._messages:
            self._chunks += 1
            self._pending = self._messages = 0


class _FastIndex(MessageIndex):
    """MessageIndex whose entries are serialized with numpy (same bytes); bulk entries are
    kept as (n, 2) uint64 arrays (:meth:`add_array`), per-message ones as mcap's tuples."""

    _parts: list[np.ndarray]   # made on first use (mcap's dataclass __init__ builds the index)

    def _flush_tuples(self) -> None:
        parts = self.__dict__.setdefault("_parts", [])
        if self.records:
            parts.append(np.asarray(self.records, dtype="<u8").reshape(-1, 2))
            self.records.clear()

    def add_array(self, entries: np.ndarray) -> None:
        """Append entries ``(n, 2)``: log time, offset in the chunk (after any tuples)."""
        self._flush_tuples()
        self._parts.append(entries)

    def write(self, stream) -> None:
        self._flush_tuples()
        parts = self._parts
        entries = (parts[0] if len(parts) == 1 else np.concatenate(parts) if parts
                   else np.zeros((0, 2))).astype("<u8", copy=False)
        size = entries.shape[0] * 16
        # the record mcap's start_record / write2 / write4 / finish_record would build
        stream.write(_INDEX_HEAD.pack(_MESSAGE_INDEX, 2 + 4 + size, self.channel_id, size))
        stream.write(entries.tobytes())


class _PackedChunkIndexes:
    """mcap's list of the file's ChunkIndex records, kept serialized in one bytearray
    (~70 B + 10 B per channel for each chunk, instead of ~0.6 kB + 50 B per channel of
    Python objects): the summary needs them all at the end of the file, so this is the
    part of the writer's memory that grows with the file. ``finish`` iterates it."""

    class _Raw:
        __slots__ = ("data",)

        def __init__(self, data):
            self.data = data

        def write(self, stream) -> None:
            stream.write(self.data)

    def __init__(self):
        self._buf = bytearray()
        self._n = 0

    def append(self, index) -> None:
        b = RecordBuilder()
        index.write(b)
        self._buf += b.end()
        self._n += 1

    def __len__(self) -> int:
        return self._n

    def __iter__(self):
        view, pos = memoryview(self._buf), 0
        while pos < len(view):
            end = pos + 9 + int.from_bytes(view[pos + 1:pos + 9], "little")
            yield self._Raw(bytes(view[pos:end]))
            pos = end

    def nbytes(self) -> int:
        return len(self._buf)


class BulkFile(PublicFile):
    """:class:`PublicFile` whose :meth:`add_records` appends a run of records to mcap's open
    chunk at once, and whose chunk indexes are kept serialized (mcap's private state: only
    for :data:`CHECKED_VERSIONS`)."""

    def __init__(self, sink, *, chunk_size: int, compression):
        super().__init__(sink, chunk_size=chunk_size, compression=compression)
        self._Writer__chunk_indices = _PackedChunkIndexes()

    @property
    def _chunk(self):
        return self._Writer__chunk_builder

    def pending_bytes(self) -> int:
        return self._chunk.count

    def pending_messages(self) -> int:
        return self._chunk.num_messages

    def chunk_count(self) -> int:
        return getattr(self, "_Writer__statistics").chunk_count   # mcap's private state

    def _index_for(self, channel_id: int) -> _FastIndex:
        idx = self._chunk.message_indices.get(channel_id)
        if idx is None:
            idx = _FastIndex(channel_id=channel_id, records=[])
            self._chunk.message_indices[channel_id] = idx
        assert isinstance(idx, _FastIndex)   # every index of the chunk is made here
        return idx

    # mcap's own accounting is used as is: no tracking around the public calls
    def add_message(self, channel_id, log_time, data, publish_time, sequence=0):
        self._index_for(channel_id)
        Writer.add_message(self, channel_id, log_time, data, publish_time, sequence)

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        return Writer.register_schema(self, name, encoding, data)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        return Writer.register_channel(self, topic, message_encoding, schema_id,
                                       {} if metadata is None else metadata)

    def flush(self) -> None:
        Writer.flush(self)

    def add_records(self, records, by_channel: list, n: int, lo: int, hi: int) -> None:
        cb, st = self._chunk, getattr(self, "_Writer__statistics")   # mcap's private state
        if n == 0:
            return
        base = cb.count
        if cb.num_messages == 0:
            cb.message_start_time = lo
        else:
            cb.message_start_time = min(cb.message_start_time, lo)
        cb.message_end_time = max(cb.message_end_time, hi)
        for cid, logs, rel in by_channel:
            entries = np.empty((len(logs), 2), np.uint64)
            entries[:, 0] = logs
            entries[:, 1] = rel + base
            self._index_for(cid).add_array(entries)
            st.channel_message_counts[cid] += len(logs)
        cb.num_messages += n
        cb.record_writer.write(records)
        if st.message_count == 0:
            st.message_start_time = lo
        else:
            st.message_start_time = min(st.message_start_time, lo)
        st.message_end_time = max(st.message_end_time, hi)
        st.message_count += n
        if cb.count > getattr(self, "_Writer__chunk_size"):
            getattr(self, "_Writer__finalize_chunk")()


__all__ = ["BulkFile", "PublicFile", "file_class", "installed_version", "CHECKED_VERSIONS",
           "ENV_SWITCH"]
