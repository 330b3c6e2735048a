"""Recover a bag whose writer died (SIGKILL, power loss) or whose files were damaged:
``vbi-ros bag recover DIR``.

Only checked data is kept. Each MCAP file of the bag is walked record by record; every chunk
whose uncompressed CRC matches is kept, wherever it is (after a corrupt record the walk
resynchronises on the next chunk that checks out, so one flipped bit costs one chunk, not the
rest of the file). Schemas and channels come from CRC-checked chunks and from the summary
section when the footer's summary CRC matches. Records outside chunks carry no CRC: they are
not trusted (messages and metadata records outside chunks are dropped; the ``vbi_ros``
metadata record is used only when it agrees with the checked ground-truth message).

Rules: a bag whose writer still holds its lock (:data:`vbi_ros.bags.writer.LOCK_NAME`) is
refused (a lock left by a killed writer is released by the kernel and taken over); only the
bag's own files are touched (listed in metadata.yaml or named ``<dir>_<N>.mcap``; others are
reported and left alone); a file is replaced only by a rebuilt one that reads back strictly,
and the original is kept under a new unique name ``<name>.damaged[.N]`` (never overwriting
one); an unreadable file is left as it is; an existing metadata.yaml is kept as
``metadata.yaml.orig[.N]`` before the rebuilt one replaces it, and its custom data (the ground
truth) is kept when it parses. The report says per file what was kept and what was lost.
"""
from __future__ import annotations

import fcntl
import json
import os
import re
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import IO, cast

import numpy as np
import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema, Statistics
from mcap.stream_reader import breakup_chunk
from mcap.writer import Writer as McapWriter

from vbi_ros import _yaml
from vbi_ros.bags.cdr import decode_string
from vbi_ros.bags.files import open_bag_file
from vbi_ros.bags.integrity import RECOVERY_KEY
from vbi_ros.bags.reader import McapScan, read_metadata_yaml, scan_mcap
from vbi_ros.bags.writer import (
    GROUND_TRUTH_TOPIC,
    LOCK_NAME,
    PRESETS,
    ROS_DISTRO,
    _DirectFile,
    write_metadata_yaml,
)
from vbi_ros.errors import BagError

__all__ = ["MAGIC", "FileReport", "RecoveryReport", "rebuild_metadata", "recover"]

MAGIC = b"\x89MCAP0\r\n"
_COMPRESSIONS = ("", "zstd", "lz4")
#: largest chunk (uncompressed) accepted when resynchronising on corrupt data
_MAX_CHUNK = 1 << 31


# -- reporting --------------------------------------------------------------------------------
@dataclass
class FileReport:
    """What recovery found and did for one file."""

    name: str
    status: str                  # intact | rebuilt | dropped | ignored | unreadable
    kept_messages: int = 0
    kept_chunks: int = 0
    bad_chunks: int = 0          # chunk records that failed their CRC / decompression
    lost_bytes: int = 0          # bytes outside any valid record (corrupt or cut off)
    expected_messages: int | None = None   # by the file's checked summary, when it has one
    orphan_messages: int = 0     # in valid chunks, but their channel/schema was lost
    unchecked_dropped: int = 0   # messages outside chunks (no CRC): not trusted
    original: str | None = None  # where the damaged original was kept
    why: str = ""

    @property
    def lost_messages(self) -> int | None:
        """Messages the file had and the rebuilt one lacks (None: not known)."""
        if self.expected_messages is None:
            return None
        return max(0, self.expected_messages - self.kept_messages)

    def line(self) -> str:
        if self.status == "intact":
            return f"  intact {self.name}: {self.kept_messages} messages"
        if self.status in ("ignored", "unreadable"):
            return f"  {self.status} {self.name}: {self.why}"
        parts = [f"kept {self.kept_messages} messages from {self.kept_chunks} valid chunk(s)"]
        lost = []
        if self.bad_chunks:
            lost.append(f"{self.bad_chunks} chunk(s) failing their CRC")
        if self.lost_bytes:
            lost.append(f"{self.lost_bytes} byte(s) of corrupt or cut-off data")
        if self.orphan_messages:
            lost.append(f"{self.orphan_messages} message(s) whose channel definition was lost")
        if self.unchecked_dropped:
            lost.append(f"{self.unchecked_dropped} unchecked message(s) outside chunks")
        if self.lost_messages is not None:
            lost.append(f"{self.lost_messages} of {self.expected_messages} messages by its "
                        "checked summary")
        elif self.bad_chunks or self.lost_bytes:
            lost.append("message count of the lost part unknown (no checked summary)")
        parts.append("lost " + ", ".join(lost) if lost else "lost nothing checked")
        if self.why:
            parts.append(self.why)
        if self.original:
            parts.append(f"original kept as {self.original}")
        return f"  {self.status} {self.name}: " + "; ".join(parts)

    def as_dict(self) -> dict:
        return {"status": self.status, "kept_messages": self.kept_messages,
                "kept_chunks": self.kept_chunks, "bad_chunks": self.bad_chunks,
                "lost_bytes": self.lost_bytes, "lost_messages": self.lost_messages,
                "orphan_messages": self.orphan_messages, "original": self.original}


@dataclass
class RecoveryReport:
    """What :func:`recover` did."""

    path: Path
    files: list = field(default_factory=list)        # FileReport per file considered
    messages: int = 0                                # messages in the recovered bag
    metadata_backup: str | None = None               # where the old metadata.yaml went
    custom_source: str = ""                          # where the custom data came from
    changed: bool = False                            # anything rewritten

    def _names(self, status):
        return [f.name for f in self.files if f.status == status]

    @property
    def rebuilt(self) -> list:
        return self._names("rebuilt")

    @property
    def intact(self) -> list:
        return self._names("intact")

    @property
    def dropped(self) -> list:
        return self._names("dropped")

    @property
    def ignored(self) -> list:
        return self._names("ignored") + self._names("unreadable")

    def summary(self) -> str:
        """A few lines for the command line."""
        kept = [f for f in self.files if f.status in ("intact", "rebuilt")]
        head = (f"recovered {self.path}: {self.messages} messages in {len(kept)} file(s)"
                if self.changed else
                f"{self.path}: complete, nothing to recover ({self.messages} messages in "
                f"{len(kept)} file(s))")
        lines = [head] + [f.line() for f in self.files]
        if self.metadata_backup:
            lines.append(f"  metadata.yaml rebuilt; the previous one kept as "
                         f"{self.metadata_backup}")
        if self.custom_source and self.changed:
            lines.append(f"  custom data (ground truth) from {self.custom_source}")
        return "\n".join(lines)


# -- scanning -----------------------------------------------------------------------------------
@dataclass
class _FileScan:
    scan: McapScan
    report: FileReport
    intact: bool
    compression: str = "none"
    meta_record: dict | None = None   # the (unchecked) vbi_ros metadata record, if any


def _u64(buf, pos):
    return int.from_bytes(buf[pos:pos + 8], "little")


def _try_chunk(buf, pos: int, size: int):
    """A CRC-checked chunk record starting at ``pos`` (its opcode byte): ``(records, end)``
    or None. Its fields are read from the body (the record length is checked against them
    but a wrong length alone does not lose the chunk: the CRC vouches for the content)."""
    body = pos + 9
    if body + 8 * 3 + 4 + 4 > size:
        return None
    usize = _u64(buf, body + 16)
    crc = int.from_bytes(buf[body + 24:body + 28], "little")
    clen = int.from_bytes(buf[body + 28:body + 32], "little")
    if crc == 0 or usize > _MAX_CHUNK or clen > 8:   # CRC 0 = "not computed": unchecked
        return None
    try:
        compression = bytes(buf[body + 32:body + 32 + clen]).decode("ascii")
    except UnicodeDecodeError:
        return None
    if compression not in _COMPRESSIONS:
        return None
    dpos = body + 32 + clen
    if dpos + 8 > size:
        return None
    dlen = _u64(buf, dpos)
    end = dpos + 8 + dlen
    if end > size or (compression == "" and dlen != usize):
        return None
    try:
        chunk = Chunk.read(ReadDataStream(BytesIO(buf[body:end])))
        if chunk.compression == "":
            if zlib.crc32(chunk.data) != chunk.uncompressed_crc:
                return None
        records = breakup_chunk(chunk, validate_crc=True)
    except Exception:  # noqa: BLE001 - corrupt data makes the mcap library raise many types
        return None
    return records, end, compression


def _read_summary(buf, size: int, scan: McapScan) -> tuple[dict, dict, int | None, int | None]:
    """Schemas, channels, message count and summary start from a summary section whose
    footer CRC checks out (else empty). The CRC covers the summary start .. footer fields."""
    if size < 8 + 9 + 20 + 8 or bytes(buf[size - 8:]) != MAGIC:
        return {}, {}, None, None
    fpos = size - 8 - 9 - 20
    if buf[fpos] != Opcode.FOOTER or _u64(buf, fpos + 1) != 20:
        return {}, {}, None, None
    footer = Footer.read(ReadDataStream(BytesIO(buf[fpos + 9:fpos + 29])))
    start = footer.summary_start
    if start == 0 or footer.summary_crc == 0 or not (8 <= start <= fpos):
        return {}, {}, None, None
    if zlib.crc32(buf[start:fpos + 9 + 16]) != footer.summary_crc:
        return {}, {}, None, None
    schemas, channels, count = {}, {}, None
    pos = start
    while pos + 9 <= fpos:
        op, length = buf[pos], _u64(buf, pos + 1)
        end = pos + 9 + length
        if end > fpos:
            break
        body = ReadDataStream(BytesIO(buf[pos + 9:end]))
        try:
            if op == Opcode.SCHEMA:
                s = Schema.read(body)
                schemas[s.id] = s
            elif op == Opcode.CHANNEL:
                c = Channel.read(body)
                channels[c.id] = c
            elif op == Opcode.STATISTICS:
                count = Statistics.read(body).message_count
        except Exception:  # noqa: BLE001 - CRC matched, so this is a format we do not read
            pass
        pos = end
    return schemas, channels, count, start


def _scan_file(path: Path) -> _FileScan:
    """Walk one file, keeping every CRC-checked chunk (BagError: cannot be read at all)."""
    name = path.name
    rep = FileReport(name, "rebuilt")
    scan = McapScan(path)
    try:   # a regular file, not followed through a symlink, never blocking on a FIFO
        with open_bag_file(path, follow_symlinks=False) as fh:
            buf = fh.read()
    except FileNotFoundError:
        raise BagError("gone while recovering") from None
    except OSError as exc:
        raise BagError(f"cannot read ({exc.strerror})") from None
    size = len(buf)
    scan.size = size
    header_ok = size >= 8 and buf[:8] == MAGIC
    pos = 8 if header_ok else 0
    if header_ok and pos + 9 <= size and buf[pos] == Opcode.HEADER:
        length = _u64(buf, pos + 1)
        try:
            if pos + 9 + length > size:
                raise ValueError
            h = Header.read(ReadDataStream(BytesIO(buf[pos + 9:pos + 9 + length])))
            scan.profile, scan.library = h.profile, h.library
            h.profile.encode("ascii")
        except Exception:  # noqa: BLE001
            header_ok = False
    else:
        header_ok = False
    s_schemas, s_channels, s_count, s_start = _read_summary(buf, size, scan)
    data_end = s_start if s_start is not None else size
    rep.expected_messages = s_count
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages = []
    lost = 0
    bad_chunks = 0
    unchecked = 0
    meta_record = None
    compression = "none"
    valid_chunks = 0
    footer_seen = False
    while pos < data_end:
        if pos + 9 > data_end:
            lost += data_end - pos
            break
        op = buf[pos]
        length = _u64(buf, pos + 1)
        end = pos + 9 + length
        if op == Opcode.CHUNK:
            got = _try_chunk(buf, pos, data_end)
            if got is not None:
                records, end, comp = got
                valid_chunks += 1
                if comp == "zstd":
                    compression = "zstd_fast"
                for r in records:
                    if isinstance(r, Message):
                        messages.append(r)
                    elif isinstance(r, Schema):
                        schemas.setdefault(r.id, r)
                    elif isinstance(r, Channel):
                        channels.setdefault(r.id, r)
                pos = end
                continue
            bad_chunks += 1
            if end <= data_end and _is_record_start(buf, end, data_end):
                lost += end - pos        # its length still leads to the next record
                pos = end
                continue
            nxt = _resync(buf, pos + 1, data_end)
            lost += nxt - pos
            pos = nxt
            continue
        if 0x01 <= op <= 0x0F and end <= data_end and _is_record_start(buf, end, data_end):
            if op == Opcode.MESSAGE:
                unchecked += 1
            elif op == Opcode.METADATA:
                try:
                    from mcap.records import Metadata
                    m = Metadata.read(ReadDataStream(BytesIO(buf[pos + 9:end])))
                    if m.name == "vbi_ros":
                        meta_record = dict(m.metadata)
                except Exception:  # noqa: BLE001 - unchecked anyway
                    pass
            elif op == Opcode.FOOTER:
                footer_seen = True
            pos = end
            continue
        nxt = _resync(buf, pos + 1, data_end)
        lost += nxt - pos
        pos = nxt
    for sid, s in s_schemas.items():
        schemas.setdefault(sid, s)
    for cid, c in s_channels.items():
        channels.setdefault(cid, c)
    known = {cid for cid, c in channels.items() if c.schema_id == 0 or c.schema_id in schemas}
    kept = [m for m in messages if m.channel_id in known]
    rep.orphan_messages = len(messages) - len(kept)
    scan.schemas = schemas
    scan.channels = {cid: c for cid, c in channels.items() if cid in known}
    scan.messages = kept
    scan.chunks = valid_chunks
    scan.complete = s_start is not None or footer_seen
    rep.kept_messages, rep.kept_chunks = len(kept), valid_chunks
    rep.bad_chunks, rep.lost_bytes, rep.unchecked_dropped = bad_chunks, lost, unchecked
    intact = (header_ok and s_start is not None and bad_chunks == 0 and lost == 0
              and rep.orphan_messages == 0 and unchecked == 0 and scan.profile == "ros2"
              and (s_count is None or s_count == len(kept)))
    if not header_ok:
        rep.why = "its header was damaged"
    elif s_start is None:
        rep.why = "no checked summary (the writer did not finish)"
    return _FileScan(scan, rep, intact, compression, meta_record)


def _is_record_start(buf, pos: int, end: int) -> bool:
    """Plausibly a record at ``pos``: the end, or a known opcode whose length fits."""
    if pos == end:
        return True
    if pos + 9 > end:
        return False
    return 0x01 <= buf[pos] <= 0x0F and pos + 9 + _u64(buf, pos + 1) <= end


def _resync(buf, start: int, end: int) -> int:
    """Offset of the next chunk record from ``start`` that checks out (else ``end``)."""
    pos = start
    while True:
        pos = buf.find(b"\x06", pos, end)
        if pos < 0:
            return end
        if _try_chunk(buf, pos, end) is not None:
            return pos
        pos += 1


# -- the bag's files, lock, names ----------------------------------------------------------------
def _index(name: str) -> tuple:
    m = re.search(r"_(\d+)\.mcap$", name)
    return (int(m.group(1)) if m else 1 << 30, name)


def _bag_files(bag_dir: Path, old: dict | None) -> tuple[list[str], list[FileReport]]:
    """Names of the bag's own MCAP files, and reports for the other .mcap files there."""
    all_mcap = sorted(p.name for p in bag_dir.iterdir() if p.name.endswith(".mcap"))
    listed = []
    if old is not None and isinstance(old.get("relative_file_paths"), list):
        listed = [str(r) for r in old["relative_file_paths"]
                  if isinstance(r, str) and "/" not in r and r in all_mcap]
    own = re.compile(re.escape(bag_dir.name) + r"_\d+\.mcap")
    mine = [n for n in all_mcap if n in listed or own.fullmatch(n)]
    if not mine and not listed:
        # a renamed bag directory: files of one common <prefix>_<N>.mcap name
        prefixes = {m.group(1) for n in all_mcap if (m := re.fullmatch(r"(.+)_\d+\.mcap", n))}
        if len(prefixes) == 1:
            mine = [n for n in all_mcap if re.fullmatch(re.escape(prefixes.pop()) + r"_\d+\.mcap",
                                                        n)]
    others = [FileReport(n, "ignored", why=f"not a file of this bag (neither listed in "
                         f"metadata.yaml nor named {bag_dir.name}_<N>.mcap); left as is")
              for n in all_mcap if n not in mine]
    return sorted(mine, key=_index), others


class _Lock:
    """The bag's writer lock, taken for the recovery (refused while a writer holds it)."""

    def __init__(self, bag_dir: Path):
        self.path = bag_dir / LOCK_NAME
        try:
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            raise BagError(f"{self.path}: cannot open the bag's lock file ({exc.strerror})") \
                from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            try:
                pid = os.pread(self.fd, 32, 0).decode(errors="replace").strip()
            except OSError:
                pid = ""
            os.close(self.fd)
            who = f" (pid {pid})" if pid.isdigit() else ""
            raise BagError(f"{bag_dir}: being written{who}: its writer holds "
                           f"{LOCK_NAME}; stop the recorder first (recover is for a bag "
                           "whose writer is gone)") from None
        os.ftruncate(self.fd, 0)
        os.pwrite(self.fd, f"{os.getpid()} recover\n".encode(), 0)

    def release(self) -> None:
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self.fd)


def _keep_original(path: Path, suffix: str) -> Path:
    """Move ``path`` to a new unique ``<name><suffix>[.N]`` (never replacing a file)."""
    for k in range(10_000):
        dst = path.with_name(path.name + suffix + ("" if k == 0 else f".{k}"))
        try:
            os.link(path, dst, follow_symlinks=False)
        except FileExistsError:
            continue
        except OSError:          # no hard links here: rename after a check
            if os.path.lexists(dst):
                continue
            os.rename(path, dst)
            return dst
        os.unlink(path)
        return dst
    raise BagError(f"{path}: no free name for keeping the original")


def _backup_copy(path: Path, suffix: str) -> Path:
    """Keep the content of ``path`` under a new unique name (a hard link: ``path`` may then
    be replaced atomically)."""
    for k in range(10_000):
        dst = path.with_name(path.name + suffix + ("" if k == 0 else f".{k}"))
        try:
            os.link(path, dst, follow_symlinks=False)
            return dst
        except FileExistsError:
            continue
        except OSError:
            if os.path.lexists(dst):
                continue
            fd = os.open(dst, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
            with os.fdopen(fd, "wb") as fh:
                fh.write(path.read_bytes())
            return dst
    raise BagError(f"{path}: no free name for a backup")


# -- writing ------------------------------------------------------------------------------------
def _rewrite(scan: McapScan, out: Path, compression: str, custom: dict,
             serialized_metadata: str) -> None:
    ctype, chunk = PRESETS[compression]
    sink = _DirectFile(out)
    try:
        # mcap types its output as IO; _DirectFile is file-like in all that mcap uses
        w = McapWriter(cast(IO[bytes], sink), chunk_size=chunk, compression=ctype)
        w.start(profile="ros2", library=scan.library or "vbi_ros (recovered)")
        if custom:
            w.add_metadata("vbi_ros", dict(custom))
        schema_ids = {}
        for sid, s in sorted(scan.schemas.items()):
            schema_ids[sid] = w.register_schema(s.name, s.encoding, s.data)
        chan_ids = {}
        for cid, c in sorted(scan.channels.items()):
            chan_ids[cid] = w.register_channel(c.topic, c.message_encoding,
                                               schema_ids.get(c.schema_id, 0), dict(c.metadata))
        for m in scan.messages:
            w.add_message(chan_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
        if custom:
            w.add_metadata("vbi_ros", dict(custom))
        w.add_metadata("rosbag2", {"serialized_metadata": serialized_metadata})
        w.finish()
    finally:
        sink.close()


def _topics(scans: list[McapScan]) -> list[dict]:
    topics: dict[str, dict] = {}
    counts: dict[str, int] = {}
    for s in scans:
        for c in s.channels.values():
            if c.topic in topics:
                continue
            schema = s.schemas.get(c.schema_id)
            qos_text = c.metadata.get("offered_qos_profiles", "")
            try:
                qos = _yaml.safe_load(qos_text) if qos_text else []
            except yaml.YAMLError:
                qos = []
            topics[c.topic] = {"name": c.topic, "type": schema.name if schema else "",
                               "serialization_format": c.message_encoding,
                               "offered_qos_profiles": qos if isinstance(qos, list) else [],
                               "type_description_hash": c.metadata.get("topic_type_hash", "")}
            counts[c.topic] = 0
        for m in s.messages:
            counts[s.channels[m.channel_id].topic] += 1
    return [{"topic_metadata": t, "message_count": counts[n]} for n, t in topics.items()]


def _custom_from_ground_truth(text: str) -> dict:
    """The custom data BagWriter.set_ground_truth derives from a ground-truth JSON."""
    out = {"vbi_ros.ground_truth": text}
    gt = json.loads(text)
    if isinstance(gt, dict):
        if "scenario" in gt:
            out["vbi_ros.scenario"] = json.dumps(gt["scenario"])
        if isinstance(gt.get("sim_epoch"), (int, float)):
            out["vbi_ros.sim_epoch"] = repr(float(gt["sim_epoch"]))
    return out


def _custom_data(old: dict | None, scans: list[_FileScan]) -> tuple[dict, str]:
    """Custom data for the recovered bag and where it came from (checked sources only)."""
    if old is not None and isinstance(old.get("custom_data"), dict) and old["custom_data"]:
        return ({str(k): str(v) for k, v in old["custom_data"].items()},
                "the existing metadata.yaml")
    gt_text = None
    for fs in reversed(scans):
        s = fs.scan
        gts = [m for m in s.messages if s.channels[m.channel_id].topic == GROUND_TRUTH_TOPIC]
        if gts:
            try:
                gt_text = decode_string(bytes(gts[-1].data))
                json.loads(gt_text)
            except ValueError:
                gt_text = None
                continue
            break
    if gt_text is None:
        return {}, "nowhere (no checked ground truth survived)"
    custom = _custom_from_ground_truth(gt_text)
    for fs in scans:   # the unchecked record, only if it agrees with the checked message
        rec = fs.meta_record
        if rec and rec.get("vbi_ros.ground_truth") == gt_text:
            return ({**rec, **custom}, "the checked /vbi/ground_truth message (and the "
                    "vbi_ros metadata record, which agrees with it)")
    return custom, "the checked /vbi/ground_truth message"


def rebuild_metadata(scans: list[tuple[str, McapScan]], custom: dict) -> dict:
    """metadata.yaml content (rosbag2 v9) computed from the files themselves."""
    only = [s for _, s in scans]
    files = []
    lo_all: int | None = None
    hi_all: int | None = None
    for name, s in scans:
        times = np.fromiter((m.log_time for m in s.messages), dtype=np.int64,
                            count=len(s.messages))
        lo = int(times.min()) if times.size else 0
        hi = int(times.max()) if times.size else 0
        if times.size:
            lo_all = lo if lo_all is None else min(lo_all, lo)
            hi_all = hi if hi_all is None else max(hi_all, hi)
        files.append({"path": name, "starting_time": {"nanoseconds_since_epoch": lo},
                      "duration": {"nanoseconds": hi - lo}, "message_count": len(s.messages)})
    return {
        "version": 9,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": (hi_all - lo_all)
                     if lo_all is not None and hi_all is not None else 0},
        "starting_time": {"nanoseconds_since_epoch": lo_all or 0},
        "message_count": sum(f["message_count"] for f in files),
        "topics_with_message_count": _topics(only),
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f["path"] for f in files],
        "files": files,
        "custom_data": custom or None,
        "ros_distro": ROS_DISTRO,
    }


# -- the command -----------------------------------------------------------------------------------
def recover(bag_dir, *, keep_damaged: bool = True) -> RecoveryReport:
    """Rebuild a valid bag in ``bag_dir`` from whatever checked data its files hold.

    Raises BagError when the directory is not a bag, a writer is still writing it, or
    nothing at all is recoverable. ``keep_damaged=False`` deletes damaged originals instead
    of keeping them as ``*.damaged``.
    """
    bag_dir = Path(bag_dir)
    if not bag_dir.is_dir() or bag_dir.is_symlink() and not bag_dir.resolve().is_dir():
        raise BagError(f"{bag_dir}: not a bag directory (does not exist or is not a directory)")
    if not any(p.name.endswith(".mcap") for p in bag_dir.iterdir()):
        raise BagError(f"{bag_dir}: no .mcap files to recover")
    lock = _Lock(bag_dir)
    try:
        return _recover_locked(bag_dir, keep_damaged)
    finally:
        lock.release()


def _recover_locked(bag_dir: Path, keep_damaged: bool) -> RecoveryReport:
    try:
        old = read_metadata_yaml(bag_dir)
    except BagError:
        old = None
    names, others = _bag_files(bag_dir, old)
    report = RecoveryReport(bag_dir, files=[])
    if not names:
        report.files = others
        raise BagError(f"{bag_dir}: no .mcap files of this bag (named {bag_dir.name}_<N>.mcap "
                       "or listed in metadata.yaml) to recover")
    scans: list[_FileScan] = []
    reports: list[FileReport] = []
    for name in names:
        try:
            fs = _scan_file(bag_dir / name)
        except BagError as exc:
            reports.append(FileReport(name, "unreadable", why=f"{exc}; left as is"))
            continue
        if fs.intact:
            fs.report.status = "intact"
        elif not fs.scan.messages and not fs.scan.channels:
            fs.report.status = "dropped"
            if not fs.report.why:
                fs.report.why = "no valid chunk"
        scans.append(fs)
        reports.append(fs.report)
    usable = [fs for fs in scans if fs.report.status in ("intact", "rebuilt")]
    if not usable:
        raise BagError(f"{bag_dir}: no recoverable data in {', '.join(names)} "
                       "(no chunk with a valid CRC)")
    listed_ok = (old is not None and list(old.get("relative_file_paths") or [])
                 == [fs.report.name for fs in usable])
    if all(fs.report.status == "intact" for fs in scans) and listed_ok and \
            not any(r.status == "unreadable" for r in reports):
        report.files = reports + others
        report.messages = sum(fs.report.kept_messages for fs in usable)
        return report                        # a complete bag: nothing to do
    custom, source = _custom_data(old, usable)
    custom = dict(custom)
    custom[RECOVERY_KEY] = json.dumps({r.name: r.as_dict() for r in reports}, sort_keys=True)
    info = rebuild_metadata([(fs.report.name, fs.scan) for fs in usable], custom)
    serialized = _yaml.safe_dump(info, sort_keys=False, default_flow_style=False)
    for fs in scans:
        rep = fs.report
        path = bag_dir / rep.name
        if rep.status == "rebuilt":
            tmp = path.with_name(rep.name + ".recovering")
            if os.path.lexists(tmp):
                os.unlink(tmp)               # left by an interrupted recover (we hold the lock)
            try:
                _rewrite(fs.scan, tmp, fs.compression, custom, serialized)
                scan_mcap(tmp)               # the rebuilt file must read back strictly
            except BaseException:
                if os.path.lexists(tmp):
                    os.unlink(tmp)
                raise
            if keep_damaged:
                rep.original = _keep_original(path, ".damaged").name
            os.replace(tmp, path)
        elif rep.status == "dropped":
            if keep_damaged:
                rep.original = _keep_original(path, ".damaged").name
            else:
                os.unlink(path)
    # the recovery record must say where originals went: finalize it, then write metadata
    custom[RECOVERY_KEY] = json.dumps({r.name: r.as_dict() for r in reports}, sort_keys=True)
    info["custom_data"] = custom
    meta = bag_dir / "metadata.yaml"
    if os.path.lexists(meta):
        report.metadata_backup = _backup_copy(meta, ".orig").name
    write_metadata_yaml(bag_dir, info)
    report.files = reports + others
    report.messages = info["message_count"]
    report.custom_source = source
    report.changed = True
    return report
