"""Stream a few fixed-layout topics of a bag, chunk by chunk, with bounded memory.

:func:`vbi_ros.bags.reader.load` reads every record of every topic into memory (on the
monitoring-hour bag, 1.9 M messages: ~2 min and several GB; a monitoring day would not fit).
A monitor or a figure needs three to five topics of it. This module uses the MCAP file's own index
(``mcap``'s summary: one chunk index per chunk, one message index per channel and chunk,
as the MCAP specification defines them) to read only the chunks holding a wanted topic, in
time order, and to cut the wanted messages out of each chunk with numpy (one gather per
channel and chunk, no Python object per message). Decoding is the bags layer's
(:class:`~vbi_ros.bags.cdr.FixedEncoder`: the same fields, units and stamps as
:func:`~vbi_ros.bags.reader.load`; tested equal). A message that does not fit its topic's
fixed layout, a file without a summary, or a compression ``mcap`` cannot read is a
:class:`~vbi_ros.errors.BagError` naming the file (the full reader handles such bags).

The monitor (:mod:`vbi_ros.shm.bagrun`) and ``vbi-ros plot --monitoring``
(:func:`vbi_ros.plots.monitoring.stream_monitoring_bag`) read bags with it.
"""
from __future__ import annotations

import io
import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vbi_ros.bags.cdr import LAYOUTS, FixedEncoder, decode_string, read_strings
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.reader import _epoch, read_metadata_yaml
from vbi_ros.errors import BagError

__all__ = ["TopicInfo", "BagIndex", "index_bag", "iter_chunks", "read_strings_topic"]

_MSG_HEAD = 1 + 8 + 2 + 4 + 8 + 8     # opcode, length, channel, sequence, log, publish time
STRING = "std_msgs/msg/String"


@dataclass
class TopicInfo:
    """One topic of a bag: type, message count and log-time span (ns) from the index."""

    name: str
    type: str
    count: int = 0
    first_ns: int = 0
    last_ns: int = 0
    key: str | None = None        # its contract key, None if not a contract topic
    ids: dict = field(default_factory=dict)


@dataclass
class BagIndex:
    """What the summaries of a bag's files say, read without touching a message."""

    path: Path
    files: list                  # Path of each MCAP file, in metadata.yaml order
    topics: dict                 # name -> TopicInfo
    custom_data: dict
    ground_truth: dict
    sim_epoch: float
    metadata: dict

    def sensors(self, key: str) -> dict[str, TopicInfo]:
        """Topics of one contract family by id (as :meth:`BagData.sensors`)."""
        return {"/".join(t.ids.values()): t for t in self.topics.values() if t.key == key}


def _reader(fh, path):
    from mcap.reader import make_reader
    try:
        reader = make_reader(fh)
        summary = reader.get_summary()
    except Exception as exc:  # noqa: BLE001 - mcap raises many types on damaged files
        raise BagError(f"{path}: cannot read its MCAP summary ({type(exc).__name__}: {exc}); "
                       "check it with `vbi-ros bag info`") from None
    if summary is None:
        raise BagError(f"{path}: no MCAP summary (an unfinished recording?); "
                       "try `vbi-ros bag recover`")
    return reader, summary


def _message_index(fh, offset: int) -> tuple[np.ndarray, np.ndarray]:
    """(log_time ns, offset in the chunk's records) of one MessageIndex record."""
    fh.seek(offset)
    head = fh.read(9 + 2 + 4)
    if len(head) < 15 or head[0] != 0x07:
        raise BagError(f"{fh.name}: bad message index at byte {offset}")
    n = int.from_bytes(head[11:15], "little")
    pairs = np.frombuffer(fh.read(n), dtype="<u8").reshape(-1, 2)
    return pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)


def index_bag(bag_dir) -> BagIndex:
    """Topics, counts and spans of a bag from its metadata and MCAP summaries.

    Raises BagError (unreadable metadata.yaml or summary, a listed file missing)."""
    bag_dir = Path(bag_dir)
    info = read_metadata_yaml(bag_dir)
    contract = load_contract()
    files: list[Path] = []
    topics: dict[str, TopicInfo] = {}
    custom: dict = {}
    for rel in info["relative_file_paths"]:
        p = bag_dir / rel
        if not p.exists():
            raise BagError(f"{p}: listed in metadata.yaml but missing")
        files.append(p)
        with open(p, "rb") as fh:
            reader, summary = _reader(fh, p)
            for md in reader.iter_metadata():
                if md.name == "vbi_ros":
                    custom.update(md.metadata)
            stats = summary.statistics
            counts = dict(stats.channel_message_counts) if stats is not None else {}
            for cid, ch in summary.channels.items():
                sch = summary.schemas.get(ch.schema_id)
                t = topics.setdefault(ch.topic, TopicInfo(ch.topic, sch.name if sch else ""))
                found = contract.find(ch.topic)
                if found:
                    t.key, t.ids = found[0].key, dict(found[1])
                n = int(counts.get(cid, 0))
                if n and any(cid in ci.message_index_offsets for ci in summary.chunk_indexes):
                    first, last = _exact_span(fh, summary, cid)
                    t.first_ns = first if not t.count else min(t.first_ns, first)
                    t.last_ns = last if not t.count else max(t.last_ns, last)
                    t.count += n
    custom.update(info.get("custom_data") or {})
    gt: dict = {}
    if custom.get("vbi_ros.ground_truth"):
        try:
            gt = json.loads(custom["vbi_ros.ground_truth"])
        except ValueError:
            raise BagError(f"{bag_dir}: the stored ground truth is not valid JSON") from None
    return BagIndex(bag_dir, files, topics, custom, gt if isinstance(gt, dict) else {},
                    _epoch(custom, gt if isinstance(gt, dict) else {}), info)


def _exact_span(fh, summary, cid) -> tuple[int, int]:
    """First and last log time (ns) of a channel: from the message indexes of the chunks
    that may hold them (chunk times are over all channels, so look at the extremes)."""
    chunks = [ci for ci in summary.chunk_indexes if cid in ci.message_index_offsets]
    lo = min(chunks, key=lambda c: c.message_start_time)
    hi = max(chunks, key=lambda c: c.message_end_time)
    first = int(_message_index(fh, lo.message_index_offsets[cid])[0].min())
    last = int(_message_index(fh, hi.message_index_offsets[cid])[0].max())
    return first, last


def _chunk_records(fh, ci) -> bytes:
    """The uncompressed records of one chunk."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk
    from mcap.stream_reader import get_chunk_data_stream
    fh.seek(ci.chunk_start_offset + 9)
    body = fh.read(ci.chunk_length - 9)
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
        if chunk.compression == "":
            return chunk.data
        stream, n = get_chunk_data_stream(chunk)
        return stream.read(n)
    except Exception as exc:  # noqa: BLE001
        raise BagError(f"{fh.name}: cannot read the chunk at byte {ci.chunk_start_offset} "
                       f"({type(exc).__name__}: {exc})") from None


def iter_chunks(index: BagIndex, topics) -> Iterator[dict]:
    """Pieces of the wanted topics in time order: each a mapping topic -> (decoder, decoded
    fields of its messages in one chunk: ``stamp_ns`` int64 and each float group (n, k), as
    :meth:`FixedEncoder.decode`, plus ``log_time`` int64 ns), log-time ordered. A
    ``std_msgs/msg/String`` topic (variable size: the traffic log) comes as (None,
    ``{"log_time", "text": [str, ...]}``), so it is read in the same pass. Pieces come
    in the order of their first log time, so each topic's messages arrive in log-time order
    whatever mix of topics and time spans the chunks hold; a chunk is read once per topic
    it holds (the last one is kept). Chunks without a wanted topic are not read.

    Raises BagError: a topic missing or of a type without a fixed layout, a topic whose
    chunks overlap in time, a message that does not fit its topic's layout, an unreadable
    chunk.
    """
    wanted = list(topics)
    for name in wanted:
        t = index.topics.get(name)
        if t is None:
            raise BagError(f"{index.path}: no topic {name}")
        if t.type not in LAYOUTS and t.type != STRING:
            raise BagError(f"{index.path}: {name} is {t.type}, not a fixed-layout type")
    decoders: dict[str, FixedEncoder] = {}
    for p in index.files:
        with open(p, "rb") as fh:
            _, summary = _reader(fh, p)
            cids = {cid: ch.topic for cid, ch in summary.channels.items() if ch.topic in wanted}
            pieces = []          # (first log ns, last log ns, channel, chunk index)
            for ci in summary.chunk_indexes:
                for c in cids:
                    if c in ci.message_index_offsets:
                        log, _ = _message_index(fh, ci.message_index_offsets[c])
                        if len(log):
                            pieces.append((int(log.min()), int(log.max()), c, ci))
            pieces.sort(key=lambda x: (x[0], x[2], x[3].chunk_start_offset))
            last: dict[int, int] = {}
            for lo, hi, c, _ in pieces:
                if lo < last.get(c, lo):
                    raise BagError(f"{p}: the chunks of {cids[c]} overlap in time; "
                                   "use vbi_ros.bags.reader.load for this bag")
                last[c] = hi
            cached: tuple = (None, None)
            for _, _, c, ci in pieces:
                if cached[0] is not ci:
                    cached = (ci, np.frombuffer(_chunk_records(fh, ci), dtype=np.uint8))
                recs = cached[1]
                log, off = _message_index(fh, ci.message_index_offsets[c])
                order = np.argsort(log, kind="stable")
                log, off = log[order], off[order]
                name = cids[c]
                if index.topics[name].type == STRING:
                    yield {name: (None, {"log_time": log, "text": _texts(p, name, recs, off)})}
                    continue
                dec = decoders.get(name)
                if dec is None:
                    n0 = int.from_bytes(recs[off[0] + 1:off[0] + 9].tobytes(), "little")
                    first = recs[off[0] + _MSG_HEAD:off[0] + 9 + n0].tobytes()
                    try:
                        dec = FixedEncoder(index.topics[name].type,
                                           strings=read_strings(first, index.topics[name].type))
                    except ValueError as exc:
                        raise BagError(f"{p}: {name}: {exc}") from None
                    decoders[name] = dec
                if off.max() + _MSG_HEAD + dec.size > len(recs):
                    raise BagError(f"{p}: {name}: a message index points past its chunk")
                lens = recs[(off[:, None] + np.arange(1, 9))].copy().view("<u8")[:, 0]
                if np.any(lens != dec.size + _MSG_HEAD - 9) or np.any(recs[off] != 0x05):
                    raise BagError(f"{p}: {name}: a message of another size or kind than "
                                   f"its first ({dec.size} bytes): not a fixed layout")
                fields = dec.decode(recs[(off[:, None] + _MSG_HEAD + np.arange(dec.size))])
                fields["log_time"] = log
                yield {name: (dec, fields)}


def _texts(path, name, recs: np.ndarray, offsets: np.ndarray) -> list[str]:
    """The std_msgs/String texts of the message records at ``offsets`` of a chunk."""
    out = []
    for off in offsets.tolist():
        if off + _MSG_HEAD > len(recs) or recs[off] != 0x05:
            raise BagError(f"{path}: {name}: a message index points at no message")
        n = int.from_bytes(recs[off + 1:off + 9].tobytes(), "little")
        try:
            out.append(decode_string(recs[off + _MSG_HEAD:off + 9 + n].tobytes()))
        except ValueError as exc:
            raise BagError(f"{path}: {name}: {exc}") from None
    return out


def read_strings_topic(index: BagIndex, topic: str) -> list[tuple[int, str]]:
    """(log time ns, text) of a std_msgs/String topic (few messages: the ground truth)."""
    from mcap.reader import make_reader
    out = []
    for p in index.files:
        with open(p, "rb") as fh:
            for _, _, m in make_reader(fh).iter_messages(topics=[topic]):
                out.append((int(m.log_time), decode_string(m.data)))
    out.sort(key=lambda x: x[0])
    return out
