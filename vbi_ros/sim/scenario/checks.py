"""Cross-field rules of a scenario: the problems that refuse it (each located at the field it
concerns, one line per problem) and the warnings about suspicious but legal values."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import ValidationError
from pydantic_core import InitErrorDetails, PydanticCustomError

from vbi_ros.errors import InputError
from vbi_ros.physics import beam as pb
from vbi_ros.physics import crack as pcrack
from vbi_ros.physics import damage as pd
from vbi_ros.physics import environment as pe
from vbi_ros.physics import newmark
from vbi_ros.sim import kinds
from vbi_ros.sim.scenario.bridge import TabulatedPiece
from vbi_ros.sim.scenario.environment import DailyTemperature
from vbi_ros.sim.scenario.fields import POSITION_TOL
from vbi_ros.sim.scenario.run import AfterLastVehicle
from vbi_ros.sim.scenario.sensors import BridgeSensor, VehicleSensor

if TYPE_CHECKING:
    from vbi_ros.sim.scenario.model import Scenario

# the crack rules and their bounds are physics' (vbi_ros.physics.crack); named here as well
CRACK_DEPTH_WARN_RATIO = pcrack.FIT_MAX_DEPTH_RATIO
CRACK_DEPTH_MIN_RATIO = pcrack.DEPTH_MIN_RATIO
CRACK_FLEX_MIN_RATIO = pcrack.FLEX_MIN_RATIO
#: deepest section accepted, as a fraction of the bridge length (Euler-Bernoulli theory
#: needs a slender beam; the paper's decks have 1/27 to 1/12)
MAX_DEPTH_RATIO = 0.25
#: largest ratio of the deepest to the shallowest section of a bridge (the paper's: 2.25)
MAX_HEIGHT_VARIATION = 100.0
#: largest decimation (solver rate / sensor rate): the elliptic anti-alias filter keeps its
#: unit DC gain to 1e-12 up to 1e4 and loses it (3e-7) by 1e5
MAX_DECIMATION = 10_000
#: solver rate 1/dt above which a time step is refused (1 ns; the stamps are integer ns)
MAX_SOLVER_RATE = 1e9


def _semantic(loc: tuple, msg: str, value: Any = None) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError("semantic", "{msg}", {"msg": msg}),
                            loc=loc, input=value)


def _divides(rate: float, solver_rate: float) -> int | None:
    """Decimation factor if rate divides solver_rate (to 1e-9 relative), else None."""
    q = solver_rate / rate if rate > 0 else math.inf
    if not math.isfinite(q):  # a rate of 5e-324 Hz, or a solver rate that overflowed
        return None
    k = round(q)
    return k if k >= 1 and abs(q - k) <= 1e-9 * q else None



def check(scn: Scenario) -> None:
    """Raise a ValidationError listing every cross-field problem of ``scn`` (none: return)."""
    errs: list[InitErrorDetails] = []
    built = _pieces(scn, errs)
    _bridge(scn, errs)
    if built:
        _cracks(scn, errs)
    _vehicles(scn, errs)
    rate = _rates(scn, errs)
    _sensors(scn, errs, rate)
    _monitoring(scn, errs, rate)
    if errs:
        raise ValidationError.from_exception_data("Scenario", errs)


def _pieces(scn: Scenario, errs: list[InitErrorDetails]) -> bool:
    """Build each piece's physics (its section law); a refusal becomes a problem located at
    the piece. True if every piece was built (the crack checks need their heights)."""
    ok = True
    for i, p in enumerate(scn.bridge.pieces):
        try:
            p.physics()
        except ValueError as exc:
            errs.append(_semantic(("bridge", "pieces", i), str(exc)))
            ok = False
    return ok


def _heights(piece) -> list[float]:
    """The section heights (m) of a piece at its ends and knots, from its physics section law
    (its extremes: every law is monotone or linear between knots); [] if unknown."""
    try:
        ph = piece.physics()
    except ValueError:          # refused: reported at the piece (_pieces)
        return []
    h = ph.height(np.concatenate([[0.0], ph.knots(), [ph.length]]))
    return [] if h is None else [float(v) for v in h]


def _bridge(scn: Scenario, errs: list[InitErrorDetails]) -> None:
    br = scn.bridge
    L = br.length
    tol = POSITION_TOL
    # slenderness: an Euler-Bernoulli deck is long compared with its depth, and its
    # depth varies within bounds (a 1e-11 m section would need a mesh of 1e11 elements)
    heights = []
    for i, p in enumerate(br.pieces):
        hs = _heights(p)
        heights += [(h, i) for h in hs]
        if hs and max(hs) > MAX_DEPTH_RATIO * L:
            errs.append(_semantic(("bridge", "pieces", i), f"section height {max(hs):g} m "
                                  f"is more than {MAX_DEPTH_RATIO:g} of the bridge length "
                                  f"{L:g} m: not a slender (Euler-Bernoulli) beam"))
    if heights:
        (hmin, imin), (hmax, _) = min(heights), max(heights)
        if hmin * MAX_HEIGHT_VARIATION < hmax:
            errs.append(_semantic(("bridge", "pieces", imin), f"section height {hmin:g} m "
                                  f"is less than 1/{MAX_HEIGHT_VARIATION:g} of the deepest "
                                  f"section ({hmax:g} m)"))
    # supports: the position rule is physics' (beam.check_support_position), asked with
    # POSITION_TOL; that both ends have one is the scenario's own layout rule
    xs = [s.x for s in br.supports]
    for i, s in enumerate(br.supports):
        try:
            pb.check_support_position(s.x, L, xs[:i], tol)
        except pb.SupportError as exc:
            errs.append(_semantic(("bridge", "supports", i, "x"), exc.detail, s.x))
    for end in (0.0, L):
        if not any(abs(x - end) <= tol for x in xs):
            errs.append(_semantic(("bridge", "supports"),
                                  f"no support at the end x = {end:g} m (both ends need one)"))
    if br.modal_method == "exact":
        for i, p in enumerate(br.pieces):
            if isinstance(p, TabulatedPiece):
                errs.append(_semantic(("bridge", "modal_method"), f"exact cannot handle the "
                                      f"tabulated pieces[{i}]; use fe", "exact"))
                break
    if isinstance(br.damping, list) and len(br.damping) != br.n_modes:
        errs.append(_semantic(("bridge", "damping"),
                              f"has {len(br.damping)} values, need n_modes = {br.n_modes} "
                              "(or one scalar)"))


def _section_changes(scn: Scenario) -> list[tuple[float, str]]:
    """Where the deck's section jumps (physics' rule: beam.section_changes)."""
    return pb.section_changes([p.physics() for p in scn.bridge.pieces])


def _cracks(scn: Scenario, errs: list[InitErrorDetails]) -> None:
    """The crack rules are physics' (crack.check_position, crack.check_section), asked with
    the scenario's POSITION_TOL; a refusal is located at the crack's field at fault."""
    br = scn.bridge
    L = br.length
    supports = [s.x for s in br.supports]
    changes = _section_changes(scn)
    for i, c in enumerate(scn.cracks):
        try:
            pcrack.check_position(c.x, L, supports, [o.x for o in scn.cracks[:i]], changes,
                                  tol=POSITION_TOL)
            pcrack.check_section(c.x, br.height(c.x, "left"), c.depth, c.flexibility)
        except pcrack.CrackError as exc:
            errs.append(_semantic(("cracks", i, exc.field), exc.detail, getattr(c, exc.field)))


def _vehicles(scn: Scenario, errs: list[InitErrorDetails]) -> None:
    ids = [v.id for v in scn.vehicles]
    for i, v in enumerate(scn.vehicles):
        if v.id in ids[:i]:
            errs.append(_semantic(("vehicles", i, "id"), f"duplicate vehicle id {v.id!r}", v.id))


def _rates(scn: Scenario, errs: list[InitErrorDetails]) -> float:
    """Check dt and the output rates; return the solver rate 1/dt (Hz). A dt so small that
    no rate can be checked against it raises at once with the problems found so far."""
    rate = 1.0 / scn.solver.dt
    if not math.isfinite(rate) or rate > MAX_SOLVER_RATE:
        errs.append(_semantic(("solver", "dt"), f"{scn.solver.dt:g} s is too small (the "
                              f"solver rate 1/dt must be <= {MAX_SOLVER_RATE:g} Hz)",
                              scn.solver.dt))
        raise ValidationError.from_exception_data("Scenario", errs)
    if isinstance(scn.solver.duration, AfterLastVehicle) and not scn.vehicles \
            and scn.traffic is None:
        errs.append(_semantic(("solver", "duration"),
                              "after_last_vehicle needs at least one vehicle; give seconds"))
    for key in ("clock_rate", "marker_rate"):
        r = getattr(scn.output, key)
        if _divides(r, rate) is None:
            errs.append(_semantic(("output", key), f"{r:g} Hz must divide the solver rate "
                                  f"1/dt = {rate:g} Hz", r))
    return rate


def _sensors(scn: Scenario, errs: list[InitErrorDetails], rate: float) -> None:
    L = scn.bridge.length
    tol = POSITION_TOL
    ids = [v.id for v in scn.vehicles]
    vmap = {v.id: v for v in scn.vehicles}
    sids = [s.id for s in scn.sensors]
    for i, s in enumerate(scn.sensors):
        loc = ("sensors", i)
        if s.id in sids[:i]:
            errs.append(_semantic(loc + ("id",), f"duplicate sensor id {s.id!r}", s.id))
        k = _divides(s.rate, rate)
        if k is None:
            errs.append(_semantic(loc + ("rate",), f"{s.rate:g} Hz must divide the solver "
                                  f"rate 1/dt = {rate:g} Hz (an integer decimation)", s.rate))
        elif k > MAX_DECIMATION:
            errs.append(_semantic(loc + ("rate",), f"{s.rate:g} Hz is below 1/"
                                  f"{MAX_DECIMATION:g} of the solver rate {rate:g} Hz (the "
                                  "anti-alias filter cannot be built that narrow); allowed "
                                  f">= {rate / MAX_DECIMATION:g} Hz", s.rate))
        kind = kinds.kind(s.type)
        if kind.mount == kinds.BRIDGE:
            assert isinstance(s, BridgeSensor)   # the kind's mount is its model's
            if not -tol <= s.x <= L + tol:
                errs.append(_semantic(loc + ("x",), f"{s.x:g} m is outside the bridge "
                                      f"(0 <= x <= {L:g} m)", s.x))
        else:
            assert isinstance(s, VehicleSensor)
            v = vmap.get(s.vehicle)
            if v is None:
                hint = "; traffic vehicles carry no sensors: instrument a vehicle of the " \
                    "fixed list" if scn.traffic is not None and \
                    s.vehicle in scn.traffic.template_names() else ""
                errs.append(_semantic(loc + ("vehicle",), f"no vehicle with id {s.vehicle!r} "
                                      f"(vehicles: {', '.join(ids) or 'none'}){hint}",
                                      s.vehicle))
            elif kind.check is not None:    # can this vehicle carry this kind?
                problem = kind.check(s, v)
                if problem is not None:
                    name, msg = problem
                    errs.append(_semantic(loc + (name,), msg, getattr(s, name)))


def warnings(scn: Scenario) -> list[str]:
    """Suspicious but legal values of ``scn``, one line each (see also :func:`dt_warning`)."""
    out: list[str] = []
    br = scn.bridge
    for i, c in enumerate(scn.cracks):
        if c.depth is not None:
            h = br.height(c.x)
            if pcrack.beyond_fit(c.depth, h):
                out.append(f"cracks[{i}].depth: {c.depth:g} m is {100 * c.depth / h:.0f} % of "
                           f"the section height {h:g} m (> 60 %: beyond the range the "
                           "Dimarogonas compliance fit was made for)")
    s = scn.solver
    if not newmark.unconditionally_stable(s.beta, s.gamma):
        crit = newmark.critical_omega_dt(s.beta, s.gamma)
        out.append(f"solver.beta: Newmark beta={s.beta:g}, gamma={s.gamma:g} is only "
                   f"conditionally stable (needs omega_max*dt < {crit:.4g})")
    rigid = [sp.x for sp in br.supports if sp.type != "spring"]
    for i, sn in enumerate(scn.sensors):
        if not sn.anti_alias and scn.decimation(sn) > 1:
            out.append(f"sensors[{i}].anti_alias: off while decimating {scn.decimation(sn)}:1 "
                       "(content above rate/2 aliases)")
        if kinds.kind(sn.type).zero_on_rigid_support and isinstance(sn, BridgeSensor) and any(
                abs(sn.x - x) <= POSITION_TOL for x in rigid):
            out.append(f"sensors[{i}].x: {sn.x:g} m is on a rigid support (reads zero)")
    if scn.vehicles and not isinstance(s.duration, AfterLastVehicle):
        L = br.length
        for i, v in enumerate(scn.vehicles):
            if v.deck_entry_time() >= scn.duration_s:
                out.append(f"vehicles[{i}]: reaches the deck at {v.deck_entry_time():g} s, "
                           f"after the run ends ({scn.duration_s:g} s)")
            elif v.exit_time(L) > scn.duration_s:
                out.append(f"vehicles[{i}]: still on the deck when the run ends "
                           f"({scn.duration_s:g} s; it leaves at {v.exit_time(L):.4g} s)")
    if scn.traffic is not None:
        out += scn.traffic.beside_warnings(scn.vehicles)
    return out


def _monitoring(scn: Scenario, errs: list[InitErrorDetails], rate: float) -> None:
    """The long-term monitoring sections (issue 15) against the rest of the scenario."""
    if _divides(scn.truth_rate, rate) is None:
        errs.append(_semantic(("truth_rate",), f"{scn.truth_rate:g} Hz must divide the "
                              f"solver rate 1/dt = {rate:g} Hz", scn.truth_rate))
    if isinstance(scn.solver.duration, AfterLastVehicle) and scn.traffic is not None:
        errs.append(_semantic(("solver", "duration"), "after_last_vehicle cannot end a run "
                              "with traffic (its vehicles never stop coming); give seconds "
                              "(e.g. 24h) or unbounded"))
    errs += [_semantic(loc, msg) for loc, msg in _monitoring_problems(scn)]


def _physics_ok(piece) -> bool:
    try:
        piece.physics()
    except ValueError:
        return False
    return True


def _monitoring_problems(scn) -> list[tuple[tuple, str]]:
    """Problems of the monitoring sections that need the whole scenario, as
    ``(location, message)``: a crack schedule deeper than the section, after the end of the
    run, off the deck or on a support/crack; a fleet the physics refuses; a temperature CSV
    that does not cover the run; a modulus ratio <= 0."""
    errs: list[tuple[tuple, str]] = []
    br = scn.bridge
    L = br.length
    unbounded = scn.unbounded
    if unbounded:
        end = math.inf
    elif isinstance(scn.solver.duration, AfterLastVehicle) and not scn.vehicles:
        return errs + (scn.traffic.check(scn.start_hour) if scn.traffic is not None else [])
    else:
        end = scn.duration_s
    if scn.traffic is not None:
        errs += scn.traffic.check(scn.start_hour)
    if scn.damage is not None and all(_physics_ok(p) for p in br.pieces):
        # the position and schedule rules are physics' (crack.check_position with the
        # scenario's POSITION_TOL, damage.validate_growth): a refusal names its field
        supports = [s.x for s in br.supports]
        taken = [c.x for c in scn.cracks]
        changes = _section_changes(scn)
        for i, g in enumerate(scn.damage.cracks):
            try:
                pcrack.check_position(g.x, L, supports, taken, changes, tol=POSITION_TOL)
                pd.validate_growth(g.physics(), br.height(g.x), end)
            except pcrack.CrackError as exc:
                field = "depths" if exc.field == "depth" else exc.field
                errs.append((("damage", "cracks", i, field), exc.detail))
            except InputError as exc:      # a schedule physics cannot even take
                errs.append((("damage", "cracks", i), str(exc)))
            taken.append(g.x)
    env = scn.environment
    if env is not None:
        try:
            temp = env.temperature.physics(scn.start_hour, 0)
        except ValueError as exc:
            errs.append((("environment", "temperature"), " ".join(str(exc).split())))
            temp = None
        if isinstance(temp, pe.TemperatureTable):
            if unbounded:
                errs.append((("environment", "temperature"), "a temperature CSV ends; it "
                             "cannot drive an unbounded run (give solver.duration)"))
            elif temp.times[0] > 0 or temp.times[-1] < end:
                errs.append((("environment", "temperature"), f"the CSV covers t = "
                             f"{temp.times[0]:g} to {temp.times[-1]:g} s; the run needs 0 to "
                             f"{end:g} s"))
        if isinstance(env.temperature, DailyTemperature):
            d = env.temperature
            lo = d.mean - d.daily_amplitude - d.yearly_amplitude - 6 * d.noise_std
            hi = d.mean + d.daily_amplitude + d.yearly_amplitude + 6 * d.noise_std
            for T in (lo, hi):
                if 1.0 + env.k_E_value * (T - env.T_ref) <= 0:
                    errs.append((("environment", "k_E"), f"E(T)/E_ref = 1 + k_E (T - T_ref) "
                                 f"reaches <= 0 at T = {T:g} deg C (k_E = {env.k_E_value:g} /K)"))
                    break
    if scn.ambient is not None and scn.ambient.span is not None:
        x0, x1 = scn.ambient.span
        if not 0.0 <= x0 < x1 <= L:
            errs.append((("ambient", "span"), f"must satisfy 0 <= x0 < x1 <= {L:g} m, got "
                         f"[{x0:g}, {x1:g}]"))
    return errs
