"""Read rosbag2 MCAP bags: ``load(DIR)`` -> per-topic numpy arrays + ground truth.

>>> data = load("bags/paper-ex1")                        # doctest: +SKIP
>>> acc = data.sensors("bridge_accel")["A1"]             # doctest: +SKIP
>>> acc.t, acc.value      # sim time (s), linear_acceleration.z (m/s^2)   # doctest: +SKIP
>>> data.ground_truth["cracks"]                          # doctest: +SKIP

Files are scanned record by record (each record's length checked against the file, chunk
CRCs validated), so a truncated or corrupt file gives a one-line :class:`BagError` naming it.
"""
from __future__ import annotations

import json
import math
import mmap
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import TypeGuard

import numpy as np
import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from vbi_ros import _yaml
from vbi_ros.bags.cdr import LAYOUTS, FixedEncoder, decode_string, read_strings
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.files import METADATA_MAX_BYTES, open_bag_file, read_bag_text
from vbi_ros.errors import BagError

__all__ = ["MAGIC", "McapScan", "scan_mcap", "read_metadata_yaml", "check_metadata",
           "check_counts", "RawBag", "read_bag", "Series", "BagData", "load"]

MAGIC = b"\x89MCAP0\r\n"


@dataclass
class McapScan:
    """What a linear scan of one MCAP file found."""

    path: Path
    profile: str = ""
    library: str = ""
    schemas: dict = field(default_factory=dict)     # id -> Schema
    channels: dict = field(default_factory=dict)    # id -> Channel
    messages: list = field(default_factory=list)    # Message, in file order
    metadata: dict = field(default_factory=dict)    # name -> dict (last record wins)
    chunks: int = 0
    complete: bool = False                          # footer and closing magic present
    error: str | None = None                        # why the scan stopped early (tolerant)
    size: int = 0


def scan_mcap(path, tolerant: bool = False) -> McapScan:
    """Read every record of an MCAP file in order.

    Strict (default): any truncation or corruption raises :class:`BagError` naming the file.
    ``tolerant=True`` (recovery): stop at the first incomplete/corrupt record and keep what
    came before (whole chunks only; ``error`` says why it stopped).
    """
    path = Path(path)
    scan = McapScan(path)
    try:
        with open_bag_file(path) as fh:
            size = fh.seek(0, 2)
            scan.size = size
            if size == 0:
                raise BagError(f"{path}: empty file (not an MCAP file)")
            with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as buf:
                _scan(buf, size, scan, tolerant)
    except FileNotFoundError:
        raise BagError(f"{path}: missing") from None
    except OSError as exc:
        raise BagError(f"{path}: cannot read ({exc.strerror})") from None
    except ValueError as exc:  # mmap of a file that shrank, etc.
        raise BagError(f"{path}: cannot map ({exc})") from None
    return scan


def _stop(scan: McapScan, tolerant: bool, why: str):
    if not tolerant:
        raise BagError(f"{scan.path}: {why}")
    scan.error = why


def _scan(buf, size: int, scan: McapScan, tolerant: bool) -> None:
    if size < 8 or buf[:8] != MAGIC:
        raise BagError(f"{scan.path}: not an MCAP file (bad magic)")
    pos = 8
    while True:
        if pos + 9 > size:
            return _stop(scan, tolerant, f"truncated at byte {pos} (no footer: the writer "
                         "did not finish; try `vbi-ros bag recover`)")
        opcode = buf[pos]
        length = int.from_bytes(buf[pos + 1:pos + 9], "little")
        end = pos + 9 + length
        if end > size:
            return _stop(scan, tolerant, f"truncated record at byte {pos} (needs {length} "
                         f"bytes, file ends at {size}); try `vbi-ros bag recover`")
        body = ReadDataStream(BytesIO(buf[pos + 9:end]))
        try:
            if opcode == Opcode.HEADER:
                h = Header.read(body)
                scan.profile, scan.library = h.profile, h.library
            elif opcode == Opcode.SCHEMA:
                s = Schema.read(body)
                scan.schemas[s.id] = s
            elif opcode == Opcode.CHANNEL:
                c = Channel.read(body)
                scan.channels[c.id] = c
            elif opcode == Opcode.MESSAGE:
                scan.messages.append(Message.read(body, length))
            elif opcode == Opcode.CHUNK:
                recs = breakup_chunk(Chunk.read(body), validate_crc=True)
                scan.chunks += 1
                for r in recs:
                    if isinstance(r, Message):
                        scan.messages.append(r)
                    elif isinstance(r, Schema):
                        scan.schemas[r.id] = r
                    elif isinstance(r, Channel):
                        scan.channels[r.id] = r
            elif opcode == Opcode.METADATA:
                m = Metadata.read(body)
                scan.metadata[m.name] = dict(m.metadata)
            elif opcode == Opcode.FOOTER:
                Footer.read(body)
                if buf[end:end + 8] != MAGIC:
                    return _stop(scan, tolerant, "missing closing magic after the footer")
                scan.complete = True
                return
        except BagError:
            raise
        except Exception as exc:  # noqa: BLE001 - mcap raises many types on corrupt data
            return _stop(scan, tolerant, f"corrupt record (opcode 0x{opcode:02x}) at byte {pos}: "
                         f"{type(exc).__name__}: {exc}")
        pos = end


def read_metadata_yaml(bag_dir) -> dict:
    """The ``rosbag2_bagfile_information`` mapping of ``DIR/metadata.yaml``, checked: only a
    regular file of bounded size is read (:mod:`vbi_ros.bags.files`), its YAML within the
    loader's limits, and every field the readers use has its rosbag2 type.

    Raises:
        BagError: one line naming the file and the field that is wrong."""
    path = Path(bag_dir) / "metadata.yaml"
    if not Path(bag_dir).is_dir():
        raise BagError(f"{bag_dir}: not a bag directory (does not exist or is not a directory)")
    try:
        text = read_bag_text(path, METADATA_MAX_BYTES)
    except FileNotFoundError:
        hint = " (an interrupted recording? run `vbi-ros bag recover DIR`)" \
            if any(Path(bag_dir).glob("*.mcap")) else ""
        raise BagError(f"{path}: missing{hint}") from None
    try:
        data = _yaml.load_bounded(text, str(path), BagError)
    except yaml.YAMLError as exc:
        raise BagError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(f"{path}: no rosbag2_bagfile_information mapping")
    for key in ("version", "storage_identifier", "relative_file_paths"):
        if key not in info:
            raise BagError(f"{path}: missing field {key!r}")
    if info["storage_identifier"] != "mcap":
        raise BagError(f"{path}: storage {info['storage_identifier']!r} is not supported "
                       "(only mcap)")
    check_metadata(info, path)
    return info


def _int(v) -> TypeGuard[int]:
    return isinstance(v, int) and not isinstance(v, bool)


def check_metadata(info: dict, path) -> None:
    """Raise :class:`BagError` naming the first field of a metadata mapping whose type or
    value is not what rosbag2 writes (integers in ns, a list of plain file names, ...)."""
    def bad(field: str, want: str, got) -> BagError:
        shown = repr(got)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        return BagError(f"{path}: {field} must be {want}, got {shown}")

    if not _int(info["version"]) or info["version"] < 1:
        raise bad("version", "an integer >= 1", info["version"])
    files = info["relative_file_paths"]
    if not isinstance(files, list) or not files:
        raise bad("relative_file_paths", "a non-empty list of file names", files)
    seen = set()
    for i, name in enumerate(files):
        if not isinstance(name, str) or not name or "\x00" in name:
            raise bad(f"relative_file_paths[{i}]", "a file name", name)
        parts = Path(name).parts
        if Path(name).is_absolute() or ".." in parts:
            raise bad(f"relative_file_paths[{i}]", "a file inside the bag directory", name)
        norm = str(Path(*parts))
        if norm in seen:
            raise BagError(f"{path}: relative_file_paths lists {name!r} twice (its messages "
                           "would be read twice)")
        seen.add(norm)
    for key, sub in (("duration", "nanoseconds"), ("starting_time", "nanoseconds_since_epoch")):
        if key in info:
            v = info[key]
            if not isinstance(v, dict) or not _int(v.get(sub)):
                raise bad(f"{key}.{sub}", "an integer (ns)", v.get(sub) if isinstance(v, dict) else v)
            if key == "duration" and v[sub] < 0:
                raise bad(f"{key}.{sub}", "an integer >= 0 (ns)", v[sub])
    if "message_count" in info and (not _int(info["message_count"]) or info["message_count"] < 0):
        raise bad("message_count", "an integer >= 0", info["message_count"])
    topics = info.get("topics_with_message_count", [])
    if topics is None:
        topics = info["topics_with_message_count"] = []
    if not isinstance(topics, list):
        raise bad("topics_with_message_count", "a list", topics)
    names = set()
    for i, entry in enumerate(topics):
        where = f"topics_with_message_count[{i}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("topic_metadata"), dict):
            raise bad(f"{where}.topic_metadata", "a mapping", entry)
        tm = entry["topic_metadata"]
        for k in ("name", "type"):
            if not isinstance(tm.get(k), str) or not tm[k]:
                raise bad(f"{where}.topic_metadata.{k}", "a non-empty string", tm.get(k))
        if tm["name"] in names:
            raise BagError(f"{path}: topic {tm['name']} is listed twice")
        names.add(tm["name"])
        if not isinstance(tm.get("serialization_format", "cdr"), str):
            raise bad(f"{where}.topic_metadata.serialization_format", "a string",
                      tm["serialization_format"])
        qos = tm.get("offered_qos_profiles", [])
        if not isinstance(qos, (list, str)) and qos is not None:
            raise bad(f"{where}.topic_metadata.offered_qos_profiles", "a list", qos)
        if isinstance(qos, list) and not all(isinstance(q, dict) for q in qos):
            raise bad(f"{where}.topic_metadata.offered_qos_profiles", "a list of mappings", qos)
        n = entry.get("message_count")
        if not _int(n) or n < 0:
            raise bad(f"{where}.message_count", "an integer >= 0", n)
    custom = info.get("custom_data")
    if custom is not None and (not isinstance(custom, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in custom.items())):
        raise bad("custom_data", "a mapping of strings to strings", custom)
    for key in ("compression_format", "compression_mode", "ros_distro"):
        if key in info and not isinstance(info[key], (str, type(None))):
            raise bad(key, "a string", info[key])


def check_counts(raw: "RawBag", by_topic: dict | None = None) -> None:
    """Raise :class:`BagError` unless the files hold exactly the per-topic message counts
    metadata.yaml states (no message lost, none doubled) and no unlisted topic."""
    meta_path = raw.path / "metadata.yaml"
    by_topic = raw.messages_by_topic() if by_topic is None else by_topic
    listed = set()
    for entry in raw.metadata.get("topics_with_message_count", []):
        name = entry["topic_metadata"]["name"]
        listed.add(name)
        n_file = len(by_topic.get(name, []))
        if int(entry["message_count"]) != n_file:
            raise BagError(f"{meta_path}: says {entry['message_count']} messages on {name}, "
                           f"the files hold {n_file}")
    missing = set(by_topic) - listed
    if missing:
        raise BagError(f"{meta_path}: does not list topic {sorted(missing)[0]} found in the "
                       "files")
    for name, msgs in by_topic.items():  # log-time order: a doubled message is adjacent
        for a, b in zip(msgs, msgs[1:]):
            if a.log_time == b.log_time and bytes(a.data) == bytes(b.data):
                raise BagError(f"{raw.path}: a message on {name} at log time {a.log_time} ns "
                               "is stored twice")


@dataclass
class RawBag:
    """A bag read completely: metadata.yaml, and every file's scan."""

    path: Path
    metadata: dict
    scans: list

    @property
    def custom_data(self) -> dict:
        """custom_data of metadata.yaml, completed by the MCAP ``vbi_ros`` records."""
        out = {}
        for s in self.scans:
            out.update(s.metadata.get("vbi_ros", {}))
        out.update(self.metadata.get("custom_data") or {})
        return out

    def topics(self) -> dict[str, str]:
        """topic -> type (from the MCAP channels and schemas)."""
        out = {}
        for s in self.scans:
            for c in s.channels.values():
                out[c.topic] = s.schemas[c.schema_id].name if c.schema_id in s.schemas else ""
        return out

    def messages_by_topic(self) -> dict[str, list]:
        """topic -> list of Message (log-time order, stable), across all files."""
        out: dict[str, list] = {}
        for s in self.scans:
            for m in s.messages:
                ch = s.channels.get(m.channel_id)
                if ch is None:
                    raise BagError(f"{s.path}: message on unknown channel {m.channel_id}")
                out.setdefault(ch.topic, []).append(m)
        for msgs in out.values():
            msgs.sort(key=lambda m: m.log_time)
        return out


def read_bag(bag_dir) -> RawBag:
    """Read metadata.yaml and scan every listed file strictly (BagError on any damage)."""
    bag_dir = Path(bag_dir)
    info = read_metadata_yaml(bag_dir)
    scans = []
    for rel in info["relative_file_paths"]:
        p = bag_dir / rel
        if not p.exists():
            raise BagError(f"{p}: listed in metadata.yaml but missing")
        s = scan_mcap(p)
        if s.profile != "ros2":
            raise BagError(f"{p}: MCAP profile {s.profile!r}, expected 'ros2'")
        scans.append(s)
    return RawBag(bag_dir, info, scans)


@dataclass
class Series:
    """Samples of one topic: ``t`` sim time (s, = stamp - epoch), ``stamp`` (s),
    ``log_time`` (int ns), ``fields`` (float groups, (N, k)), ``value`` (the contract's main
    value, (N,), if any); ``messages`` holds decoded objects for non-fixed types."""

    topic: str
    type: str
    key: str | None
    ids: dict
    log_time: np.ndarray
    stamp: np.ndarray
    t: np.ndarray
    fields: dict
    value: np.ndarray | None = None
    messages: list | None = None
    _decoder: FixedEncoder | None = None

    def __len__(self) -> int:
        return len(self.log_time)

    def __getitem__(self, path: str) -> np.ndarray:
        """A field by message path, e.g. ``'linear_acceleration.z'``, ``'pose.covariance[0]'``."""
        if self._decoder is None:
            raise KeyError(f"{self.topic}: {self.type} has no numeric fields")
        try:
            return self._decoder.component(self.fields, path)
        except ValueError as exc:
            raise KeyError(str(exc)) from None


@dataclass
class BagData:
    """What :func:`load` returns."""

    path: Path
    topics: dict          # topic -> Series
    ground_truth: dict
    scenario: dict
    custom_data: dict
    metadata: dict
    sim_epoch: float

    def sensors(self, key: str) -> dict[str, Series]:
        """Series of one contract topic family by id: ``sensors('bridge_accel')['A1']``;
        several placeholders join with '/': ``sensors('contact')['truck/axle1_left']``."""
        contract = load_contract()
        if key not in contract.topics:
            raise KeyError(f"{key!r} is not a contract topic; known: {', '.join(contract.topics)}")
        return {"/".join(s.ids.values()): s for s in self.topics.values() if s.key == key}


def _epoch(custom: dict, gt: dict) -> float:
    for value in (custom.get("vbi_ros.sim_epoch"), gt.get("sim_epoch") if gt else None):
        try:
            if value is not None and not isinstance(value, bool):
                epoch = float(value)
                if math.isfinite(epoch):
                    return epoch
        except (TypeError, ValueError):
            pass
    return load_contract().sim_epoch_default


def _decode_topic(topic, msgtype, msgs, epoch, contract, store, bag_path) -> Series:
    found = contract.find(topic)
    key, ids = (found[0].key, found[1]) if found else (None, {})
    log = np.fromiter((m.log_time for m in msgs), dtype=np.int64, count=len(msgs))
    datas = [m.data for m in msgs]
    decoder = None
    if msgtype in LAYOUTS and datas:
        try:
            decoder = FixedEncoder(msgtype, strings=read_strings(datas[0], msgtype))
            if not all(decoder.matches(d) for d in datas):
                decoder = None
        except ValueError:
            decoder = None
    if decoder is not None:
        fields = decoder.decode(np.frombuffer(b"".join(datas), dtype=np.uint8))
        stamp_ns = fields.pop("stamp_ns")
        stamp = stamp_ns / 1e9
        value = None
        if found and found[0].primary is not None:
            value = decoder.component(fields, found[0].primary.path)
        return Series(topic, msgtype, key, ids, log, stamp, stamp - epoch, fields, value,
                      None, decoder)
    # variable layout: decode each message with rosbags (String: its text)
    objs = []
    for d in datas:
        try:
            objs.append(decode_string(d) if msgtype == "std_msgs/msg/String"
                        else store.deserialize_cdr(d, msgtype))
        except Exception as exc:  # noqa: BLE001
            raise BagError(f"{bag_path}: cannot decode a {msgtype} message on {topic}: "
                           f"{type(exc).__name__}: {exc}") from None
    stamps = []
    for o in objs:  # seconds as the fixed layouts give them: integer ns / 1e9
        h = getattr(o, "header", None)
        stamps.append((int(h.stamp.sec) * 1_000_000_000 + int(h.stamp.nanosec)) / 1e9
                      if h is not None else np.nan)
    stamp = np.asarray(stamps, dtype=float) if objs else np.zeros(0)
    return Series(topic, msgtype, key, ids, log, stamp, stamp - epoch, {}, None, objs, None)


def load(bag_dir) -> BagData:
    """Load a bag: every topic as a :class:`Series` (numpy arrays), plus the ground truth.

    The ground truth comes from custom_data ``vbi_ros.ground_truth`` (else the last
    ``/vbi/ground_truth`` message); the scenario from ``vbi_ros.scenario`` (else the ground
    truth's ``scenario``). Raises :class:`BagError` (one line, naming the file) on damage.
    """
    raw = read_bag(bag_dir)
    custom = raw.custom_data
    by_topic = raw.messages_by_topic()
    check_counts(raw, by_topic)
    types = raw.topics()
    gt_text = custom.get("vbi_ros.ground_truth")
    if gt_text is None and by_topic.get("/vbi/ground_truth"):
        try:
            gt_text = decode_string(by_topic["/vbi/ground_truth"][-1].data)
        except ValueError:
            gt_text = None
    gt = {}
    if gt_text:
        try:
            gt = json.loads(gt_text)
        except ValueError:
            raise BagError(f"{raw.path}: the stored ground truth is not valid JSON") from None
    scenario = {}
    if custom.get("vbi_ros.scenario"):
        try:
            scenario = json.loads(custom["vbi_ros.scenario"])
        except ValueError:
            raise BagError(f"{raw.path}: the stored scenario is not valid JSON") from None
    elif isinstance(gt, dict) and isinstance(gt.get("scenario"), dict):
        scenario = gt["scenario"]
    epoch = _epoch(custom, gt if isinstance(gt, dict) else {})
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    contract = load_contract()
    topics = {name: _decode_topic(name, types.get(name, ""), msgs, epoch, contract, store,
                                  raw.path)
              for name, msgs in sorted(by_topic.items())}
    return BagData(raw.path, topics, gt if isinstance(gt, dict) else {"value": gt}, scenario,
                   custom, raw.metadata, epoch)
