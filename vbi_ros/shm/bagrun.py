"""The pipeline on a recorded bag (``vbi-ros monitor``, notebooks) and its outputs as a bag
with the harness topics plus a CSV.

>>> run = monitor_bag("bags/run1", MonitorConfig(window_s=20, step_s=5,
...                   training_windows=5))                          # doctest: +SKIP
>>> [r.indicator for r in run.results]                              # doctest: +SKIP
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vbi_ros.bags.bagstream import index_bag, iter_chunks, read_strings_topic
from vbi_ros.bags.bindings import binding
from vbi_ros.bags.cdr import encode_string, encoder_for
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.reader import Series
from vbi_ros.bags.writer import BagWriter
from vbi_ros.errors import ConfigError
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.identify import require_pyoma2
from vbi_ros.shm.messages import Encoder, topics
from vbi_ros.shm.pipeline import MonitorPipeline, WindowResult
from vbi_ros.shm.truth import STATE_TOPIC, TRUTH_TOPIC

__all__ = ["ACCEL_KEY", "MonitorRun", "select_sensors", "monitor_bag", "CSV_FIELDS", "write_csv",
           "write_outputs"]

#: the contract topic of bridge accelerometers (their kind's binding)
ACCEL_KEY = binding("accelerometer").topic


@dataclass
class MonitorRun:
    """Results of the pipeline over a bag."""

    source: Path
    sensors: list
    config: MonitorConfig
    results: list           # WindowResult, in window order
    epoch: float
    truth_messages: list    # (log_time ns, CDR bytes) of /vbi/ground_truth
    ground_truth: dict
    skipped: list           # (window index, why)
    tracks: list
    truth_state: Series | None = None   # the input's /vbi/ground_truth/state Series (T, E/E_ref)


def select_sensors(bag, sensors=None) -> dict:
    """sensor id -> topic info of the bag's bridge accelerometers (all, or ``sensors`` ids or
    topic names); ConfigError naming what is there if none or an unknown one. ``bag``: a
    :class:`~vbi_ros.bags.reader.BagData` or a :class:`~vbi_ros.bags.bagstream.BagIndex`."""
    found = bag.sensors(ACCEL_KEY)
    if not found:
        raise ConfigError(f"{bag.path}: no bridge accelerometer topics (/vbi/bridge/accel/<id>) "
                          "to monitor")
    if not sensors:
        return dict(sorted(found.items()))
    by_topic = {getattr(s, "topic", getattr(s, "name", None)): k for k, s in found.items()}
    out = {}
    for name in sensors:
        key = by_topic.get(name, name)
        if key not in found:
            raise ConfigError(f"sensor {name!r} is not a bridge accelerometer of {bag.path}; "
                              f"it has {', '.join(sorted(found))}")
        out[key] = found[key]
    return out


def _check_length(topics: dict, config: MonitorConfig) -> None:
    """Window longer than the data, or too few windows (from the index's counts and log-time
    spans: a sample period is added to the span of the samples)."""
    spans = {}
    for k, t in topics.items():
        if t.count > 2:
            span = (t.last_ns - t.first_ns) / 1e9
            spans[k] = span + span / (t.count - 1)
        else:
            spans[k] = 0.0
    shortest = min(spans, key=lambda k: spans[k])
    d = spans[shortest]
    if config.window_s > d + 1e-9:
        raise ConfigError(f"window_s {config.window_s:g} s is longer than the data "
                          f"({d:g} s of {shortest}): use a shorter window")
    n = math.floor((d - config.window_s) / config.step_s + 1e-9) + 1
    if n < config.training_windows + 1:
        raise ConfigError(f"{d:g} s of data give about {n} windows of {config.window_s:g} s every "
                          f"{config.step_s:g} s, but training needs {config.training_windows} "
                          "and monitoring at least 1 more: shorten window_s/step_s or lower "
                          "training_windows")


def monitor_bag(bag_dir, config: MonitorConfig, sensors=None, temperature_topic: str | None = None,
                chunk_s: float | None = None, jobs: int = 1) -> MonitorRun:
    """Run :class:`MonitorPipeline` over a bag's accelerometers, streamed chunk by chunk
    (:mod:`~vbi_ros.bags.bagstream`: memory bounded by the window, not the bag). The
    pipeline's result does not depend on how the samples are chunked; ``chunk_s`` is kept
    for callers that fed fixed time chunks and is ignored (the MCAP chunks are used).
    ``jobs`` > 1 identifies that many windows at once in worker processes (same results).

    Raises ConfigError (no accelerometers, window longer than the data, too few windows,
    pyOMA2 missing) or BagError (unreadable bag).
    """
    require_pyoma2()
    index = index_bag(bag_dir)
    chosen = select_sensors(index, sensors)
    _check_length(chosen, config)
    if temperature_topic and temperature_topic not in index.topics:
        raise ConfigError(f"temperature topic {temperature_topic} is not in {index.path}")
    by_topic = {t.name: k for k, t in chosen.items()}
    value_path = {t.name: load_contract().topics[ACCEL_KEY].primary.path
                  for t in chosen.values()}
    wanted = list(by_topic) + ([temperature_topic] if temperature_topic else [])
    has_state = STATE_TOPIC in index.topics and index.topics[STATE_TOPIC].count > 0
    if has_state:
        wanted.append(STATE_TOPIC)
    pool = None
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor
        pool = ProcessPoolExecutor(max_workers=jobs)
    pipe = MonitorPipeline(list(chosen), config, temperature=bool(temperature_topic),
                           executor=pool, max_ahead=2 * jobs)
    results: list[WindowResult] = []
    state_parts: list[tuple] = []
    epoch = index.sim_epoch
    try:
        for part in iter_chunks(index, wanted):
            if temperature_topic in part:
                dec, f = part[temperature_topic]
                results += pipe.push_temperature(f["stamp_ns"] / 1e9 - epoch,
                                                 dec.component(f, "temperature"))
            for name, key in by_topic.items():
                if name in part:
                    dec, f = part[name]
                    results += pipe.push(key, f["stamp_ns"] / 1e9 - epoch,
                                         dec.component(f, value_path[name]))
            if has_state and STATE_TOPIC in part:
                state_parts.append(part[STATE_TOPIC])
        results += pipe.finish()
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    if pipe.problem:
        raise ConfigError(f"{index.path}: {pipe.problem}; train longer (training_windows) or "
                          "check the band (fmin_hz, fmax_hz)")
    texts = read_strings_topic(index, TRUTH_TOPIC) if TRUTH_TOPIC in index.topics else []
    truth_msgs = [(log, encode_string(text)) for log, text in texts]
    gt = index.ground_truth
    if not gt and texts and "vbi_ros.ground_truth" not in index.custom_data:
        try:
            gt = json.loads(texts[-1][1])     # as the full reader: the last message
        except ValueError:
            gt = {}
    truth_state = None
    if state_parts:
        dec = state_parts[0][0]
        cat = {k: np.concatenate([f[k] for _, f in state_parts]) for k in state_parts[0][1]}
        log = cat.pop("log_time")
        stamp = cat.pop("stamp_ns") / 1e9
        spec = index.topics[STATE_TOPIC]
        truth_state = Series(STATE_TOPIC, spec.type, spec.key, spec.ids, log, stamp,
                             stamp - epoch, cat, None, None, dec)
    return MonitorRun(index.path, list(chosen), config, results, epoch, truth_msgs,
                      gt, list(pipe.buffer.skipped), list(pipe.tracks), truth_state)


CSV_FIELDS = ("window", "t_start_s", "t_end_s", "state", "indicator", "threshold", "dof",
              "exceeded", "alarm_since_s", "temperature_c", "vibration_log10", "n_modes")


def write_csv(run: MonitorRun, path) -> None:
    """One row per window; the tracked frequencies as f<k>_hz columns (track k)."""
    n_tr = len(run.tracks)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(CSV_FIELDS) + [f"f{k}_hz" for k in range(n_tr)])
        for r in run.results:
            tf = list(r.track_frequencies) or [math.nan] * n_tr
            w.writerow([r.index, repr(r.t_start), repr(r.t_end), r.state, repr(r.indicator),
                        repr(r.threshold), r.dof, "" if r.exceeded is None else int(r.exceeded),
                        "" if r.alarm_since is None else repr(r.alarm_since),
                        repr(r.temperature), repr(r.vibration), len(r.modes)]
                       + [repr(f) for f in tf])


def write_outputs(run: MonitorRun, out_dir) -> dict:
    """``OUT/monitor/`` (a bag: the harness topics + the input's ground-truth messages and its
    state stream /vbi/ground_truth/state, so the bag alone scores against a truth that follows
    temperature) and
    ``OUT/monitor.csv``. Nothing is left behind if writing fails."""
    out = Path(out_dir)
    bag_dir, csv_path = out / "monitor", out / "monitor.csv"
    for p in (bag_dir, csv_path):
        if p.exists():
            raise ConfigError(f"{p}: already exists; choose a new --out directory")
    out.mkdir(parents=True, exist_ok=True)
    enc = Encoder(run.epoch)
    spec = topics()
    writer = BagWriter(bag_dir, sim_epoch=run.epoch)
    ok = False
    try:
        conn = {k: writer.add_topic(s.name, s.type) for k, s in spec.items()}
        if run.truth_messages:
            tc = writer.add_topic(TRUTH_TOPIC, "std_msgs/msg/String")
            for log, data in run.truth_messages:
                writer.write(tc, data, log, log)
        if run.truth_state is not None:
            st = run.truth_state
            spec_st = load_contract().topics["ground_truth_state"]
            sc = writer.add_topic(spec_st.name, spec_st.type)
            stamp = np.rint(np.asarray(st.stamp, dtype=np.float64) * 1e9).astype(np.int64)
            writer.write_merged([(sc, encoder_for(spec_st).encode(
                stamp, vector=st.fields["vector"]), st.log_time)])
        if run.ground_truth:
            writer.set_ground_truth(run.ground_truth)
        writer.set_custom_data("vbi_ros.monitor", json.dumps(
            {"config": run.config.as_dict(), "sensors": run.sensors, "source": str(run.source)}))
        for r in run.results:
            ns = enc.stamp_ns(r)
            writer.write(conn["shm_modes"], enc.modes(r, run.sensors), ns, ns)
            writer.write(conn["shm_indicator"], enc.indicator(r), ns, ns)
            writer.write(conn["shm_alarm"], enc.alarm(r), ns, ns)
        counts = writer.close()
        tmp = csv_path.with_suffix(".csv.partial")
        write_csv(run, tmp)
        os.replace(tmp, csv_path)
        ok = True
        return {"bag": str(bag_dir), "csv": str(csv_path), "messages": counts}
    finally:
        if not ok:
            writer.abort()
            shutil.rmtree(bag_dir, ignore_errors=True)
            for p in (csv_path, csv_path.with_suffix(".csv.partial")):
                p.unlink(missing_ok=True)
