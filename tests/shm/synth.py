"""Synthetic inputs with answers known by construction: modal responses with exact
frequencies, accelerometer bags, harness-output bags."""
import json

import numpy as np

from vbi_ros.bags.cdr import encode_string, encoder_for, to_stamp_ns
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.writer import BagWriter
from vbi_ros.shm.synthetic import modal_response as _modal_response

SHAPES = np.array([[0.7, 1.0, 0.7], [1.0, 0.0, -1.0], [0.7, -1.0, 0.7]])   # (sensor, mode)


def modal_response(fs, duration, freqs, zetas, shapes=SHAPES, **kw):
    """vbi_ros.shm.synthetic.modal_response with the three-sensor shapes above."""
    return _modal_response(fs, duration, freqs, zetas, shapes, **kw)


def truth(freqs, cracks=(), **extra):
    gt = {"cracks": [{"x": x, "depth": 0.5, "flexibility": 0.5} for x in cracks],
          "damaged": bool(cracks), "frequencies_damaged_hz": list(freqs),
          "frequencies_intact_hz": list(freqs), "sim_epoch": 1.0}
    gt.update(extra)
    return gt


def accel_bag(path, t, data, sensors=("A1", "A2", "A3"), truths=(), epoch=1.0,
              temperature=None, state=None, compression="none"):
    """A bag of bridge accelerometers ``data`` (n, sensors) at times ``t`` (sim s), the
    ground-truth timeline ``truths`` = [(t_effective, dict)], each logged at its time, and
    optionally ``temperature`` = (t, deg C) on /env/temperature (sensor_msgs/Temperature,
    serialized by rosbags), and ``state`` = (t, index, T, E/E_ref) on /vbi/ground_truth/state."""
    c = load_contract()
    spec = c.topics["bridge_accel"]
    w = BagWriter(path, sim_epoch=epoch, compression=compression)
    st = to_stamp_ns(t, epoch)
    if truths:
        gc = w.add_topic("/vbi/ground_truth", "std_msgs/msg/String")
        for tt, gt in truths:
            ns = int(to_stamp_ns(tt, epoch))
            w.write(gc, encode_string(json.dumps(gt)), ns, ns)
    items = []
    for k, sid in enumerate(sensors):
        items.append((w.add_topic(spec.name_for(sensor_id=sid), spec.type),
                      encoder_for(spec, sensor_id=sid).encode(
                          st, linear_acceleration__z=data[:, k]), st))
    w.write_merged(items)
    if state is not None:
        from outputs import _state_msg
        sc = w.add_topic("/vbi/ground_truth/state", "geometry_msgs/msg/Vector3Stamped")
        for tt, k, temp, r in zip(*state):
            ns = int(to_stamp_ns(tt, epoch))
            w.write(sc, _state_msg(ns, k, temp, r), ns)
    if temperature is not None:
        from rosbags.typesys import Stores, get_typestore
        store = get_typestore(Stores.ROS2_JAZZY)
        T = store.types
        tc = w.add_topic("/env/temperature", "sensor_msgs/msg/Temperature")
        for tt, v in zip(*temperature):
            ns = int(to_stamp_ns(tt, epoch))
            msg = T["sensor_msgs/msg/Temperature"](
                header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
                    sec=ns // 10**9, nanosec=ns % 10**9), frame_id="env"),
                temperature=float(v), variance=0.0)
            w.write(tc, bytes(store.serialize_cdr(msg, "sensor_msgs/msg/Temperature")), ns)
    w.close()
    return path
