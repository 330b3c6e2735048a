"""rosbag2 (Jazzy) bag writer: a directory with ``metadata.yaml`` (version 9) and MCAP files.

MCAP is written with the ``mcap`` library (profile ``ros2``, ``ros2msg`` schemas, ``cdr``
channels with ``offered_qos_profiles`` and ``topic_type_hash`` metadata, a ``rosbag2``
metadata record with ``serialized_metadata`` at the end of every file, a ``vbi_ros`` metadata
record with the bag's custom data). Optional zstd chunk compression; splitting by size and by
duration into ``<dir>_0.mcap``, ``<dir>_1.mcap``, ...

Two ways in:

- live (recorder): ``conn = w.add_topic(topic, type, offered_qos_profiles)`` then
  ``w.write(conn, cdr_bytes, log_time_ns, publish_time_ns)`` per message;
- headless: ``w.write_batch(conn, payloads, log_times_ns)`` or ``w.write_merged([...])`` with
  ``(N, size)`` uint8 arrays from :class:`vbi_ros.bags.cdr.FixedEncoder` (records are built
  with numpy, bypassing the per-message path; the file is byte-identical to writing the same
  messages one by one).

Every completed chunk is on disk (each chunk goes to the OS in unbuffered writes), so after a
SIGKILL ``vbi_ros.bags.recover`` rebuilds a bag losing at most the chunk being filled
(``flush()`` closes it early, e.g. on a timer). Not thread-safe: call from one thread.

Paths: the bag directory is a new one (``..`` is resolved lexically first, so
``victim/new/..`` is ``victim`` and refused), or an existing empty real directory; files are
created with ``O_EXCL | O_NOFOLLOW``. While writing, the writer holds an exclusive ``flock``
on :data:`LOCK_NAME` in the directory (with its pid): ``vbi-ros bag recover`` refuses a bag
whose writer is alive, and the kernel drops the lock when the writer dies (even by SIGKILL).
:meth:`BagWriter.discard` removes exactly what the writer created (its files, the directory
and any parents it made), nothing else.
"""
from __future__ import annotations

import errno
import fcntl
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType

from vbi_ros import __version__, _yaml
from vbi_ros.bags import _gather, _mcap_bulk
from vbi_ros.bags.cdr import decode_string
from vbi_ros.bags.contract import load_contract, make_qos
from vbi_ros.bags.schemas import message_definition, type_hash
from vbi_ros.errors import BagError, ConfigError

__all__ = ["ROS_DISTRO", "PRESETS", "GROUND_TRUTH_TOPIC", "LOCK_NAME", "metadata_yaml",
           "BagWriter", "check_options", "normalize_path", "make_bag_dir", "write_metadata_yaml"]


ROS_DISTRO = "jazzy"
#: compression presets as rosbag2's MCAP plugin names them -> (mcap compression, chunk bytes).
#: mcap-python compresses zstd at its fixed default level (3) for both zstd presets.
PRESETS = {
    "none": (CompressionType.NONE, 768 * 1024),
    "zstd_fast": (CompressionType.ZSTD, 768 * 1024),
    "zstd_small": (CompressionType.ZSTD, 4 * 1024 * 1024),
}
GROUND_TRUTH_TOPIC = "/vbi/ground_truth"
#: lock file a writer holds (flock) in its bag directory while it writes
LOCK_NAME = ".vbi_ros_writer.lock"
_REC_HEAD = 9 + 22  # opcode + length + channel, sequence, log_time, publish_time
_NS = 1_000_000_000


class _DirectFile:
    """Unbuffered file sink for the mcap writer: every write goes to the OS at once."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW
                              | getattr(os, "O_CLOEXEC", 0), 0o644)
        except OSError as exc:
            raise BagError(f"{path}: cannot create ({exc.strerror})") from None
        self.pos = 0

    def write(self, data) -> int:
        view = memoryview(data).cast("B")
        done = 0
        while done < len(view):
            try:
                done += os.write(self.fd, view[done:])
            except OSError as exc:
                hint = "disk full" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else exc.strerror
                raise BagError(f"{self.path}: write failed ({hint})") from None
        self.pos += done
        return done

    def tell(self) -> int:
        return self.pos

    def flush(self) -> None:
        pass

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


#: YAML of offered_qos_profiles lists by their JSON (a bag has few distinct profiles; cost:
#: docs/performance.md, "Costs behind code choices"): bounded, cleared when full
_QOS_TEXT: dict[str, str] = {}


def _qos_text(qos: list) -> str:
    try:
        key = json.dumps(qos)
    except (TypeError, ValueError):   # not plain JSON data: no cache (YAML says what it can)
        return _yaml.safe_dump(qos, sort_keys=False, default_flow_style=False).strip()
    text = _QOS_TEXT.get(key)
    if text is None:
        text = _yaml.safe_dump(qos, sort_keys=False, default_flow_style=False).strip()
        if len(_QOS_TEXT) >= 64:
            _QOS_TEXT.clear()
        _QOS_TEXT[key] = text
    return text


#: YAML text of rosbag2 metadata's topics_with_message_count by its JSON: the runs of one
#: scenario layout (a sweep, a benchmark) have the same topics, QoS and counts, and dumping
#: them is most of what the document costs (docs/performance.md, "Costs behind code
#: choices"). Bounded, cleared when full.
_TOPICS_TEXT: dict[str, str] = {}


def _block_yaml(mapping: dict) -> str:
    return _yaml.safe_dump(mapping, sort_keys=False, default_flow_style=False) if mapping else ""


def metadata_yaml(meta: dict, key: str = "topics_with_message_count") -> str:
    """``safe_dump(meta, sort_keys=False, default_flow_style=False)`` with ``meta[key]``'s
    text cached. The top-level entries of a block mapping are independent lines at column 0,
    so the dumps of the entries before, at and after ``key`` concatenate to the same text
    (tests/bags/test_writer.py checks it, awkward strings included)."""
    if key not in meta:
        return _block_yaml(meta)
    try:
        cache_key = json.dumps(meta[key])
    except (TypeError, ValueError):   # not plain JSON data: no cache
        return _block_yaml(meta)
    part = _TOPICS_TEXT.get(cache_key)
    if part is None:
        part = _block_yaml({key: meta[key]})
        if len(_TOPICS_TEXT) >= 16:
            _TOPICS_TEXT.clear()
        _TOPICS_TEXT[cache_key] = part
    keys = list(meta)
    i = keys.index(key)
    return (_block_yaml({k: meta[k] for k in keys[:i]}) + part
            + _block_yaml({k: meta[k] for k in keys[i + 1:]}))


def _build_records(channel_ids, sequences, log_times, publish_times, payloads, sizes,
                   out=None):
    """Message records (uint8) for messages of equal payload size ``sizes`` (scalar),
    written into ``out`` (a contiguous uint8 array of n * (31 + sizes) bytes) if given."""
    n = len(log_times)
    dt = np.dtype([("op", "u1"), ("len", "<u8"), ("ch", "<u2"), ("seq", "<u4"),
                   ("log", "<u8"), ("pub", "<u8"), ("data", "u1", (sizes,))])
    rec = np.empty(n, dtype=dt) if out is None else out.view(dt)
    rec["op"] = 0x05
    rec["len"] = 22 + sizes
    rec["ch"] = channel_ids
    rec["seq"] = sequences
    rec["log"] = log_times
    rec["pub"] = publish_times
    rec["data"] = payloads
    return rec.view(np.uint8).reshape(n, -1)


def _as_payloads(payloads) -> np.ndarray:
    if isinstance(payloads, np.ndarray):
        arr = payloads
    else:
        items = [bytes(p) for p in payloads]
        if items and any(len(p) != len(items[0]) for p in items):
            raise ValueError("write_batch needs payloads of one size; write varying sizes "
                             "with write()")
        arr = np.frombuffer(b"".join(items), dtype=np.uint8).reshape(len(items), -1) \
            if items else np.zeros((0, 0), np.uint8)
    if arr.ndim != 2 or arr.dtype != np.uint8:
        raise ValueError(f"payloads must be an (N, size) uint8 array, got {arr.dtype} {arr.shape}")
    return arr


class _Topic:
    __slots__ = ("id", "name", "type", "qos", "hash", "msgdef", "count", "file_count",
                 "channel", "seq")

    def __init__(self, cid, name, msgtype, qos, type_hash_, msgdef):
        self.id, self.name, self.type, self.qos = cid, name, msgtype, qos
        self.hash, self.msgdef = type_hash_, msgdef
        self.count = 0
        self.file_count = 0
        self.channel = None  # channel id in the open file
        self.seq = 0


class BagWriter:
    """Write a rosbag2 Jazzy MCAP bag directory.

    ``path``: bag directory to create (must not exist, or be empty); ``compression``: one of
    :data:`PRESETS`; ``max_bag_size`` (bytes, 0 = no split): start a new file before a
    message would take the current one past it, counting what closing it would add (its
    open chunk uncompressed, indexes, summary, metadata), so every file stays under it
    (but holds at least one message; compressed files end up smaller by up to what one
    chunk saves); ``max_bag_duration`` (s, 0 = no
    split): start a new file once a message is more than this after the file's first;
    ``chunk_size`` (bytes) overrides the preset's; ``custom_data``: string map stored in
    metadata.yaml ``custom_data`` and in a ``vbi_ros`` MCAP metadata record; ``sim_epoch``
    (s) is stored as ``vbi_ros.sim_epoch``.
    """

    def __init__(self, path, *, compression: str = "none", max_bag_size: int = 0,
                 max_bag_duration: float = 0.0, chunk_size: int | None = None,
                 custom_data: dict[str, str] | None = None, sim_epoch: float | None = None):
        max_bag_size, max_bag_duration = check_options(compression, max_bag_size,
                                                       max_bag_duration)
        self.compression = compression
        self._ctype, preset_chunk = PRESETS[compression]
        self.chunk_size = int(chunk_size) if chunk_size else preset_chunk
        if self.chunk_size < 1:
            raise ConfigError(f"chunk_size {chunk_size!r} must be > 0 (bytes)")
        self.max_bag_size = int(max_bag_size)
        self.max_bag_duration_ns = int(round(float(max_bag_duration) * _NS))
        self.path, self.created_dirs = make_bag_dir(path)
        self._created_files: list[Path] = []
        self._lock_fd = -1
        try:
            self._lock_fd = _take_lock(self.path)
            self._created_files.append(self.path / LOCK_NAME)
            self._init(custom_data, sim_epoch)
        except BaseException:
            self.discard()
            raise

    def _init(self, custom_data, sim_epoch) -> None:
        contract = load_contract()
        self.custom_data: dict[str, str] = {
            "vbi_ros.version": __version__,
            "vbi_ros.contract_version": str(contract.version),
            "vbi_ros.sim_epoch": repr(float(contract.sim_epoch_default if sim_epoch is None
                                            else sim_epoch)),
        }
        for k, v in (custom_data or {}).items():
            self.set_custom_data(k, v)
        self._contract = contract
        self._topics: dict[str, _Topic] = {}
        self._conns: list[_Topic] = []
        self._files: list[dict] = []  # closed files: path, starting_time, duration, count
        self._mcap: _mcap_bulk.PublicFile | None = None
        self._sink: _DirectFile | None = None
        self._file: dict | None = None
        self._start: int | None = None    # log time span of the whole bag (ns)
        self._end: int | None = None
        self.failed: BagError | None = None
        self.fail_reason: str | None = None
        self.closed = False
        self._open_file()

    # -- topics --------------------------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, offered_qos_profiles: list[dict] | None = None,
                  *, msgdef: str | None = None, rihs01: str | None = None) -> int:
        """Register a topic; returns the connection id for :meth:`write`.

        Contract types use the shipped ``ros2msg`` text and hash; other types need ``msgdef``
        or are looked up in rosbags' Jazzy typestore. ``offered_qos_profiles`` default: the
        contract's profile for the topic (or a reliable/volatile depth-10 profile).
        """
        self._check_open()
        if topic in self._topics:
            t = self._topics[topic]
            if t.type != msgtype:
                raise BagError(f"{self.path}: topic {topic} already added with type {t.type}")
            return t.id
        if not topic.startswith("/"):
            raise ConfigError(f"topic {topic!r} must be an absolute name starting with '/'")
        if msgdef is None or rihs01 is None:
            d, h = _definition(msgtype)
            msgdef = d if msgdef is None else msgdef
            rihs01 = h if rihs01 is None else rihs01
        if offered_qos_profiles is None:
            found = self._contract.find(topic)
            offered_qos_profiles = [found[0].qos() if found else make_qos()]
        t = _Topic(len(self._conns), topic, msgtype, list(offered_qos_profiles), rihs01, msgdef)
        self._topics[topic] = t
        self._conns.append(t)
        self._register(t)
        self._update_reserve()
        return t.id

    def _register(self, t: _Topic) -> None:
        m = self._mcap
        assert m is not None   # topics are registered in the open file
        sid = self._schemas.get(t.type)
        if sid is None:
            sid = m.register_schema(t.type, "ros2msg", t.msgdef.encode("utf-8"))
            self._schemas[t.type] = sid
        qos_text = _qos_text(t.qos)
        t.channel = m.register_channel(t.name, "cdr", sid, {
            "offered_qos_profiles": qos_text, "topic_type_hash": t.hash})

    # -- custom data -----------------------------------------------------------------------
    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` (strings) in metadata.yaml custom_data and the MCAP record."""
        if not isinstance(key, str) or not isinstance(value, str):
            raise ConfigError(f"custom data {key!r}: keys and values must be strings")
        self.custom_data[key] = value
        mcap = getattr(self, "_mcap", None)   # None while __init__ sets the first items
        if mcap is not None:
            mcap.add_metadata("vbi_ros", dict(self.custom_data))
            self._update_reserve()

    def set_ground_truth(self, ground_truth: dict | str) -> None:
        """Store the ground truth (dict or JSON text); its ``scenario`` and ``sim_epoch``
        entries, if present, also go to ``vbi_ros.scenario`` / ``vbi_ros.sim_epoch``."""
        text = ground_truth if isinstance(ground_truth, str) else json.dumps(ground_truth)
        try:
            gt = json.loads(text)
        except ValueError:
            raise ConfigError("ground truth is not valid JSON") from None
        self.custom_data["vbi_ros.ground_truth"] = text
        if isinstance(gt, dict):
            if "scenario" in gt:
                self.custom_data["vbi_ros.scenario"] = json.dumps(gt["scenario"])
            if isinstance(gt.get("sim_epoch"), (int, float)):
                self.custom_data["vbi_ros.sim_epoch"] = repr(float(gt["sim_epoch"]))
        mcap = self._mcap
        if mcap is not None:
            mcap.add_metadata("vbi_ros", dict(self.custom_data))
            self._update_reserve()

    # -- writing ---------------------------------------------------------------------------
    def write(self, conn: int, data, log_time: int, publish_time: int | None = None) -> None:
        """Write one serialized (CDR) message; times in integer ns (log = receive time)."""
        self._check_open()
        t = self._conns[conn]
        log_time = int(log_time)
        if self._needs_split(log_time, _REC_HEAD + 16 + len(data)):
            self._split()
        t.seq += 1
        mcap = self._mcap
        assert mcap is not None   # open: _check_open, and a split opens the next file
        try:
            mcap.add_message(t.channel, log_time, data,
                                   log_time if publish_time is None else int(publish_time), t.seq)
        except BagError as exc:
            self._fail(exc)
        self._account(t, 1, log_time, log_time)
        if t.name == GROUND_TRUTH_TOPIC:
            try:
                self.set_ground_truth(decode_string(bytes(data)))
            except (ValueError, ConfigError):
                pass  # not JSON: recorded as a message only
            except BagError as exc:
                self._fail(exc)

    def write_batch(self, conn: int, payloads, log_times, publish_times=None) -> None:
        """Write N messages of one topic: ``payloads`` (N, size) uint8 (or N equal-size
        bytes), ``log_times`` (N,) int ns (non-decreasing keeps the file in time order)."""
        self.write_merged([(conn, payloads, log_times, publish_times)])

    def write_merged(self, batches) -> None:
        """Write several topics' batches merged in log-time order (stable: ties keep the
        order of ``batches``). Each item: ``(conn, payloads, log_times[, publish_times])``."""
        self._check_open()
        groups = []
        for item in batches:
            conn, payloads, log_times = item[0], item[1], item[2]
            pub = item[3] if len(item) > 3 else None
            t = self._conns[conn]
            arr = _as_payloads(payloads)
            log = np.asarray(log_times, dtype=np.int64).reshape(-1)
            pub = log if pub is None else np.asarray(pub, dtype=np.int64).reshape(-1)
            if not (arr.shape[0] == log.shape[0] == pub.shape[0]):
                raise ValueError(f"{t.name}: {arr.shape[0]} payloads, {log.shape[0]} log times, "
                                 f"{pub.shape[0]} publish times: must be equal")
            if log.size and log.min() < 0:
                raise ValueError(f"{t.name}: log times must be >= 0 ns")
            if log.size:
                groups.append((t, arr, log, pub))
        if not groups:
            return
        all_log = np.concatenate([g[2] for g in groups])
        gid = np.concatenate([np.full(len(g[2]), i) for i, g in enumerate(groups)])
        order = np.argsort(all_log, kind="stable")
        g_sorted = gid[order]
        sizes = np.array([_REC_HEAD + g[1].shape[1] for g in groups])[g_sorted]
        ends_all = np.cumsum(sizes)
        starts_all = ends_all - sizes
        # the records of all groups, group after group, in one buffer; each piece of the
        # merged stream is then one compiled gather of its records in time order, or (without
        # numba, the reference path: same bytes) one bytes join of per-record bytes slices
        # (cheaper to make and join than memoryview slices; no per-byte scatter)
        rows: list = []
        gather = _gather.AVAILABLE
        if gather:
            src = np.empty(int(sum(len(g[2]) * (_REC_HEAD + g[1].shape[1]) for g in groups)),
                           np.uint8)
            offs, base = [], 0
        for t, arr, log, pub in groups:
            n = len(log)
            seq = (t.seq + 1 + np.arange(n)) & 0xFFFFFFFF
            t.seq += n
            size = _REC_HEAD + arr.shape[1]
            if gather:
                _build_records(t.channel, seq, log, pub, arr, arr.shape[1],
                               out=src[base:base + n * size])
                offs.append(base + size * np.arange(n, dtype=np.int64))
                base += n * size
                continue
            flat = _build_records(t.channel, seq, log, pub, arr, arr.shape[1]).tobytes()
            rows.extend([flat[i:i + size] for i in range(0, n * size, size)])
        if gather:
            src_off = np.concatenate(offs)[order]
        else:
            order_list = order.tolist()
        # topics of the groups (two items of one topic share its channel and counts)
        topics: list[_Topic] = []
        t_of_group = np.empty(len(groups), dtype=np.int64)
        for i, g in enumerate(groups):
            j = next((j for j, t in enumerate(topics) if t is g[0]), None)
            if j is None:
                j = len(topics)
                topics.append(g[0])
            t_of_group[i] = j
        t_sorted = t_of_group[g_sorted]
        log_sorted = all_log[order]
        k = 0
        n_total = len(order)
        while k < n_total:
            if self._needs_split(int(log_sorted[k]), int(sizes[k]) + 16):
                self._split()
            end = self._piece_end(log_sorted, ends_all, starts_all, k)
            lo_b = int(starts_all[k])
            data: np.ndarray | bytes   # the piece's records, end to end
            if gather:
                data = _gather.gather_bytes(src, src_off[k:end], sizes[k:end])
            else:
                data = b"".join([rows[i] for i in order_list[k:end]])
            # per topic in the piece (time-sorted): its records in order, first and last
            tsel, lsel = t_sorted[k:end], log_sorted[k:end]
            perm = np.argsort(tsel, kind="stable")
            counts = np.bincount(tsel, minlength=len(topics))
            begin = np.cumsum(counts) - counts
            present = np.flatnonzero(counts)
            firsts = perm[begin[present]]
            lasts = perm[begin[present] + counts[present] - 1]
            rel = starts_all[k:end] - lo_b
            by_channel = []
            for j in present[np.argsort(firsts, kind="stable")]:  # first appearance
                sel = perm[begin[j]:begin[j] + counts[j]]
                by_channel.append((topics[j].channel, lsel[sel], rel[sel]))
            mcap = self._mcap
            assert mcap is not None   # checked open above; a split opens the next file
            try:
                mcap.add_records(data, by_channel, end - k, int(lsel[0]), int(lsel[-1]))
            except BagError as exc:
                self._fail(exc)
            for j, c, lo_i, hi_i in zip(present.tolist(), counts[present].tolist(),
                                        lsel[firsts].tolist(), lsel[lasts].tolist()):
                self._account(topics[j], c, lo_i, hi_i)
            k = end

    def _piece_end(self, log_sorted, ends_all, starts_all, k) -> int:
        """End (exclusive) of the run from message k that fits the open chunk and file."""
        base = int(starts_all[k])
        mcap, f = self._mcap, self._file
        assert mcap is not None and f is not None   # a file is open while writing
        pending = mcap.pending_bytes()
        # the chunk is finalized after the first message that takes it past chunk_size
        room = self.chunk_size - pending
        end = int(np.searchsorted(ends_all, base + room, side="right")) + 1
        end = min(end, len(log_sorted))
        if self.max_bag_size:
            used = self._projected_size()
            # the messages that keep the file under the limit (at least one: a file holds
            # one message however large, and _needs_split has split before it if it could)
            grow = ends_all[k:end] - base + 16 * np.arange(1, end - k + 1)
            lim = k + int(np.searchsorted(grow, self.max_bag_size - used, side="left"))
            end = min(end, max(lim, k + 1))
        if self.max_bag_duration_ns:
            start = f["start"] if f["start"] is not None else int(log_sorted[k])
            lim = int(np.searchsorted(log_sorted, start + self.max_bag_duration_ns, side="right"))
            end = min(end, max(lim, k + 1))
        return min(max(end, k + 1), len(log_sorted))

    def flush(self) -> None:
        """Finish the open chunk and hand it to the OS (it then survives a SIGKILL)."""
        self._check_open()
        mcap = self._mcap
        assert mcap is not None   # open: _check_open
        try:
            mcap.flush()
        except BagError as exc:
            self._fail(exc)

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return {t.name: t.count for t in self._conns}

    @property
    def files(self) -> list[Path]:
        """MCAP files written so far (the open one last)."""
        names = [f["path"] for f in self._files] + ([self._file["path"]] if self._file else [])
        return [self.path / n for n in names]

    # -- internals -------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self.failed is not None:
            raise self.failed
        if self.closed:
            raise BagError(f"{self.path}: the bag writer is closed")

    def _fail(self, exc: BagError):
        """A write failed (disk full, I/O error): keep the finished files valid, then raise."""
        for t in self._conns:  # the broken file's messages are not in the bag
            t.count -= t.file_count
            t.file_count = 0
        done = [f for f in self._files if f["count"]]
        self._start = min((f["start"] for f in done), default=None)
        self._end = max((f["start"] + f["duration"] for f in done), default=None)
        self.fail_reason = str(exc)
        broken = self._file["path"] if self._file is not None else "the open file"
        self.failed = BagError(
            f"{exc}; the files before {broken} are complete, metadata.yaml lists "
            f"only them (run `vbi-ros bag recover {self.path}` after freeing space to salvage "
            f"{broken})")
        try:
            if self._sink is not None:
                self._sink.close()
        finally:
            self._mcap = None
            self._file = None
            try:
                self._write_metadata_yaml()
            except OSError:
                pass
            self._release_lock()      # a dead writer: `bag recover` may now take the bag
        raise self.failed

    def _account(self, t: _Topic, n: int, lo: int, hi: int) -> None:
        t.count += n
        t.file_count += n
        f = self._file
        assert f is not None   # messages go to the open file
        f["count"] += n
        f["start"] = lo if f["start"] is None else min(f["start"], lo)
        f["end"] = hi if f["end"] is None else max(f["end"], hi)
        self._start = lo if self._start is None else min(self._start, lo)
        self._end = hi if self._end is None else max(self._end, hi)

    def _projected_size(self) -> int:
        """File size if closed now: written + open chunk + its message index + summary."""
        mcap, sink = self._mcap, self._sink
        assert mcap is not None and sink is not None   # only asked while a file is open
        chunks = mcap.chunk_count() + 1  # each chunk: a ChunkIndex in the summary
        return (sink.tell() + mcap.pending_bytes()
                + 16 * mcap.pending_messages() + self._reserve
                + chunks * (90 + 26 * len(self._conns)))

    def _update_reserve(self) -> None:
        """Bytes the close adds beyond the data: summary (schemas, channels, statistics,
        indexes) and the metadata records; recomputed when topics or custom data change.
        Only size splitting needs it (dumping the metadata YAML for every new topic is
        costly: docs/performance.md), so without ``max_bag_size`` it is not computed."""
        if not self.max_bag_size:
            self._reserve = 0
            return
        schemas = sum(len(t.msgdef.encode()) + len(t.type) + 20
                      for t in {t.type: t for t in self._conns}.values())
        channels = sum(len(t.name) + 400 for t in self._conns)
        meta = len(_yaml.safe_dump(self._metadata(), sort_keys=False)) + 200
        custom = sum(len(k) + len(v) + 8 for k, v in self.custom_data.items())
        self._reserve = schemas + channels + meta + custom + 64 * len(self._conns) + 1024
        if self.max_bag_size and 2 * self._reserve > self.max_bag_size:
            raise BagError(f"{self.path}: max_bag_size {self.max_bag_size} B is too small for "
                           f"this bag: each file needs ~{self._reserve} B of schemas, channels "
                           f"and metadata; use at least {2 * self._reserve} B")

    def _needs_split(self, log_time: int, extra: int) -> bool:
        f = self._file
        assert f is not None   # asked before writing to the open file
        if f["count"] == 0:
            return False
        if self.max_bag_size and self._projected_size() + extra >= self.max_bag_size:
            return True
        return bool(self.max_bag_duration_ns and f["start"] is not None
                    and log_time - f["start"] > self.max_bag_duration_ns)

    def _open_file(self) -> None:
        name = f"{self.path.name}_{len(self._files)}.mcap"
        self._sink = sink = _DirectFile(self.path / name)
        self._created_files.append(sink.path)
        self._mcap = mcap = _mcap_bulk.file_class()(sink, chunk_size=self.chunk_size,
                                                      compression=self._ctype)
        self._file = {"path": name, "start": None, "end": None, "count": 0}
        self._schemas: dict[str, int] = {}
        try:
            mcap.start(profile="ros2", library=f"vbi_ros {__version__} (mcap-python)")
            mcap.add_metadata("vbi_ros", dict(self.custom_data))
            for t in self._conns:
                t.file_count = 0
                self._register(t)
            self._update_reserve()
        except BagError as exc:
            self._fail(exc)

    def _close_file(self) -> None:
        f, mcap, sink = self._file, self._mcap, self._sink
        assert f is not None and mcap is not None and sink is not None   # the open file
        info = {"path": f["path"], "start": f["start"] or 0,
                "duration": (f["end"] - f["start"]) if f["count"] else 0, "count": f["count"]}
        try:
            mcap.add_metadata("vbi_ros", dict(self.custom_data))
            meta = self._metadata(extra=[info])
            text = metadata_yaml(meta)
            self._last_meta = (meta, text)   # metadata.yaml nests the same document
            mcap.add_metadata("rosbag2", {"serialized_metadata": text})
            mcap.finish()
        except BagError as exc:
            self._fail(exc)
        sink.close()
        self._files.append(info)
        self._mcap = None
        self._file = None

    def _split(self) -> None:
        self._close_file()
        self._open_file()

    def _metadata(self, extra: Sequence[dict] = ()) -> dict:
        files = list(self._files) + list(extra)
        return {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": (self._end - self._start)
                         if self._start is not None and self._end is not None else 0},
            "starting_time": {"nanoseconds_since_epoch": self._start or 0},
            "message_count": sum(t.count for t in self._conns),
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.type, "serialization_format": "cdr",
                                    "offered_qos_profiles": t.qos,
                                    "type_description_hash": t.hash},
                 "message_count": t.count} for t in self._conns],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [f["path"] for f in files],
            "files": [{"path": f["path"],
                       "starting_time": {"nanoseconds_since_epoch": f["start"]},
                       "duration": {"nanoseconds": f["duration"]},
                       "message_count": f["count"]} for f in files],
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": ROS_DISTRO,
        }

    def _write_metadata_yaml(self) -> None:
        meta = self._metadata()
        last = getattr(self, "_last_meta", None)
        text = last[1] if last is not None and last[0] == meta else None
        write_metadata_yaml(self.path, meta, text)
        if self.path / "metadata.yaml" not in self._created_files:
            self._created_files.append(self.path / "metadata.yaml")

    def _release_lock(self) -> None:
        if self._lock_fd >= 0:
            try:
                os.unlink(self.path / LOCK_NAME)
            except OSError:
                pass
            os.close(self._lock_fd)   # closing drops the flock
            self._lock_fd = -1

    def close(self) -> dict[str, int]:
        """Finish the open file and write metadata.yaml; returns messages per topic."""
        if self.closed:
            return self.counts
        if self.failed is not None:
            raise self.failed
        self._close_file()
        try:
            self._write_metadata_yaml()
        except OSError as exc:
            raise BagError(f"{self.path / 'metadata.yaml'}: cannot write ({exc.strerror})") from None
        self.closed = True
        self._release_lock()
        return self.counts

    def abort(self) -> None:
        """Stop without finishing: close the open file, write no metadata.yaml (so the
        directory does not pass for a complete bag; ``vbi-ros bag recover`` can still
        salvage it)."""
        sink = getattr(self, "_sink", None)   # None if __init__ failed before opening
        if sink is not None:
            sink.close()
        self.closed = True
        self._release_lock()

    def discard(self) -> None:
        """Stop and remove exactly what this writer created: its MCAP files, metadata.yaml,
        the lock file, and the directories it made (if they are then empty)."""
        self.abort()
        for f in reversed(self._created_files):
            try:
                os.unlink(f)
            except FileNotFoundError:
                pass
            except OSError:
                pass
        tmp = self.path / "metadata.yaml.tmp"
        if tmp.is_file() and not tmp.is_symlink():
            tmp.unlink(missing_ok=True)
        for d in self.created_dirs:      # deepest first
            try:
                os.rmdir(d)
            except OSError:
                break                    # not empty (someone else's files) or gone: keep it

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *_):
        if exc_type is None:
            self.close()
        elif not self.closed and self.failed is None and self._mcap is not None:
            try:
                self.close()  # keep what was written
            except BagError:
                pass


def check_options(compression: str = "none", max_bag_size: int = 0,
                  max_bag_duration: float = 0.0) -> tuple[int, float]:
    """The compression preset and split limits as :class:`BagWriter` takes them (``bytes``,
    ``s``; 0 = no split); returns ``(max_bag_size, max_bag_duration)``.

    Raises:
        ConfigError: a preset not in :data:`PRESETS`, a size that is not an integer >= 0, a
            duration that is not a finite number >= 0."""
    if compression not in PRESETS:
        raise ConfigError(f"compression {compression!r} is not one of {', '.join(PRESETS)}")
    if isinstance(max_bag_size, bool) or not (isinstance(max_bag_size, (int, np.integer))
                                              and max_bag_size >= 0):
        raise ConfigError(f"max_bag_size {max_bag_size!r} must be an integer >= 0 (bytes)")
    try:
        duration = float(max_bag_duration)
    except (TypeError, ValueError):
        duration = float("nan")
    if isinstance(max_bag_duration, bool) or not (duration >= 0 and np.isfinite(duration)):
        raise ConfigError(f"max_bag_duration {max_bag_duration!r} must be a number >= 0 (s)")
    return int(max_bag_size), duration


def normalize_path(path) -> Path:
    """``path`` made absolute with ``.`` and ``..`` resolved lexically (``a/new/..`` is
    ``a``): what a user means by it, and what the existence checks look at."""
    return Path(os.path.normpath(os.path.abspath(os.fspath(path))))


def make_bag_dir(path) -> tuple[Path, list[Path]]:
    """Create a bag directory: new, or an existing empty real directory (not a symlink).

    Returns ``(normalized path, directories created, deepest first)``. Raises BagError if
    ``path`` exists otherwise or cannot be created."""
    raw = os.fspath(path)
    p = normalize_path(raw)
    if p == p.parent or not p.name:
        raise BagError(f"{raw}: not a name for a new bag directory")
    missing = []
    q = p.parent
    while not os.path.lexists(q) and q != q.parent:
        missing.append(q)
        q = q.parent
    created: list[Path] = []
    try:
        for d in reversed(missing):
            os.mkdir(d)
            created.insert(0, d)
        try:
            os.mkdir(p)
            created.insert(0, p)
        except FileExistsError:
            st = os.lstat(p)
            import stat as _stat
            if not _stat.S_ISDIR(st.st_mode):
                raise BagError(f"{raw}: already exists and is not a directory; a bag needs a "
                               "new directory") from None
            if any(os.scandir(p)):
                raise BagError(f"{raw}: already exists; a bag needs a new (or empty) "
                               "directory") from None
    except OSError as exc:
        for d in created:
            try:
                os.rmdir(d)
            except OSError:
                pass
        raise BagError(f"{raw}: cannot create the bag directory ({exc.strerror})") from None
    except BagError:
        for d in created:
            try:
                os.rmdir(d)
            except OSError:
                pass
        raise
    return p, created


def _take_lock(bag_dir: Path) -> int:
    """Create and flock the writer's lock file (holding this pid); returns its fd."""
    path = bag_dir / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW
                     | getattr(os, "O_CLOEXEC", 0), 0o644)
    except OSError as exc:
        raise BagError(f"{path}: cannot create the writer's lock file ({exc.strerror})") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.write(fd, f"{os.getpid()}\n".encode())
    except OSError as exc:
        os.close(fd)
        os.unlink(path)
        hint = "disk full" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else exc.strerror
        raise BagError(f"{path}: cannot lock ({hint})") from None
    return fd


def write_metadata_yaml(bag_dir: Path, info: dict, info_text: str | None = None) -> None:
    """Write ``metadata.yaml`` atomically (temp file + rename). ``info_text``: the block
    YAML of ``info`` when already dumped (the MCAP's rosbag2 record holds it): nested under
    the top key by indenting every line (block YAML's structure is relative indentation;
    quoted scalars ignore their continuation lines' indentation), not dumped again."""
    if info_text is None:
        text = _yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False,
                              default_flow_style=False)
    else:
        text = "rosbag2_bagfile_information:\n" + "".join(
            "  " + line if line.strip() else line for line in info_text.splitlines(True))
    tmp = Path(bag_dir) / "metadata.yaml.tmp"
    try:
        os.unlink(tmp)      # a stale one (a symlink, say) is never written through
    except FileNotFoundError:
        pass
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, Path(bag_dir) / "metadata.yaml")


def _definition(msgtype: str) -> tuple[str, str]:
    """(ros2msg text, RIHS01) of a type: shipped for contract types, else rosbags' typestore."""
    try:
        return message_definition(msgtype), type_hash(msgtype)
    except (BagError, ValueError):
        pass
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        text = store.generate_msgdef(msgtype, ros_version=2)[0]
        return text, store.hash_rihs01(msgtype)
    except Exception:  # noqa: BLE001 - rosbags raises several types for unknown names
        raise BagError(f"unknown message type {msgtype!r}: not in the contract nor in the "
                       "ROS 2 Jazzy typestore; pass msgdef= and rihs01=") from None
