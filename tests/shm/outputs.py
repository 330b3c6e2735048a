"""Write harness-output bags directly (rosbags' serializer, JSON by hand): an independent
writer for the scorer's tests, so they do not lean on vbi_ros.shm.messages.Encoder."""
import json

from rosbags.typesys import Stores, get_typestore

from vbi_ros.bags.cdr import encode_string, encoder_for, to_stamp_ns
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.writer import BagWriter

STORE = get_typestore(Stores.ROS2_JAZZY)


def _alarm(ns, level, state, location=None):
    T = STORE.types
    values = [T["diagnostic_msgs/msg/KeyValue"](key="state", value=state)]
    if location is not None:
        values.append(T["diagnostic_msgs/msg/KeyValue"](key="location_x", value=repr(location)))
    st = T["diagnostic_msgs/msg/DiagnosticStatus"](level=level, name="my pipeline",
                                                   message=state, hardware_id="", values=values)
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id="bridge")
    msg = T["diagnostic_msgs/msg/DiagnosticArray"](header=hdr, status=[st])
    return bytes(STORE.serialize_cdr(msg, "diagnostic_msgs/msg/DiagnosticArray"))


def _state_msg(ns, index, temperature, e_ratio):
    T = STORE.types
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id="bridge")
    msg = T["geometry_msgs/msg/Vector3Stamped"](header=hdr, vector=T["geometry_msgs/msg/Vector3"](
        x=float(index), y=float(temperature), z=float(e_ratio)))
    return bytes(STORE.serialize_cdr(msg, "geometry_msgs/msg/Vector3Stamped"))


def outputs_bag(path, windows, truths=(), epoch=1.0, state=None):
    """``windows``: dicts with t_start, t_end, freqs (list), level, state, [location],
    [indicator, threshold]; ``truths``: [(t, ground-truth dict)] logged at t; ``state``:
    optional (t, damage-state index, T (deg C), E/E_ref) arrays written on
    /vbi/ground_truth/state."""
    c = load_contract().topics
    w = BagWriter(path, sim_epoch=epoch)
    if state is not None:
        sc = w.add_topic(c["ground_truth_state"].name, c["ground_truth_state"].type)
        for t, k, temp, r in zip(*state):
            ns = int(to_stamp_ns(t, epoch))
            w.write(sc, _state_msg(ns, k, temp, r), ns, ns)
    if truths:
        gc = w.add_topic("/vbi/ground_truth", "std_msgs/msg/String")
        for t, gt in truths:
            ns = int(to_stamp_ns(t, epoch))
            w.write(gc, encode_string(json.dumps(gt)), ns, ns)
    mc = w.add_topic(c["shm_modes"].name, c["shm_modes"].type)
    ic = w.add_topic(c["shm_indicator"].name, c["shm_indicator"].type)
    ac = w.add_topic(c["shm_alarm"].name, c["shm_alarm"].type)
    vec = encoder_for(c["shm_indicator"])
    for win in windows:
        ns = int(to_stamp_ns(win["t_end"], epoch))
        obj = {"t_start": win["t_start"], "t_end": win["t_end"],
               "modes": [{"frequency_hz": f} for f in win["freqs"]]}
        w.write(mc, encode_string(json.dumps(obj)), ns)
        w.write(ic, vec.encode_one(ns, vector=(win.get("indicator", 1.0),
                                               win.get("threshold", 2.0), 1.0)), ns)
        w.write(ac, _alarm(ns, win["level"], win["state"], win.get("location")), ns)
    w.close()
    return path
