"""Turn a validated :class:`~vbi_ros.sim.scenario.Scenario` into physics objects.

One function per part (beam, vehicles, road, solver), so each mapping is read and tested on
its own. Scenario field names are the user's vocabulary; the physics constructors keep theirs:
a piece and a vehicle say which physics object they describe (``physics()``,
``physics_model()``, the field -> keyword table ``PHYSICS_NAMES``), the rest is mapped here.
"""
from __future__ import annotations

from typing import Any

from vbi_ros.physics import beam as pb
from vbi_ros.physics import vehicles as pv
from vbi_ros.physics.crack import Crack as PhysCrack
from vbi_ros.physics.roughness import RoadProfile
from vbi_ros.physics.solver import CoupledSolver, VehicleRun
from vbi_ros.sim import scenario as sc

__all__ = ["build_piece", "build_beam", "modal_options", "build_vehicle_model", "build_runs",
           "path_extent", "build_road", "build_solver"]


def build_piece(p) -> pb.Piece:
    """One scenario piece -> a physics piece (the piece describes which: ``p.physics()``)."""
    if isinstance(p, sc.bridge._Piece):
        return p.physics()
    raise TypeError(f"unknown piece {type(p).__name__}")


def build_beam(scn: sc.Scenario, intact: bool = False) -> pb.Beam:
    """The deck of ``scn`` (without its cracks if ``intact``)."""
    br = scn.bridge
    supports = [s.physics() for s in br.supports]
    cracks = [] if intact else [PhysCrack(c.x, depth=c.depth, flexibility=c.flexibility)
                                for c in scn.cracks]
    return pb.Beam([build_piece(p) for p in br.pieces], supports, cracks,
                   crack_variant=scn.crack_variant, name=scn.name)


def modal_options(scn: sc.Scenario) -> dict:
    """Keyword options for :meth:`Beam.modes` from the scenario's modal settings."""
    br = scn.bridge
    if br.modal_method == "fe":
        return {"elements_per_piece": br.fe.elements_per_piece,
                "max_element_length": br.fe.max_element_length}
    return {}


def build_vehicle_model(v) -> pv.VehicleModel:
    """One scenario vehicle -> its physics model (the vehicle describes which:
    ``v.physics_model()``, with the physics keywords of ``v.PHYSICS_NAMES``)."""
    if isinstance(v, sc.vehicles._VehicleBase):
        return v.physics_model()
    raise TypeError(f"unknown vehicle {type(v).__name__}")


def build_runs(scn: sc.Scenario) -> list[VehicleRun]:
    """Vehicle crossings. The scenario's ``entry_time`` is when a vehicle appears
    ``approach_length`` before the deck; the solver's is when its leading wheel reaches it."""
    return [VehicleRun(build_vehicle_model(v), speed=v.speed, entry_time=v.deck_entry_time(),
                       direction=v.direction, approach=v.approach_length)
            for v in scn.vehicles]


#: the road of a fixed vehicle list keeps the extent it always had (up to the parked
#: vehicles' positions at the end of the run) while that is at most this long (m): the
#: profile's grid, hence its random field, depends on the extent, so this keeps the road
#: (and the bags) of every existing scenario up to ~90 s of the default bit for bit; longer
#: runs use the physical extent (:func:`physical_extent`), whose size does not grow with
#: the duration. 0 would use the physical extent always (and change every seeded road).
LEGACY_ROAD_SPAN_MAX = 2000.0


def _legacy_extent(scn: sc.Scenario, runs: list[VehicleRun]) -> tuple[float, float]:
    L = scn.bridge.length
    lo, hi = 0.0, L
    t_end = scn.duration_s + 1.0 + 4096 * scn.solver.dt
    for r in runs:
        dx = r.model.wheel_dx
        xs = [float(r.x_ref(t, L)) for t in (max(r.start_time, 0.0), t_end)]
        lo = min(lo, min(xs) + float(dx.min()))
        hi = max(hi, max(xs) + float(dx.max()))
    return lo, hi


def physical_extent(length: float, runs: list[VehicleRun]) -> tuple[float, float]:
    """[x_min, x_max] (m) the wheels of ``runs`` cover while active (approach, deck and
    run-out; the solver looks the road up only there), without margin; [0, length] at least."""
    lo, hi = 0.0, float(length)
    for r in runs:
        dx = r.model.wheel_dx
        xs = [float(r.x_ref(t, length)) for t in (max(r.start_time, 0.0), r.end_time(length))]
        lo = min(lo, min(xs) + float(dx.min()))
        hi = max(hi, max(xs) + float(dx.max()))
    return lo, hi


def stream_path_extent(length: float, approach: float, runout: float, vehicle_length: float,
                       margin: float = 5.0) -> tuple[float, float]:
    """[x_min, x_max] (m) of the road for an unbounded stream of vehicles in both directions
    that start ``approach`` m before the deck, stop ``runout`` m past it and are at most
    ``vehicle_length`` m from first to last axle: ``-(max(approach, runout) + vehicle_length)``
    to ``length + max(approach, runout) + vehicle_length``, plus ``margin``. It does not
    depend on the duration, so neither do the road (seeded) nor its memory."""
    for name, v in (("approach", approach), ("runout", runout), ("vehicle_length", vehicle_length),
                    ("margin", margin)):
        if not (v >= 0 and v < float("inf")):
            raise ValueError(f"{name} must be finite and >= 0 m, got {v!r}")
    reach = max(float(approach), float(runout)) + float(vehicle_length)
    return -reach - margin, float(length) + reach + margin


def path_extent(scn: sc.Scenario, runs: list[VehicleRun], margin: float = 5.0) -> tuple[float, float]:
    """[x_min, x_max] (m) of the road of a fixed vehicle list, plus ``margin``: every wheel
    while its vehicle is active (approach, deck, run-out). While the historical extent (which
    also covered where vehicles stand parked after leaving, up to the end of the run plus
    the solver's look-ahead) is at most :data:`LEGACY_ROAD_SPAN_MAX`, that one, so the
    seeded road of existing scenarios keeps its bits; otherwise the physical extent, so a
    long run's road does not grow with its duration."""
    lo, hi = _legacy_extent(scn, runs)
    if hi - lo > LEGACY_ROAD_SPAN_MAX:
        lo, hi = physical_extent(scn.bridge.length, runs)
    return lo - margin, hi + margin


def build_road(scn: sc.Scenario, runs: list[VehicleRun], seed: int | None = None,
               extent: tuple[float, float] | None = None):
    """Road profile over the whole vehicle path (or ``extent`` = [x_min, x_max] m), or None
    for a smooth road."""
    road = scn.road
    if isinstance(road, sc.SmoothRoad):
        return None
    x_min, x_max = path_extent(scn, runs) if extent is None else extent
    seed = scn.road_seed() if seed is None else seed
    common: dict[str, Any] = dict(x_min=x_min, x_max=x_max, convention=road.convention, n1=road.n1,
                  n2=road.n2, seed=seed, correlation=road.correlation)
    if road.class_ is not None:
        cls = road.iso_letter if road.convention == "iso8608" else road.class_
        return RoadProfile(cls, level=road.class_value, **common)
    phi, n0 = road.phi_and_n0()
    return RoadProfile(phi0=phi, n0=n0, **common)


def build_solver(scn: sc.Scenario, modes, runs, road, **options) -> CoupledSolver:
    """The coupled solver; ``options`` (e.g. ``kinks``, ``stream``, ``modal_force``) go to
    :class:`CoupledSolver` (default kinks: the scenario's cracks)."""
    s = scn.solver
    options.setdefault("kinks", [c.x for c in scn.cracks])
    return CoupledSolver(modes, runs, road, damping=scn.bridge.damping_ratios(), dt=s.dt,
                         beta=s.beta, gamma=s.gamma, **options)
