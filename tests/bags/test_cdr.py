"""Bulk CDR encoders against two independent serializers: rosbags (pure Python CDR) and
rclpy's serialize_message (rmw_fastrtps / Fast-CDR, the bytes DDS carries)."""
import importlib

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from vbi_ros.bags.cdr import (
    LAYOUTS,
    FixedEncoder,
    decode_string,
    encode_string,
    encoder_for,
    read_strings,
    to_stamp_ns,
)
from vbi_ros.bags.contract import load_contract

STORE = get_typestore(Stores.ROS2_JAZZY)
STRINGS = {"header.frame_id": "A1", "child_frame_id": "truck/base_link"}


def _strings(msgtype):
    names = [n for n, k, _ in LAYOUTS[msgtype] if k == "string"]
    return {n: STRINGS[n] for n in names}


def _random_fields(enc, n, rng):
    return {g: rng.standard_normal((n, k)) for g, k in enc.groups.items()}


def _set(obj, path, value):
    *head, last = path.split(".")
    for part in head:
        obj = getattr(obj, part)
    setattr(obj, last, value)


def _fill(msg, enc, stamp_ns, fields, i, vec_names):
    """Set every field of an rclpy/rosbags message object from our inputs (independent of
    our layout code: attribute by attribute)."""
    sec, nsec = divmod(int(stamp_ns[i]), 10**9)
    tname = enc.time_fields[0]
    _set(msg, f"{tname}.sec", sec)
    _set(msg, f"{tname}.nanosec", nsec)
    for name, value in enc.strings.items():
        _set(msg, name, value)
    for g, k in enc.groups.items():
        row = fields[g][i]
        if g in vec_names:
            sub = msg
            for part in g.split("."):
                sub = getattr(sub, part)
            for comp, v in zip("xyzw"[:k], row):
                setattr(sub, comp, float(v))
        elif k == 1:   # a float64 field (sensor_msgs/Temperature)
            _set(msg, g, float(row[0]))
        else:
            _set(msg, g, np.array(row, dtype=float))


def _vector_groups(msgtype, enc):
    # groups that are messages with x/y/z(/w) members, not float64[k] arrays
    return {g for g, k in enc.groups.items() if not g.endswith("covariance") and k > 1}


@pytest.mark.parametrize("msgtype", sorted(LAYOUTS))
def test_bulk_bytes_equal_rosbags_serializer(msgtype):
    rng = np.random.default_rng(1)
    enc = FixedEncoder(msgtype, strings=_strings(msgtype))
    n = 7
    stamp = np.array([0, 1, 999_999_999, 10**9, 1_500_000_001, 2**31 * 10**9 - 1, 123], np.int64)
    fields = _random_fields(enc, n, rng)
    out = enc.encode(stamp, **fields)
    cls = STORE.types[msgtype]
    for i in range(n):
        msg = STORE.deserialize_cdr(out[i].tobytes(), msgtype)  # decodes: layout is valid
        _fill(msg, enc, stamp, fields, i, _vector_groups(msgtype, enc))
        # rosbags writes zero padding, as we do: the whole message must match byte for byte
        assert STORE.serialize_cdr(msg, msgtype).tobytes() == out[i].tobytes()
    assert cls.__msgtype__ == msgtype


@pytest.mark.parametrize("msgtype", sorted(LAYOUTS))
def test_bulk_bytes_equal_rclpy_serialize_message(msgtype):
    serialization = pytest.importorskip("rclpy.serialization")
    pkg, _, typ = msgtype.split("/")
    cls = getattr(importlib.import_module(f"{pkg}.msg"), typ)
    rng = np.random.default_rng(2)
    enc = FixedEncoder(msgtype, strings=_strings(msgtype))
    n = 5
    stamp = rng.integers(0, 10**12, n)
    fields = _random_fields(enc, n, rng)
    out = enc.encode(stamp, **fields)
    keep = np.ones(enc.size, bool)
    for a, b in enc.padding:  # Fast-CDR leaves alignment padding uninitialised
        keep[a:b] = False
    for i in range(n):
        msg = cls()
        _fill(msg, enc, stamp, fields, i, _vector_groups(msgtype, enc))
        ref = np.frombuffer(bytes(serialization.serialize_message(msg)), np.uint8)
        assert ref.size == enc.size
        assert np.array_equal(ref[keep], out[i][keep])
        assert not out[i][~keep].any()
        assert serialization.deserialize_message(out[i].tobytes(), cls) == msg


def test_decode_inverts_encode_and_components():
    rng = np.random.default_rng(3)
    enc = FixedEncoder("nav_msgs/msg/Odometry", strings=_strings("nav_msgs/msg/Odometry"))
    stamp = rng.integers(0, 10**15, 50)
    fields = _random_fields(enc, 50, rng)
    dec = enc.decode(enc.encode(stamp, **fields))
    assert np.array_equal(dec["stamp_ns"], stamp)
    for g in enc.groups:
        assert np.array_equal(dec[g], fields[g])  # float64 copied bit for bit
    assert np.array_equal(enc.component(dec, "pose.pose.position.x"), fields["pose.pose.position"][:, 0])
    assert np.array_equal(enc.component(dec, "pose.covariance[35]"), fields["pose.covariance"][:, 35])
    assert read_strings(enc.template, "nav_msgs/msg/Odometry") == enc.strings


def test_contract_encoder_applies_constants_and_defaults():
    spec = load_contract().topics["bridge_accel"]
    enc = encoder_for(spec, sensor_id="A1")
    msg = STORE.deserialize_cdr(enc.encode_one(5, linear_acceleration__z=0.5), spec.type)
    assert msg.header.frame_id == "A1"
    assert msg.orientation_covariance[0] == -1.0 and msg.angular_velocity_covariance[0] == -1.0
    assert (msg.orientation.x, msg.orientation.w) == (0.0, 1.0)  # Quaternion default w = 1
    assert msg.linear_acceleration.z == 0.5 and msg.header.stamp.nanosec == 5


def test_to_stamp_ns_is_epoch_plus_t():
    # t = 0.1 s is not exact in binary: rint(t*1e9) gives the nearest ns, exactly 100000000
    assert to_stamp_ns([0.0, 0.1, 2.5], epoch=1.0).tolist() == \
        [1_000_000_000, 1_100_000_000, 3_500_000_000]
    with pytest.raises(ValueError, match="finite"):
        to_stamp_ns([np.nan])


def test_string_codec_round_trip_and_matches_rosbags():
    text = '{"cracks": [], "name": "Brücke"}'
    data = encode_string(text)
    assert decode_string(data) == text
    ref = STORE.serialize_cdr(STORE.types["std_msgs/msg/String"](data=text),
                              "std_msgs/msg/String").tobytes()
    # rosbags stops at the NUL; Fast DDS (and so a recorder) delivers the message padded with
    # zeros to a multiple of 4, which encode_string reproduces
    assert len(data) % 4 == 0 and data == ref + bytes(-len(ref) % 4)
    with pytest.raises(ValueError):
        decode_string(b"\x00\x01\x00\x00\xff\x00\x00\x00ab")


def test_bad_inputs_raise_value_errors():
    with pytest.raises(ValueError, match="no fixed CDR layout"):
        FixedEncoder("std_msgs/msg/String")
    with pytest.raises(ValueError, match="no string field"):
        FixedEncoder("sensor_msgs/msg/Imu", strings={"child_frame_id": "x"})
    enc = FixedEncoder("sensor_msgs/msg/Imu")
    with pytest.raises(ValueError, match="no float64 field"):
        enc.encode([0], linear_acceleration__q=1.0)
    with pytest.raises(ValueError, match="int32"):
        enc.encode([2**31 * 10**9])
    with pytest.raises(ValueError, match="bytes"):
        enc.decode(np.zeros((1, enc.size + 8), np.uint8))
