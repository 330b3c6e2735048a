"""Bag writing alone: BagWriter.write_merged throughput and the writer's memory over a long run.

Synthetic contract messages (12 accelerometer topics, sensor_msgs/Imu, 200 Hz, written in
batches of 10 s as ``write_bag`` does), no simulation. Prints, in the same run:

* throughput (best of N, wall and CPU time) of the mcap bulk path, of its public-API
  fallback (``VBI_ROS_MCAP_BULK=0``; same bytes, checked here) and of zstd_fast, with ratios
  against the bulk path without compression, and the file size ratio of zstd;
* the writer's peak RSS (a fresh process each) for ``N`` and ``8 N`` messages, without and
  with splitting (``max_bag_size``): its growth per message is the writer's own index.

Run: ``.venv/bin/python benchmarks/bench_bag_write.py [--messages 1e6] [--repeat 3] [--rss one]``
"""
from __future__ import annotations

import argparse
import hashlib
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import machine

from vbi_ros.bags.cdr import encoder_for, to_stamp_ns
from vbi_ros.bags.contract import load_contract
from vbi_ros.bags.writer import BagWriter

try:
    from vbi_ros.bags import _mcap_bulk
except ImportError:      # a checkout from before it (to measure "before"): no fallback case
    _mcap_bulk = None

TOPICS = 12
RATE = 200.0
STEP = 2000          # samples per topic per batch (10 s)


def write(path: Path, n_messages: int, **options) -> int:
    """Write about ``n_messages`` synthetic messages to a new bag; returns the count."""
    spec = load_contract().topics["bridge_accel"]
    ids = [f"A{i}" for i in range(TOPICS)]
    t = np.arange(STEP) / RATE
    payloads = [encoder_for(spec, sensor_id=s).encode(
        to_stamp_ns(t), linear_acceleration__z=np.sin((j + 1) * t)) for j, s in enumerate(ids)]
    w = BagWriter(path, **options)
    conns = [w.add_topic(spec.name_for(sensor_id=s), spec.type) for s in ids]
    k = 0
    while k * STEP * TOPICS < n_messages:
        st = to_stamp_ns((k * STEP + np.arange(STEP)) / RATE)
        w.write_merged([(c, p, st) for c, p in zip(conns, payloads)])
        k += 1
    w.close()
    return k * STEP * TOPICS


def _bag_digest(path: Path) -> dict[str, str]:
    out = {}
    for p in sorted(path.iterdir()):
        h = hashlib.sha256()
        with open(p, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        out[p.name] = h.hexdigest()
    return out


def _peak_rss() -> int:
    """This process's peak RSS in bytes (VmHWM: ru_maxrss would carry the parent's peak
    over the exec on Linux)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _child(args) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="vbi_bagw_"))
    try:
        n = write(tmp / "bag", int(args.child), compression=args.compression,
                  max_bag_size=args.split)
        rss = _peak_rss()
        files = len(list((tmp / "bag").glob("*.mcap")))
        print(f"{n} {rss} {files}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _rss(n: int, compression: str, split: int) -> tuple[int, int, int]:
    # the same interpreter and launcher (e.g. a wrapper that imports another checkout)
    argv = list(getattr(sys, "orig_argv", [sys.executable, __file__]))
    me = os.path.abspath(__file__)
    head = next((argv[:i + 1] for i, a in enumerate(argv) if os.path.abspath(a) == me),
                [sys.executable, __file__])
    out = subprocess.run(head + ["--child", str(n), "--compression", compression, "--split",
                                 str(split)], check=True, capture_output=True, text=True,
                         env=os.environ).stdout.split()
    return int(out[0]), int(out[1]), int(out[2])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--messages", type=float, default=1e6)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rss", choices=("all", "one"), default="all",
                    help="peak RSS without/with compression and splitting, or only plain")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--compression", default="none", help=argparse.SUPPRESS)
    ap.add_argument("--split", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child is not None:
        _child(args)
        return
    n = int(args.messages)
    print(f"bag writing: {TOPICS} Imu topics at {RATE:g} Hz, ~{n:.3g} messages; "
          f"mcap path {'checked' if _mcap_bulk else 'pre-guard'}; {machine()}")
    tmp = Path(tempfile.mkdtemp(prefix="vbi_bagw_"))
    cases = {"bulk, none": ("1", "none"), "fallback, none": ("0", "none"),
             "bulk, zstd_fast": ("1", "zstd_fast")}
    if _mcap_bulk is None:
        del cases["fallback, none"]
    switch_name = _mcap_bulk.ENV_SWITCH if _mcap_bulk else "VBI_ROS_MCAP_BULK"
    times: dict[str, list] = {c: [] for c in cases}
    sizes: dict[str, int] = {}
    count = 0
    try:
        write(tmp / "warm-up" / "bag", 50_000)      # imports, compiled gather, caches
        for r in range(args.repeat):       # interleaved: load changes hit every case alike
            for case, (switch, comp) in cases.items():
                os.environ[switch_name] = switch
                path = tmp / f"{case.replace(', ', '_')}_{r}" / "bag"
                c0, w0 = time.process_time(), time.perf_counter()
                count = write(path, n, compression=comp)
                times[case].append((time.perf_counter() - w0, time.process_time() - c0))
                sizes[case] = sum(f.stat().st_size for f in path.glob("*.mcap"))
                if r:
                    shutil.rmtree(path.parent)
        os.environ.pop(switch_name, None)
        same = _mcap_bulk is not None and _bag_digest(tmp / "bulk_none_0" / "bag") == \
            _bag_digest(tmp / "fallback_none_0" / "bag")
        ref_wall = min(t[0] for t in times["bulk, none"])
        ref_cpu = min(t[1] for t in times["bulk, none"])
        print(f"throughput ({count} messages, best of {args.repeat}; ratios vs bulk, none):")
        for case, ts in times.items():
            wall, cpu = min(t[0] for t in ts), min(t[1] for t in ts)
            print(f"  {case:16s} wall {wall:6.2f} s ({count / wall / 1e3:6.0f} k msg/s, "
                  f"{sizes[case] / wall / 2**20:6.1f} MiB/s written) x{wall / ref_wall:5.2f}   "
                  f"cpu {cpu:6.2f} s x{cpu / ref_cpu:5.2f}   file {sizes[case] / 2**20:7.1f} MiB")
        print(f"  zstd_fast: {sizes['bulk, none'] / sizes['bulk, zstd_fast']:.1f}x smaller; "
              f"fallback bytes identical to the bulk path's: {same}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("writer peak RSS (fresh process each):")
    configs = (("none", 0), ("zstd_fast", 0), ("none", 256 * 2**20))
    for comp, split in configs[:1 if args.rss == "one" else None]:
        (n1, r1, f1), (n4, r4, f4) = _rss(n, comp, split), _rss(8 * n, comp, split)
        label = f"{comp}, " + (f"split {split // 2**20} MiB" if split else "no split")
        print(f"  {label:26s} {n1:>10} msgs {r1 / 2**20:7.1f} MiB ({f1} files)   {n4:>10} msgs "
              f"{r4 / 2**20:7.1f} MiB ({f4} files)   growth {(r4 - r1) / (n4 - n1):+.3f} B/msg")


if __name__ == "__main__":
    main()
