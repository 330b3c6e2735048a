"""``vbi-ros simulate SCENARIO [--out FILE.npz] [--bag DIR [--compression zstd_fast]
[--max-bag-size SIZE] [--max-bag-duration S]]``: run a scenario headless (no ROS).

``--out`` saves time, bridge response at every sensor position, vehicle DOFs (with rates and
accelerations), contact forces and every sensor's samples (measured and clean) to a NumPy
``.npz`` on one time base from t = 0 (docs/npz.md); ``--bag`` writes the same
rosbag2/MCAP bag the sim node + recorder would record, optionally zstd-compressed and split
into files by size and/or sim-time duration as rosbag2 and the recorder node do. A partially
written output is removed on failure, never left looking complete; a run killed outright
(SIGKILL, power loss) leaves its finished files and chunks for ``vbi-ros bag recover``.

Paths are taken as meant: ``..`` is resolved first (``--bag victim/new/..`` is ``victim``,
which exists, so it is refused); ``--bag`` must be a new directory; ``--out`` is written to a
fresh temporary file beside it (O_EXCL, never through an existing name or symlink) renamed
into place at the end; on failure exactly what was created (the temporary file, the
directories made for it) is removed.
"""
from __future__ import annotations

import errno
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from vbi_ros import _gc
from vbi_ros.errors import ConfigError

if TYPE_CHECKING:  # numpy is imported where it is used: `vbi-ros --help` stays quick
    import numpy as np


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="run a scenario headless; save .npz and/or a bag",
                       description=__doc__)
    p.add_argument("scenario", nargs="?", default="default",
                   help="preset name or scenario YAML (default: the built-in scenario)")
    p.add_argument("--out", type=Path, help="write results to this .npz file")
    p.add_argument("--bag", type=Path, help="write a rosbag2 (MCAP) bag to this new directory")
    p.add_argument("--compression", default="none", help="bag chunk compression: none, "
                   "zstd_fast, zstd_small (default none; docs/performance.md: size and speed)")
    p.add_argument("--max-bag-size", default="0", metavar="SIZE",
                   help="split the bag into MCAP files of about SIZE, as rosbag2 does: bytes "
                   "or with a unit (512MiB); 0 = no split (default)")
    p.add_argument("--max-bag-duration", default="0", metavar="S",
                   help="split the bag every S seconds of sim time; 0 = no split (default)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="scenario override, repeatable (e.g. --set vehicles.0.speed=20)")
    p.add_argument("--seed", type=int, default=None, help="override the base seed")
    p.add_argument("--duration", default=None, metavar="TIME",
                   help="simulated time: seconds (86400) or with a unit s, min, h, d (24h); "
                   "= --set solver.duration=TIME")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)


def _load(args):
    """(the simulation, BagWriter's split options): the output arguments checked, the
    scenario loaded and built."""
    from vbi_ros.sim.simulation import Simulation

    if args.out is None and args.bag is None:
        raise ConfigError("nothing to write: give --out FILE.npz and/or --bag DIR")
    from vbi_ros.bags.writer import normalize_path
    if args.out is not None and args.out.suffix != ".npz":
        raise ConfigError(f"--out {args.out}: must end in .npz")
    if args.out is not None and normalize_path(args.out).is_dir():
        raise ConfigError(f"--out {args.out}: is a directory; give a file name ending in .npz")
    if args.bag is not None and os.path.lexists(normalize_path(args.bag)):
        raise ConfigError(f"--bag {args.bag}: already exists; a bag needs a new directory")
    split = _bag_options(args)
    overrides = list(args.set) + ([] if args.duration is None
                                  else [f"solver.duration={args.duration}"])
    return Simulation.load(args.scenario, overrides=overrides, seed=args.seed), split


def run(args) -> int:
    with _gc.setup():   # imports and building: no garbage to look for (vbi_ros/_gc.py)
        sim, split = _load(args)
    from vbi_ros.sim import budget

    if sim.scenario.unbounded:
        raise ConfigError("solver.duration is unbounded: a headless run needs an end; give "
                          "one (e.g. --duration 24h)")
    # the outputs' size and the .npz's memory, before running
    budget.check(sim.scenario, npz=args.out is not None, bag=args.bag is not None)
    for w in sim.warnings:
        print(f"vbi-ros: warning: {w}", file=sys.stderr)
    if args.bag is not None:
        from vbi_ros.bags.headless import write_bag
        res = write_bag(sim, args.bag, compression=args.compression, **split,
                        progress=None if not args.quiet else False)  # removes it on failure
        if not args.quiet:
            n = sum(res["messages"].values())
            print(f"wrote {args.bag}: {n} messages on {len(res['messages'])} topics, "
                  f"{res['sim_s']:.2f} s simulated in {res['wall_s']:.2f} s wall "
                  f"({res['sim_s'] / max(res['wall_s'], 1e-9):.0f}x real time)")
        if args.out is not None:
            sim.reset()
    if args.out is not None:
        _write_npz(sim, args.out)
        if not args.quiet:
            print(f"wrote {args.out}")
    return 0


def _bag_options(args) -> dict:
    """``--compression``, ``--max-bag-size``, ``--max-bag-duration`` checked before the run
    (the rules are BagWriter's: :func:`vbi_ros.bags.writer.check_options`)."""
    from vbi_ros.bags.writer import PRESETS, check_options
    from vbi_ros.sim.budget import parse_size
    size_text, dur_text = str(args.max_bag_size).strip(), str(args.max_bag_duration).strip()
    given = [f for f, v, d in (("--compression", args.compression, "none"),
                               ("--max-bag-size", size_text, "0"),
                               ("--max-bag-duration", dur_text, "0")) if v != d]
    if args.bag is None and given:
        raise ConfigError(f"{given[0]} applies to a bag: give --bag DIR too")
    if args.compression not in PRESETS:
        raise ConfigError(f"--compression {args.compression!r}: not one of "
                          f"{', '.join(PRESETS)}")
    try:
        size = 0 if size_text in ("0", "0B") else parse_size(size_text)
    except ConfigError:
        raise ConfigError(f"--max-bag-size {size_text!r}: not a size (bytes, or with a unit "
                          "as in 512MiB; 0 = no split)") from None
    try:
        duration = float(dur_text)
    except ValueError:
        duration = float("nan")
    if not (duration >= 0 and duration < float("inf")):
        raise ConfigError(f"--max-bag-duration {dur_text!r}: not a number of seconds >= 0 "
                          "(0 = no split)")
    size, duration = check_options(args.compression, size, duration)
    return {"max_bag_size": size, "max_bag_duration": duration}


def collect(sim) -> dict[str, np.ndarray]:
    """Run ``sim`` from its start to its end; every array of the ``.npz`` (docs/npz.md).

    One time base: ``t`` (n_steps + 1,) = 0, dt, ..., with the initial state at t = 0; every
    solver array has one row per ``t``; each sensor's samples fall on it
    (``sensor/<id>/index`` are their rows in ``t``). With a damage timeline each row's ``q``
    is in the modal basis of its ``damage_state`` (``mode_shape`` of that state); the
    physical outputs (deflection, acceleration, curvature) are computed per row in it."""
    import numpy as np
    if sim.step_count:
        sim.reset()
    xs = np.array(sorted({float(s.spec.x) for s in sim.sensors if hasattr(s.spec, "x")}))
    hists = [sim.current_history()]                         # t = 0
    parts = [sim.bridge_response(hists[0], xs)] if len(xs) else []
    samples: dict[str, list] = {s.id: [] for s in sim.sensors}
    while not sim.done:
        # one damage state (modal basis) and E ratio per call: the response of its rows
        # is computed in the basis they are in
        batch = sim.advance(sim.segment_steps(5000))
        for sid, smp in batch.sensors.items():
            samples[sid].append(smp)
        hists.append(sim.solver_history)
        if len(xs):
            parts.append(sim.bridge_response(sim.solver_history, xs))
    t = np.concatenate([h.t for h in hists])
    n_states = sim.n_damage_states
    out = {"t": t, "x": xs, "dt": np.array(sim.dt),
           "static_correction": np.array(bool(sim.scenario.solver.static_correction)),
           "omega_rad_s": sim.state_modes(0).omega, "omega_intact_rad_s": sim.intact_omega(),
           "damage_state": sim.damage_state_at(np.rint(t / sim.dt).astype(np.int64)),
           "omega_states_rad_s": np.array([sim.state_modes(k).omega
                                           for k in range(n_states)], float)}
    if len(xs):
        for key in ("deflection", "acceleration", "curvature"):
            out[key] = np.vstack([p[key] for p in parts])
        out["mode_shape"] = np.array([sim.state_modes(k).shape(xs, 0)
                                      for k in range(n_states)], float)
        out["mode_curvature"] = np.array([sim.state_modes(k).shape(xs, 2)
                                          for k in range(n_states)], float)
    out["q"] = np.vstack([h.q for h in hists])
    for iv, vid in enumerate(sim.vehicle_ids):
        vh = [h.vehicles[iv] for h in hists]
        out[f"vehicle/{vid}/dof_names"] = np.array(sim.runs[iv].model.dof_names, dtype=str)
        out[f"vehicle/{vid}/dofs"] = np.vstack([v.y for v in vh])
        out[f"vehicle/{vid}/dofs_velocity"] = np.vstack([v.yd for v in vh])
        out[f"vehicle/{vid}/dofs_acceleration"] = np.vstack([v.ydd for v in vh])
        out[f"vehicle/{vid}/wheel_names"] = np.array(
            [w.name for w in sim.runs[iv].model.wheels], dtype=str)
        out[f"vehicle/{vid}/contact_force"] = np.vstack([v.contact_force for v in vh])
        out[f"vehicle/{vid}/contact_x"] = np.vstack([v.contact_x for v in vh])
        out[f"vehicle/{vid}/x"] = np.concatenate([v.x for v in vh])
        out[f"vehicle/{vid}/active"] = np.concatenate([v.active for v in vh])
    for sid, parts in samples.items():
        st = np.concatenate([p.t for p in parts])
        out[f"sensor/{sid}/t"] = st
        out[f"sensor/{sid}/index"] = np.rint(st / sim.dt).astype(np.int64)
        out[f"sensor/{sid}/measured"] = np.vstack([p.measured for p in parts])
        out[f"sensor/{sid}/clean"] = np.vstack([p.clean for p in parts])
    out["ground_truth_json"] = np.array(json.dumps(sim.ground_truth()))
    return out


def _write_npz(sim, path: Path) -> None:
    import numpy as np

    from vbi_ros.bags.writer import normalize_path
    data = collect(sim)
    target = normalize_path(path)
    created: list[Path] = []          # directories made for it, deepest first
    q = target.parent
    while not os.path.lexists(q) and q != q.parent:
        created.append(q)
        q = q.parent
    tmp = None
    try:
        try:
            for d in reversed(created):
                os.mkdir(d)
            # a fresh name (mkstemp: O_CREAT | O_EXCL, random), so a planted file or
            # symlink named like the output is never written through
            fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.",
                                       suffix=".partial")
        except OSError as exc:
            raise ConfigError(f"--out {path}: cannot create ({exc.strerror})") from None
        try:
            with os.fdopen(fd, "wb") as fh:
                # numpy's stub types **kwds as if a name could be allow_pickle (none is)
                np.savez_compressed(fh, **data)  # type: ignore[arg-type]
            os.chmod(tmp, 0o644)
            os.replace(tmp, target)
        except OSError as exc:
            hint = "disk full" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else exc.strerror
            raise ConfigError(f"--out {path}: write failed ({hint}); nothing was written") \
                from None
        tmp = None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            for d in created:
                try:
                    os.rmdir(d)
                except OSError:
                    break
