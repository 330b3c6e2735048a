"""B4: live streaming -- sim node + recorder node in separate processes over DDS.

The B2 scenario (paper-ex3-3cracks, 7-DOF truck, 20 modes; 12 bridge sensors at 200 Hz,
vehicle topics at 100 Hz, /clock 100 Hz, /vbi/markers) for ``--duration`` s of sim time, at
increasing ``real_time_factor`` (0 = flat out). For each factor the recorder's bag is
compared topic by topic with the headless bag of the same scenario (same messages by
construction): a run is lossless when every reliable topic (sensors, vehicles, markers,
ground truth) has all its messages, byte for byte (/clock is best-effort by contract, depth
1: its losses are printed, not counted; /diagnostics is wall-clock paced and not compared).
The recorder runs on wall time, so the achieved factor is measured from its receive times.
``--hogs N`` runs N busy-loop processes beside the nodes; ``--no-flow-control`` runs the sim
node without its flow control (for comparison). Prints the highest lossless factor and the
loss at every factor tried.
Target (issues 7, 13): >= 5x, and lossless at every factor.
Run: ``.venv/bin/python benchmarks/bench_b4_live.py [--duration 20] [--factors 5 10 20 0]``

``--monitoring`` (issue 15, "Live"): the ``monitoring-hour`` preset instead (traffic both
ways, temperature, ambient excitation, a crack appearing and growing within the run: damage
times scaled into ``--duration``; markers every 10 s) for ``--duration`` s of sim time (e.g.
1800 = 30 simulated minutes) at high factors. Besides the byte-for-byte comparison with the
headless bag, the recorder's own check is printed: its bag must say ``verified`` (the sim
node's final per-topic published counts arrived) with nothing ``lost``; the messages per
wall second recorded are printed too.
Run: ``nice -n 5 .venv/bin/python benchmarks/bench_b4_live.py --monitoring --duration 1800
--factors 50``
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml
from _common import b2_scenario, machine

from vbi_ros.bags.headless import write_bag
from vbi_ros.bags.reader import read_bag
from vbi_ros.ros.spawn import node_command, node_env
from vbi_ros.sim.simulation import Simulation


def _node(module: str, params: list[str], env, log: Path) -> subprocess.Popen:
    return subprocess.Popen(node_command(module, *params), env=env, stdout=open(log, "w"),
                            stderr=subprocess.STDOUT)


def _stop(p: subprocess.Popen, timeout=30.0):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def counts(path: Path) -> tuple[dict[str, int], dict[str, list[int]]]:
    """Messages per topic and their log times (ns) of a bag."""
    by = read_bag(path).messages_by_topic()
    return {t: len(m) for t, m in by.items()}, {t: [x.log_time for x in m] for t, m in by.items()}


def achieved_factor(live_log, sim_stamps) -> float:
    """Sim-time span / wall span of one topic's messages (the recorder runs on wall time,
    so its log times are receive times; the headless bag's log times are the sim stamps)."""
    n = min(len(live_log), len(sim_stamps))
    wall = (live_log[n - 1] - live_log[0]) * 1e-9
    return (sim_stamps[n - 1] - sim_stamps[0]) * 1e-9 / wall if wall > 0 else float("nan")


def payloads(path: Path) -> dict[str, list[bytes]]:
    """Message payloads per topic of a bag."""
    return {t: [bytes(m.data) for m in ms] for t, ms in read_bag(path).messages_by_topic().items()}


def hogs(n: int) -> list[subprocess.Popen]:
    """``n`` busy-loop processes (CPU load beside the nodes)."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def recorder_report(path: Path) -> dict:
    """The recorder's completeness report stored in its bag (``vbi_ros.recording``)."""
    custom = read_bag(path).metadata.get("custom_data") or {}
    return json.loads(custom.get("vbi_ros.recording", "{}"))


def monitoring_scenario(duration: float):
    """monitoring-hour for ``duration`` s: its crack appears at 1/3 and stops growing at 2/3
    of the run (the preset's 20 and 40 min of its hour)."""
    from vbi_ros.sim import scenario as sc
    a, b = duration / 3.0, 2.0 * duration / 3.0
    return sc.load_scenario("monitoring-hour", overrides=[
        f"solver.duration={duration!r}", f"damage.cracks.0.times=[{a!r}, {b!r}]"])


def run_live(scenario: Path, factor: float, out: Path, domain: int, flow: bool = True):
    env = node_env(domain)
    rec = _node("recorder_node", [f"output:={out}"], env,
                out.parent / f"{out.name}_rec.log")
    t0 = time.monotonic()
    sim = _node("sim_node", [f"scenario:={scenario}", f"real_time_factor:={float(factor)}",
                             "wait_for_subscribers:=1", f"flow_control:={str(flow).lower()}"],
                env, out.parent / f"{out.name}_sim.log")
    try:
        sim.wait(timeout=3600)
    finally:
        wall = time.monotonic() - t0
        time.sleep(1.0)
        _stop(rec, timeout=90.0)   # it first writes its backlog (up to 60 s)
        _stop(sim)
    return counts(out), wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--factors", type=float, nargs="+", default=[1, 2, 5, 10, 20, 40, 0],
                    help="real-time factors to try (0 = flat out)")
    ap.add_argument("--duration", type=float, default=20.0, help="sim seconds per run")
    ap.add_argument("--hogs", type=int, default=0, help="busy-loop processes beside the nodes")
    ap.add_argument("--no-flow-control", action="store_true",
                    help="run the sim node with flow_control:=false (for comparison)")
    ap.add_argument("--monitoring", action="store_true",
                    help="the monitoring-hour preset (traffic, temperature, ambient, a growing "
                         "crack) for --duration s instead of the B2 scenario")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="vbi_b4_"))
    try:
        scn = monitoring_scenario(args.duration) if args.monitoring else \
            b2_scenario(20, args.duration)
        path = tmp / "b4.yaml"
        path.write_text(yaml.safe_dump(scn.resolved_dict(), sort_keys=False))
        t_hl = time.perf_counter()
        write_bag(Simulation.load(str(path)), tmp / "headless", progress=False)
        t_hl = time.perf_counter() - t_hl
        ref, ref_t = counts(tmp / "headless")
        probe = "/vbi/bridge/accel/span2_accel" if args.monitoring else \
            "/vbi/bridge/accel/accelerometer_0"
        n_ref = sum(v for k, v in ref.items() if k != "/vbi/ground_truth")
        ref_data = payloads(tmp / "headless")
        what = "monitoring-hour" if args.monitoring else "B2"
        print(f"B4  live sim node + recorder, {what} scenario for {args.duration:g} s sim time: "
              f"{n_ref} messages on {len(ref)} topics ({n_ref / args.duration:.0f} msg per sim s); "
              f"flow control {'off' if args.no_flow_control else 'on'}, {args.hogs} CPU hog(s); "
              f"headless bag in {t_hl:.1f} s ({args.duration / t_hl:.1f}x real time); "
              f"{machine()}")
        n_ref = sum(v for k, v in ref.items() if k not in ("/vbi/ground_truth", "/clock", "/diagnostics"))
        print(f"{'factor':>7s} {'achieved':>8s} {'wall s':>7s} {'received':>9s} {'lost':>6s} "
              f"{'differ':>6s} {'/clock lost':>11s} {'msg/s':>7s} {'recorder check':>15s}"
              f"  worst topic")
        best, lossy = None, []
        domain = 100 + os.getpid() % 90
        loaders = hogs(args.hogs)
        try:
            for i, f in enumerate(args.factors):
                out = tmp / f"live{i}"
                (got, got_t), wall = run_live(path, f, out, domain + i,
                                              flow=not args.no_flow_control)
                ach = achieved_factor(got_t.get(probe, [0, 0]), ref_t[probe])
                skip = ("/clock", "/diagnostics")
                lost = {t: ref[t] - got.get(t, 0) for t in ref if t not in skip}
                live_data = payloads(out)
                differ = sum(1 for t in lost if live_data.get(t, []) != ref_data[t])
                clock_lost = ref.get("/clock", 0) - got.get("/clock", 0)
                n_lost = sum(max(0, v) for v in lost.values())
                worst = max(lost, key=lambda t: lost[t])
                name = "flat out" if f == 0 else f"{f:g}"
                rep = recorder_report(out)
                ok = bool(rep.get("verified")) and not rep.get("lost")
                check = "verified, 0 lost" if ok else \
                    f"{'verified' if rep.get('verified') else 'UNVERIFIED'}, " \
                    f"{sum(rep.get('lost', {}).values())} LOST"
                # reliable messages recorded per wall second while running (the achieved
                # factor times the messages per sim second; start-up not included)
                rate = ach * (n_ref - n_lost) / args.duration
                print(f"{name:>7s} {ach:8.1f} {wall:7.1f} {n_ref - n_lost:9d} {n_lost:6d} "
                      f"{differ:6d} {clock_lost:11d} {rate:7.0f} {check:>15s}  "
                      f"{worst if n_lost else '-'} {lost[worst] if n_lost else ''}", flush=True)
                if n_lost == 0 and differ == 0 and ok:
                    if best is None or f == 0 or (best[0] != 0 and f > best[0]):
                        best = (f, ach)
                else:
                    lossy.append((name, n_lost, 100.0 * n_lost / n_ref))
                    for log in sorted(tmp.glob(f"live{i}_*.log")):   # why: the nodes' last words
                        tail = log.read_text(errors="replace").strip().splitlines()[-8:]
                        print(f"--- {log.name} (last lines)\n" + "\n".join(tail))
        finally:
            for h in loaders:
                h.kill()
                h.wait()
        print("highest real_time_factor with zero messages lost: "
              + ("none" if best is None else
                 ("flat out" if best[0] == 0 else f"{best[0]:g}") + f" (achieved {best[1]:.1f})"))
        print("loss at the others: " + ("none" if not lossy else "; ".join(
            f"{n}: {k} messages ({p:.2f} %)" for n, k, p in lossy)))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
