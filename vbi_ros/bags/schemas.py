"""Message definitions (``ros2msg``) and RIHS01 type hashes of every type the contract uses.

The texts in ``msg_schemas/ros2msg/<pkg>/msg/<Type>.ros2msg`` are what rosbag2 (Jazzy) stores
as the MCAP schema data: the type's ``.msg`` file verbatim, then for each dependency (found by
rosbag2's field-type regex, sorted, each once, depth first) a newline, a line of 80 ``=``, a
line ``MSG: <dependency as written>`` and that dependency's ``.msg`` text.
:func:`full_definition` re-implements that algorithm (``rosbag2_cpp``
``LocalMessageDefinitionSource::get_full_text``) so the shipped texts can be regenerated from
an installed ROS share directory and checked against it.

``python -m vbi_ros.bags.schemas SHARE_DIR`` rewrites the shipped files from ``SHARE_DIR``
(e.g. ``.venv/share`` or ``/opt/ros/jazzy/share``).
"""
from __future__ import annotations

import functools
import json
import os
import re
import sys
from pathlib import Path

from vbi_ros.errors import BagError


def _schema_dir() -> Path:
    """``msg_schemas/``: $VBI_ROS_MSG_SCHEMAS, the source tree's, or an installed copy under
    ``<prefix>/share/vbi_ros/msg_schemas`` (first that holds contract.yaml). The prefix is the
    one this module is installed in (``<prefix>/lib/pythonX.Y/site-packages/vbi_ros``: a venv,
    ``pip install --prefix``, a colcon ``install/vbi_ros``), else Python's, else one on
    ``AMENT_PREFIX_PATH``."""
    here = Path(__file__).resolve()
    candidates = [Path(os.environ["VBI_ROS_MSG_SCHEMAS"])] if os.environ.get(
        "VBI_ROS_MSG_SCHEMAS") else []
    candidates += [here.parents[2] / "msg_schemas"]
    prefixes = [here.parents[5]] if len(here.parents) > 5 else []
    prefixes += [Path(sys.prefix)]
    prefixes += [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    candidates += [p / "share" / "vbi_ros" / "msg_schemas" for p in prefixes]
    for c in candidates:
        if (c / "contract.yaml").is_file():
            return c
    return candidates[0]


#: directory holding the contract and the schema texts
SCHEMA_DIR = _schema_dir()

#: every message type the topic contract uses (fixed list: no custom messages)
CONTRACT_TYPES = (
    "rosgraph_msgs/msg/Clock",
    "sensor_msgs/msg/Imu",
    "sensor_msgs/msg/Temperature",
    "geometry_msgs/msg/Vector3Stamped",
    "geometry_msgs/msg/PointStamped",
    "geometry_msgs/msg/WrenchStamped",
    "nav_msgs/msg/Odometry",
    "std_msgs/msg/String",
    "diagnostic_msgs/msg/DiagnosticArray",
    "visualization_msgs/msg/MarkerArray",
)

_DELIM = "=" * 80 + "\n"
# rosbag2_cpp MSG_FIELD_TYPE_REGEX: first token of a line (std::regex ECMAScript: ``^`` is the
# start of the text only, ``\s`` includes newlines), optional array brackets, whitespace.
_FIELD_TYPE_RE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                         "uint16", "int32", "uint32", "int64", "uint64", "string"})


def _dependencies(text: str, package: str) -> list[str]:
    deps = set()
    for match in _FIELD_TYPE_RE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVES:
            continue
        deps.add(name if "/" in name else f"{package}/{name}")
    return sorted(deps)  # std::set<std::string> iterates in byte order


def _split_type(type_name: str) -> tuple[str, str, str]:
    parts = type_name.split("/")
    if len(parts) == 2:
        return parts[0], "msg", parts[1]
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    raise ValueError(f"type name {type_name!r} is not 'pkg/Type' or 'pkg/msg/Type'")


def full_definition(type_name: str, share_dirs: list[Path] | Path) -> str:
    """Concatenated ``ros2msg`` definition of ``type_name`` as rosbag2 Jazzy writes it.

    ``share_dirs``: ROS ``share`` directories searched in order for ``<pkg>/msg/<Type>.msg``.
    """
    dirs = [Path(share_dirs)] if isinstance(share_dirs, (str, Path)) else [Path(d) for d in share_dirs]

    def load(name: str) -> tuple[str, str]:
        pkg, ns, typ = _split_type(name)
        for d in dirs:
            path = d / pkg / ns / f"{typ}.msg"
            if path.is_file():
                return path.read_bytes().decode("utf-8"), pkg
        raise ValueError(f"no .msg definition for {name} under {', '.join(map(str, dirs))}")

    seen: set[str] = set()

    def append(name: str) -> str:
        text, pkg = load(name)
        out = text
        for dep in _dependencies(text, pkg):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + _DELIM + f"MSG: {dep}\n" + append(dep)
        return out

    return append(type_name)


def schema_path(type_name: str) -> Path:
    """Path of the shipped ``ros2msg`` text for ``type_name`` (``pkg/msg/Type``)."""
    pkg, ns, typ = _split_type(type_name)
    return SCHEMA_DIR / "ros2msg" / pkg / ns / f"{typ}.ros2msg"


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """The shipped ``ros2msg`` schema text for a contract type (what goes into the MCAP)."""
    path = schema_path(type_name)
    try:
        return path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise BagError(f"{path}: cannot read the message definition of {type_name} "
                       f"({exc.strerror}); known types: {', '.join(CONTRACT_TYPES)}") from None


@functools.lru_cache(maxsize=None)
def type_hashes() -> dict[str, str]:
    """``{type: 'RIHS01_<64 hex>'}`` from ``msg_schemas/type_hashes.json``."""
    path = SCHEMA_DIR / "type_hashes.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise BagError(f"{path}: cannot read type hashes ({exc})") from None


def type_hash(type_name: str) -> str:
    """RIHS01 hash of a contract type, as rclpy reports it (``topic_type_hash``)."""
    try:
        return type_hashes()[type_name]
    except KeyError:
        raise ValueError(f"no type hash for {type_name!r}; known: {', '.join(CONTRACT_TYPES)}") from None


def installed_type_hash(type_name: str, share_dir: Path) -> str:
    """RIHS01 hash of ``type_name`` from the ``.json`` type description installed with it."""
    pkg, ns, typ = _split_type(type_name)
    data = json.loads((Path(share_dir) / pkg / ns / f"{typ}.json").read_text())
    for entry in data["type_hashes"]:
        if entry["type_name"] == f"{pkg}/{ns}/{typ}":
            return entry["hash_string"]
    raise ValueError(f"{type_name}: no own hash in its type description")


def regenerate(share_dir: Path) -> None:
    """Rewrite the shipped schema texts and hashes from an installed ROS ``share`` dir."""
    hashes = {}
    for t in CONTRACT_TYPES:
        path = schema_path(t)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(full_definition(t, share_dir).encode("utf-8"))
        hashes[t] = installed_type_hash(t, share_dir)
    (SCHEMA_DIR / "type_hashes.json").write_text(json.dumps(hashes, indent=2) + "\n")


if __name__ == "__main__":  # pragma: no cover - maintenance tool
    if len(sys.argv) != 2:
        sys.exit("usage: python -m vbi_ros.bags.schemas SHARE_DIR")
    regenerate(Path(sys.argv[1]))
