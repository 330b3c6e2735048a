"""The sensor kinds: one registry of what each scenario sensor ``type`` is.

A :class:`SensorKind` says what a kind measures, where it is mounted (on the ``bridge`` at x,
or on a ``vehicle``), its channels, unit and label, its limits on the vehicle carrying it,
and how it samples a running simulation (:attr:`SensorKind.sample`: the clean measurand at
the solver rate and the signal chains that make it a measurement). Every other module asks
this registry (``kind(scenario_type)``, :func:`of_mount`) instead of matching type strings;
the bags layer adds one binding per kind (:mod:`vbi_ros.bags.bindings`: contract topic,
message fields, covariance), the way rosbags maps storage plugins.

Adding a sensor kind (docs/DESIGN.md, "Adding a sensor kind"): one scenario model
(:mod:`vbi_ros.sim.scenario`, in the ``Sensor`` union), one kind here, one binding, one
contract entry; ``tests/sim/test_kinds.py`` fails while one of the four is missing.

Measurands (clean, at the solver rate; w positive up, REP 103): see each kind's
``measures``. Units SI, temperatures in deg C (as ``sensor_msgs/Temperature``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

if TYPE_CHECKING:   # imported where a chain is built: the signal module loads numba, which
    from vbi_ros.sim.sensors import SignalChain  # `--help` and the budget never need


def _signal_chain(*args, **kwargs) -> SignalChain:
    from vbi_ros.sim.sensors import SignalChain
    return SignalChain(*args, **kwargs)


BRIDGE = "bridge"
VEHICLE = "vehicle"

#: odometry channels, in this order (m, m, m, rad, rad, rad, m/s, m/s, rad/s, rad/s)
ODOM_CHANNELS = ("x", "y", "z", "roll", "pitch", "yaw", "speed", "z_rate", "roll_rate",
                 "pitch_rate")


def dot_rows(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a @ v`` for (k, n) rows, summed in a fixed order so that every row's result is the
    same bit for bit whatever k is (BLAS picks different kernels for k = 1 and k > 1, which
    would make the output depend on how a run is chunked)."""
    out = np.zeros(a.shape[0])
    for i in np.flatnonzero(v):
        out += a[:, i] * v[i]
    return out


@dataclass(frozen=True)
class Site:
    """What a sensor of a run is attached to, as its kind's sampler needs it.

    ``sim``: the :class:`~vbi_ros.sim.simulation.Simulation` (its ``modes``, ``beam``,
    ``structure_temperature``); ``solver_rate`` Hz; ``seed``: the sensor's noise
    ``SeedSequence``; ``static``: ``(residual table, column)`` of the sensor's static
    correction, or None; ``vehicle``: ``(index, physics model, scenario vehicle)`` of a
    vehicle sensor's carrier, else None.
    """

    sim: Any
    solver_rate: float
    seed: np.random.SeedSequence
    static: tuple | None = None
    vehicle: tuple | None = None

    @property
    def carrier(self) -> tuple:
        """``vehicle``, for a vehicle sensor (whose site always has one)."""
        assert self.vehicle is not None, "a vehicle sensor's site names its vehicle"
        return self.vehicle


@dataclass(frozen=True)
class Sampling:
    """How one sensor samples the simulation: ``evaluate(rows) -> (k, dims)`` clean values
    for solver rows (``t``, ``q``, ``qd``, ``qdd``, ``vehicles``, ``dot``, ``correction``),
    the ``channels`` naming the columns, and the signal ``chains`` (their dims sum to
    dims, in column order)."""

    evaluate: Callable
    channels: tuple[str, ...]
    chains: tuple[SignalChain, ...]


@dataclass(frozen=True)
class SensorKind:
    """One scenario sensor type.

    Attributes:
        type: the scenario's ``type`` string.
        mount: ``"bridge"`` (the model has ``x``, ``y``) or ``"vehicle"`` (``vehicle``).
        measures: what the clean value is, with sign convention and unit.
        label: short label of the first channel (plots, titles).
        unit: unit of the first channel (SI; deg C for temperature).
        channels: channel names, or None: one per wheel of the carrying vehicle.
        sample: ``sample(site, spec) -> Sampling``.
        response: a structural response (vibration) signal: spectra are plotted for it.
        static_response: ``"deflection"`` / ``"curvature"``: the static correction adds
            that response (solver.static_correction), else None.
        color: ``#rrggbb`` of a bridge kind in the 3-D view (Okabe-Ito), else "".
        message_bytes: bytes per message in a bag (CDR payload + MCAP record and index),
            for the output-size estimate (``sim/budget.py``).
        check: ``check(spec, vehicle) -> (field, message) | None``: can this vehicle
            (scenario model) carry the sensor? (vehicle kinds).
        zero_on_rigid_support: reads exactly zero on a pinned or fixed support (a scenario
            warning).
    """

    type: str
    mount: str
    measures: str
    label: str
    unit: str
    channels: tuple[str, ...] | None
    sample: Callable[[Site, Any], Sampling]
    response: bool = True
    static_response: str | None = None
    color: str = ""
    message_bytes: int = 400
    check: Callable[[Any, Any], tuple[str, str] | None] | None = None
    zero_on_rigid_support: bool = False


# ---------------------------------------------------------------------------------------------
# signal chains


def _noise(spec) -> dict:
    if spec.noise is None:
        return {}
    if spec.noise.density is not None:
        return {"noise_density": spec.noise.density}
    return {"noise_rms": spec.noise.rms or 0.0}


def _adc(spec) -> dict:
    return {} if spec.adc is None else {"adc_range": (spec.adc.min, spec.adc.max),
                                        "adc_bits": spec.adc.bits}


def _chain(site: Site, spec, dims: int = 1) -> SignalChain:
    """The usual chain: anti-alias filter (unless off), bias, noise, ADC on every channel."""
    return _signal_chain(site.solver_rate, spec.rate, dims, bias=spec.bias,
                       antialias=spec.anti_alias, seed=site.seed, **_noise(spec), **_adc(spec))


# ---------------------------------------------------------------------------------------------
# samplers


def _modal(site: Site, spec, deriv: int) -> np.ndarray:
    """The modes' value (0) or curvature (2) at the sensor's x, (n_modes,)."""
    return site.sim.modes.shape(np.array([float(spec.x)]), deriv)[:, 0]


def _with_static(site: Site, coef: np.ndarray) -> Callable:
    if site.static is None:
        return lambda rows: rows.dot("q", coef)[:, None]
    tab, col = site.static
    return lambda rows: (rows.dot("q", coef) + rows.correction(tab)[:, col])[:, None]


def _sample_accelerometer(site: Site, spec) -> Sampling:
    phi = _modal(site, spec, 0)
    return Sampling(lambda rows: rows.dot("qdd", phi)[:, None], ("value",),
                    (_chain(site, spec),))


def _sample_strain(site: Site, spec) -> Sampling:
    c = float(np.asarray(site.sim.beam.c_bottom(np.array([float(spec.x)]))).reshape(-1)[0])
    return Sampling(_with_static(site, _modal(site, spec, 2) * c), ("value",),
                    (_chain(site, spec),))


def _sample_displacement(site: Site, spec) -> Sampling:
    return Sampling(_with_static(site, _modal(site, spec, 0)), ("value",),
                    (_chain(site, spec),))


def _sample_temperature(site: Site, spec) -> Sampling:
    temperature = site.sim.structure_temperature
    return Sampling(lambda rows: np.asarray(temperature(rows.t), float).reshape(-1, 1),
                    ("value",), (_chain(site, spec),))


def _dof(model, *names) -> int | None:
    for n in names:
        if n in model.dof_names:
            return model.dof_names.index(n)
    return None


def _sample_body(site: Site, spec) -> Sampling:
    iv, model, _ = site.carrier
    ib, ip, ir = (_dof(model, n) for n in ("body_bounce", "body_pitch", "body_roll"))
    a = np.zeros(model.ndof)
    a[ib] = 1.0
    if ip is not None:
        a[ip] = -float(spec.dx)
    if ir is not None:
        a[ir] = float(spec.dy)
    rates = np.zeros((model.ndof, 2))
    if ir is not None:
        rates[ir, 0] = 1.0
    if ip is not None:
        rates[ip, 1] = 1.0

    def evaluate(rows):
        vh = rows.vehicles[iv]
        return np.column_stack([dot_rows(vh.ydd, a), dot_rows(vh.yd, rates[:, 0]),
                                dot_rows(vh.yd, rates[:, 1])])

    # noise, bias and ADC on a_z only; the rates go through the anti-alias filter alone
    return Sampling(evaluate, ("a_z", "roll_rate", "pitch_rate"),
                    (_chain(site, spec),
                     _signal_chain(site.solver_rate, spec.rate, 2, antialias=spec.anti_alias,
                                 seed=site.seed)))


def _sample_axle(site: Site, spec) -> Sampling:
    iv, model, vspec = site.carrier
    names = {0: ("front_axle_bounce", "axle_bounce"), 1: ("rear_axle_bounce",)}[spec.axle]
    i = _dof(model, *names)
    if i is None:
        raise ValueError(f"vehicle {vspec.id} has no axle {spec.axle} DOF")
    return Sampling(lambda rows: rows.vehicles[iv].ydd[:, i:i + 1], ("a_z",),
                    (_chain(site, spec),))


def _sample_contact(site: Site, spec) -> Sampling:
    iv, model, _ = site.carrier
    wheels = tuple(w.name for w in model.wheels)
    return Sampling(lambda rows: rows.vehicles[iv].contact_force, wheels,
                    (_chain(site, spec, len(wheels)),))


def _sample_odometry(site: Site, spec) -> Sampling:
    iv, model, vspec = site.carrier
    ib = _dof(model, "body_bounce")
    ip, ir = _dof(model, "body_pitch"), _dof(model, "body_roll")
    z0 = model.static_state(None)[ib] if ib is not None else 0.0
    yaw = 0.0 if vspec.direction == 1 else math.pi
    lane, speed = float(vspec.lane_offset), float(vspec.speed)

    def evaluate(rows):
        vh = rows.vehicles[iv]
        out = np.zeros((len(rows.t), len(ODOM_CHANNELS)))
        out[:, 0] = vh.x
        out[:, 1] = lane
        out[:, 5] = yaw
        out[:, 6] = np.where(vh.active, speed, 0.0)
        if ib is not None:
            out[:, 2] = vh.y[:, ib] - z0
            out[:, 7] = vh.yd[:, ib]
        if ir is not None:
            out[:, 3], out[:, 8] = vh.y[:, ir], vh.yd[:, ir]
        if ip is not None:
            out[:, 4], out[:, 9] = vh.y[:, ip], vh.yd[:, ip]
        return out

    # a state, not a vibration signal: no anti-alias filter; noise and bias on x, y, z only
    rms = 0.0 if spec.noise is None else float(spec.noise.rms_at(spec.rate))
    n = len(ODOM_CHANNELS)
    return Sampling(evaluate, ODOM_CHANNELS,
                    (_signal_chain(site.solver_rate, spec.rate, n, noise_rms=[rms] * 3 + [0.0] * 7,
                                 bias=[spec.bias] * 3 + [0.0] * 7, antialias=False,
                                 seed=site.seed),))


# ---------------------------------------------------------------------------------------------
# vehicle checks


def _needs_body(spec, vehicle) -> tuple[str, str] | None:
    if vehicle.has_body:
        return None
    return "vehicle", (f"vehicle {vehicle.id!r} ({vehicle.type}) has no body; "
                       f"{spec.type} needs sdof or truck7dof")


def _needs_axle(spec, vehicle) -> tuple[str, str] | None:
    if spec.axle < vehicle.n_axles:
        return None
    return "axle", (f"vehicle {vehicle.id!r} ({vehicle.type}) has {vehicle.n_axles} axle(s); "
                    f"axle must be < {vehicle.n_axles}")


# ---------------------------------------------------------------------------------------------
# the registry

#: scenario sensor type -> kind, in the scenario schema's order
KINDS: dict[str, SensorKind] = {}


def register(k: SensorKind) -> SensorKind:
    """Add a kind to :data:`KINDS` (its type must be new)."""
    if k.type in KINDS:
        raise ValueError(f"sensor kind {k.type!r} is registered already")
    if k.mount not in (BRIDGE, VEHICLE):
        raise ValueError(f"sensor kind {k.type!r}: mount {k.mount!r} is not bridge or vehicle")
    KINDS[k.type] = k
    return k


register(SensorKind(
    "accelerometer", BRIDGE, "vertical deck acceleration w_tt(x), m/s^2 (z up, gravity "
    "excluded; modal)", "deck acceleration", "m/s^2", ("value",), _sample_accelerometer,
    color="#56B4E9", message_bytes=380, zero_on_rigid_support=True))
register(SensorKind(
    "strain_gauge", BRIDGE, "bottom-fibre strain +c_bottom(x) w_xx(x), m/m (tension +: with "
    "w up, sagging has w_xx > 0 and stretches the bottom fibre)", "bottom-fibre strain", "m/m",
    ("value",), _sample_strain, static_response="curvature", color="#009E73",
    message_bytes=110))
register(SensorKind(
    "displacement", BRIDGE, "deck deflection w(x), m (up +)", "deflection", "m", ("value",),
    _sample_displacement, static_response="deflection", color="#CC79A7", message_bytes=110,
    zero_on_rigid_support=True))
register(SensorKind(
    "temperature", BRIDGE, "structure temperature at x, deg C (Simulation."
    "structure_temperature)", "structure temperature", "degC", ("value",),
    _sample_temperature, response=False, color="#F0E442", message_bytes=110))
register(SensorKind(
    "body_accelerometer", VEHICLE, "[a_z, roll rate, pitch rate] at body point (dx ahead, dy "
    "left): a_z = y_t'' - dx theta'' + dy phi'' (m/s^2; pitch + nose down, roll + left up); "
    "noise, bias, ADC on a_z only", "body acceleration", "m/s^2",
    ("a_z", "roll_rate", "pitch_rate"), _sample_body, message_bytes=380, check=_needs_body))
register(SensorKind(
    "axle_accelerometer", VEHICLE, "axle bounce acceleration, m/s^2 (up +)", "axle "
    "acceleration", "m/s^2", ("a_z",), _sample_axle, message_bytes=380, check=_needs_axle))
register(SensorKind(
    "contact_force", VEHICLE, "every wheel's tyre force, N (compression +), one channel per "
    "wheel", "contact force", "N", None, _sample_contact, message_bytes=140))
register(SensorKind(
    "odometry", VEHICLE, "vehicle state, no anti-alias filter: [x, y_lane, z, roll, pitch, "
    "yaw, speed, z_rate, roll_rate, pitch_rate] (z from static equilibrium on a flat road); "
    "noise and bias on x, y, z only", "odometry", "m", ODOM_CHANNELS, _sample_odometry,
    response=False, message_bytes=790))


def kind(sensor_type: str) -> SensorKind:
    """The kind of a scenario sensor type; ValueError naming the known ones."""
    try:
        return KINDS[sensor_type]
    except KeyError:
        raise ValueError(f"unknown sensor type {sensor_type!r}; known: "
                         f"{', '.join(KINDS)}") from None


def of_mount(mount: str) -> tuple[SensorKind, ...]:
    """The kinds mounted on the ``bridge`` or on a ``vehicle``, in registry order."""
    return tuple(k for k in KINDS.values() if k.mount == mount)


def is_bridge(sensor_type: str) -> bool:
    """Whether sensors of this (known) type are mounted on the bridge at x."""
    return kind(sensor_type).mount == BRIDGE


__all__ = ["SensorKind", "Site", "Sampling", "KINDS", "BRIDGE", "VEHICLE", "ODOM_CHANNELS",
           "kind", "of_mount", "is_bridge", "register", "dot_rows"]
