"""What a scenario will cost, estimated from its numbers before anything is allocated.

:func:`estimate` gives the solver steps, the memory of the modal analysis, the road profile
and the run, and the size of its outputs (a bag, a ``.npz``); :func:`check` refuses a run
over the process-wide :class:`Limits` with one line giving the estimate, the limit and the
flag that raises it (the ``vbi-ros`` command sets the limits from ``--max-steps``,
``--max-memory``, ``--max-output``). The numbers are estimates (within a factor of about 2
for the shipped presets), meant to tell a run of minutes from one of days and one that fits
in memory from one that cannot.
"""
from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, replace

from vbi_ros.errors import ConfigError

GiB = 1024 ** 3


class ResourceError(ConfigError):
    """A run refused because its estimated cost exceeds a limit."""


@dataclass(frozen=True)
class Limits:
    """Largest run accepted: solver steps, bytes of memory, bytes of output."""

    max_steps: int = 100_000_000
    max_memory: int = 4 * GiB
    max_output: int = 20 * GiB


_limits = Limits()


def limits() -> Limits:
    """The limits in force in this process."""
    return _limits


def set_limits(**kw) -> Limits:
    """Change some of the limits of this process (``None`` values keep the current)."""
    global _limits
    _limits = replace(_limits, **{k: v for k, v in kw.items() if v is not None})
    return _limits


CLOCK_BYTES = 50
#: modal analysis: bytes per mode^2 per (1 + a quarter of the pieces and cracks beyond one):
#: the tabulated mode shapes (value, slope, curvature at ~40 points per mode and mode)
MODAL_BYTES_PER_MODE2 = 5000
#: exact modal analysis: seconds per mode^2 (measured: 20, 40, 60 modes of the default
#: bridge in 4, 26, 41 s on a shared 2-core EPYC)
MODAL_SECONDS_PER_MODE2 = 0.006
#: road profile: bytes per grid point (3 tracks: values + spline coefficients + FFT work)
ROAD_BYTES_PER_POINT = 160


@dataclass(frozen=True)
class Estimate:
    """A run's estimated cost (steps; bytes)."""

    steps: float
    modal_bytes: float
    road_bytes: float
    run_bytes: float      # modal + road + solver working set (independent of duration)
    npz_bytes: float      # the .npz arrays, held in memory while collected
    bag_bytes: float      # an uncompressed bag
    modal_seconds: float  # the modal analysis's wall time on a 2 GHz core (order of)
    summary: str          # what the numbers come from, for the messages


def _fmt_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} TiB"  # pragma: no cover


def _finite(x: float) -> float:
    return x if math.isfinite(x) else float("inf")


def _mesh_dofs(scn, beam=None) -> float:
    """DOFs of the modal analysis's mesh, as physics sizes it (asked, not re-derived;
    :mod:`vbi_ros.physics.mesh_size`, numpy only): the exact method's members for its first
    frequency cap, or the FE elements at that cap (the FE's real ``omega_max`` comes from a
    coarse solve); two per node plus one per crack. ``beam``: the scenario's physics beam
    if already built (else built here; a physics refusal is the user's error it always
    was, raised as such)."""
    # here: physics loads numpy, which `--help` never needs
    from vbi_ros.physics import mesh_size
    from vbi_ros.sim.build import build_beam, modal_options
    if beam is None:
        beam = build_beam(scn)
    try:
        cap = mesh_size.initial_cap(beam, scn.bridge.n_modes)
        if scn.bridge.modal_method == "fe":
            n_el = mesh_size.element_count(beam, cap, **modal_options(scn))
        else:
            n_el = mesh_size.member_count(beam, cap)
    except (ArithmeticError, ValueError):   # a cap that overflows: beyond any limit
        return float("inf")
    return _finite(2.0 * (n_el + 1) + len(beam.cracks))


def estimate(scn, beam=None) -> Estimate:
    """The cost of running ``scn`` (a validated Scenario) to its end; ``beam``: its physics
    beam (:func:`vbi_ros.sim.build.build_beam`) if the caller has it."""
    br = scn.bridge
    n = br.n_modes
    try:
        duration = float(scn.duration_s)
    except (OverflowError, ValueError, ZeroDivisionError):
        duration = float("inf")
    dt = float(scn.solver.dt)
    steps = _finite(duration / dt) if dt > 0 else float("inf")
    extra = max(0, len(br.pieces) - 1) + len(scn.cracks)
    dof = _mesh_dofs(scn, beam)
    if br.modal_method == "fe":
        modal = 4 * 8.0 * dof * dof + MODAL_BYTES_PER_MODE2 * n * n
        modal_s = 3e-9 * dof ** 3 + 1e-3 * n
    else:
        # the dense dynamic-stiffness matrix (a few copies) and the tabulated mode shapes
        modal = 4 * 8.0 * dof * dof + MODAL_BYTES_PER_MODE2 * n * n * (1 + extra / 4)
        modal_s = MODAL_SECONDS_PER_MODE2 * n * n * (1 + extra / 4) \
            + 40.0 * n * dof ** 3 / 3e9   # ~40 factorisations per mode
    wheels = sum(max(1, getattr(v, "n_axles", 1)) * (2 if v.type == "truck7dof" else 1)
                 for v in scn.vehicles)
    dofs = sum(7 if v.type == "truck7dof" else 2 for v in scn.vehicles)
    road = 0.0
    if getattr(scn.road, "type", "smooth") == "rough":
        reach = br.length + 10.0
        # unbounded or streamed: the road covers the approach, deck and run-out only
        streamed = getattr(scn, "unbounded", False) or getattr(scn, "traffic", None) is not None
        for v in scn.vehicles:
            reach = max(reach, br.length + v.approach_length + (
                2 * v.speed * (duration + 1.0) if not streamed else 2 * v.approach_length + 20))
        if getattr(scn, "traffic", None) is not None:
            reach = max(reach, br.length + 2 * scn.traffic.approach_length + 40.0)
        reach = max(reach, 1.0 / scn.road.n1)
        road = _finite(reach / 0.02 * ROAD_BYTES_PER_POINT)
    chunk = 2000
    solver = 8.0 * (n * n * 4 + chunk * (3 * n + 4 * dofs + 3 * wheels + 8))
    run = modal + road + solver
    xs = {getattr(s, "x", None) for s in scn.sensors} - {None}
    # per row of t (docs/npz.md): t, q, w/a/w'' at the sensor points, per vehicle its DOF
    # values, rates and accelerations, contact force and x per wheel, x and active; per
    # sensor sample its t, index and up to 3 measured + 3 clean channels
    row = 1 + n + 3 * len(xs) + 3 * dofs + 2 * wheels + 2 * len(scn.vehicles) \
        + sum(min(1.0, s.rate * dt) * 8 for s in scn.sensors)
    npz = steps * row * 8.0
    from vbi_ros.sim import kinds  # here: the kinds load numpy, which `--help` never needs
    bag = 0.0
    for s in scn.sensors:
        bag += steps * min(1.0, s.rate * dt) * kinds.kind(s.type).message_bytes
    bag += steps * min(1.0, scn.output.clock_rate * dt) * CLOCK_BYTES
    marker_points = br.length / 0.5 + 40 * (len(scn.vehicles) + len(scn.sensors) + len(scn.cracks))
    bag += steps * min(1.0, scn.output.marker_rate * dt) * (marker_points * 24 + 2000)
    what = (f"{duration:.4g} s at dt = {dt:g} s, {n} modes, {len(scn.cracks)} cracks, "
            f"{len(br.pieces)} pieces, {len(scn.vehicles)} vehicles")
    return Estimate(steps, modal, road, run, _finite(npz), _finite(bag), _finite(modal_s),
                    what)


def check(scn, *, npz: bool = False, bag: bool = False, lim: Limits | None = None,
          beam=None) -> Estimate:
    """:func:`estimate` of ``scn``, refused with :class:`ResourceError` (one line: the
    estimate, the limit, the flag) if over a limit. ``npz``/``bag``: the run also writes
    that output (a ``.npz`` is held in memory while collected); ``beam``: as for
    :func:`estimate`."""
    lim = lim or _limits
    est = estimate(scn, beam)
    if getattr(scn, "unbounded", False):
        # runs until stopped (the sim node): it streams, only the working set is bounded
        if not est.run_bytes <= lim.max_memory:
            raise ResourceError(f"the run needs about {_fmt_bytes(est.run_bytes)} of memory "
                                f"({est.summary}); the limit is {_fmt_bytes(lim.max_memory)} "
                                "(raise it with --max-memory)")
        return est
    if not est.steps <= lim.max_steps:
        raise ResourceError(f"the run needs about {est.steps:.3g} solver steps ({est.summary}); "
                            f"the limit is {lim.max_steps:,} (raise it with --max-steps, or "
                            "shorten solver.duration / enlarge solver.dt)")
    memory = est.run_bytes + (est.npz_bytes if npz else 0.0)
    if not memory <= lim.max_memory:
        parts = [f"modal analysis {_fmt_bytes(est.modal_bytes)}"]
        if est.road_bytes:
            parts.append(f"road profile {_fmt_bytes(est.road_bytes)}")
        if npz:
            parts.append(f".npz arrays {_fmt_bytes(est.npz_bytes)}")
        raise ResourceError(f"the run needs about {_fmt_bytes(memory)} of memory "
                            f"({', '.join(parts)}; {est.steps:.3g} steps, {est.summary}); "
                            f"the limit is "
                            f"{_fmt_bytes(lim.max_memory)} (raise it with --max-memory)")
    out = (est.bag_bytes if bag else 0.0) + (est.npz_bytes if npz else 0.0)
    if not out <= lim.max_output:
        raise ResourceError(f"the output would take about {_fmt_bytes(out)} "
                            f"({est.steps:.3g} steps, {est.summary}); the limit is {_fmt_bytes(lim.max_output)} "
                            "(raise it with --max-output)")
    return est


def check_modal(scn, lim: Limits | None = None) -> Estimate:
    """Like :func:`check` for a modal analysis alone (``vbi-ros modes``): its memory."""
    lim = lim or _limits
    est = estimate(scn)
    if not est.modal_bytes <= lim.max_memory:
        raise ResourceError(f"the modal analysis needs about {_fmt_bytes(est.modal_bytes)} of "
                            f"memory ({scn.bridge.n_modes} modes, {scn.bridge.modal_method} "
                            f"method); the limit is {_fmt_bytes(lim.max_memory)} (raise it "
                            "with --max-memory)")
    if est.modal_seconds >= 5.0:
        notify(f"modal analysis: {scn.bridge.n_modes} modes, about {est.modal_seconds:.2g} s...")
    return est


def parse_size(text: str) -> int:
    """``"4GiB"``, ``"512M"``, ``"2e9"`` -> bytes (K, M, G, T: powers of 1024).

    Raises:
        ConfigError: not a size > 0."""
    m = re.fullmatch(r"\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*([KMGT]?)(?:i?B)?\s*", str(text),
                     re.IGNORECASE)
    value = None
    if m:
        try:
            value = float(m.group(1)) * 1024 ** (" KMGT".index(m.group(2).upper() or " "))
        except ValueError:
            value = None
    if value is None or not (math.isfinite(value) and value >= 1):
        raise ConfigError(f"{text!r} is not a size (e.g. 4GiB, 512MiB, 2e9)")
    return int(value)


#: long-work notices (modal analyses of many modes, long runs): the CLI prints them on stderr
def notify(message: str) -> None:
    """Say that long work starts (the ``vbi-ros`` command shows it; silent elsewhere)."""
    if _notify is not None:
        _notify(message)


_notify = None


def set_notifier(fn) -> None:
    """``fn(message)`` for :func:`notify` (None: silent)."""
    global _notify
    _notify = fn


def stderr_notifier(message: str) -> None:
    print(f"vbi-ros: {message}", file=sys.stderr, flush=True)


__all__ = ["Limits", "Estimate", "ResourceError", "estimate", "check", "limits", "set_limits",
           "parse_size", "notify", "set_notifier"]
