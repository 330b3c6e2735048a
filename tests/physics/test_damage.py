"""Damage timelines and the modal state transfer (physics/damage.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from vbi_ros.physics.beam import Beam
from vbi_ros.physics.crack import Crack
from vbi_ros.physics.damage import (
    CrackGrowth,
    DamageTimeline,
    modal_transfer,
    transfer_state,
    validate_growth,
)
from vbi_ros.physics.modal_basis import SimplySupportedModes
from vbi_ros.physics.presets import get_beam

L, EI, MASS, H = 20.0, 4.0e9, 4000.0, 1.0


def _beam(cracks=()):
    return Beam.simply_supported(L, EI, MASS, height=H, cracks=cracks)


def test_linear_growth_depth_rule_closed_form():
    g = CrackGrowth.linear(8.0, 100.0, 600.0, 0.5)
    tl = DamageTimeline(_beam(), [g], end_time=1000.0, depth_step=0.05, n_modes=3)
    # levels 0.05 k reached at t = 100 + 50 k, k = 1..10 (the last is the end knot)
    np.testing.assert_allclose(tl.change_times, 100.0 + 50.0 * np.arange(1, 11), rtol=1e-15)
    depths = [s.cracks[0].depth for s in tl.states[1:]]
    np.testing.assert_allclose(depths, 0.05 * np.arange(1, 11), rtol=1e-14)
    assert tl.states[0].cracks == () and tl.states[-1].t_end == 1000.0
    assert tl.state_index(0.0) == 0 and tl.state_index(150.0) == 1
    assert tl.state_index(149.999) == 0 and tl.state_index(1000.0) == 10
    # the modelled depth lags the schedule by less than one increment, and equals it at knots
    t = np.random.default_rng(0).uniform(0, 1000, 500)
    model = np.array([tl.states[k].cracks[0].depth if tl.states[k].cracks else 0.0
                      for k in tl.state_index(t)])
    lag = g.depth(t) - model
    assert lag.min() >= 0 and lag.max() < 0.05 + 1e-15
    # default step: 2 % of the section height -> 25 states of growth
    assert len(DamageTimeline(_beam(), [g], 1000.0, n_modes=2)) == 26


def test_time_rule_step_cracks_and_merging():
    grow = CrackGrowth(8.0, (0.0, 100.0, 300.0), (0.1, 0.3, 0.3))   # flat after 100 s
    step = CrackGrowth.step(14.0, 250.0, 0.4)
    tl = DamageTimeline(_beam(), [grow, step], end_time=400.0, rule="time", time_step=40.0,
                        n_modes=2)
    # crack 1 exists from t = 0 (state 0), grows at 40, 80, 100 s; crack 2 appears at 250 s
    np.testing.assert_allclose(tl.change_times, [40.0, 80.0, 100.0, 250.0])
    d = [[(c.x, round(c.depth, 12)) for c in s.cracks] for s in tl.states]
    assert d == [[(8.0, 0.1)], [(8.0, 0.18)], [(8.0, 0.26)], [(8.0, 0.3)],
                 [(8.0, 0.3), (14.0, 0.4)]]
    js = tl.describe()
    assert js[-1]["cracks"][1]["x"] == 14.0 and js[-1]["t_start"] == 250.0
    assert js[-1]["cracks"][1]["flexibility"] > 0


@pytest.mark.parametrize("g, match", [
    (CrackGrowth(8.0, (10.0, 5.0), (0.1, 0.2)), "increase strictly"),
    (CrackGrowth(8.0, (10.0, 10.0), (0.1, 0.2)), "increase strictly"),
    (CrackGrowth.step(8.0, 50.0, 1.2), "1.2 m must be < the section height 1 m"),
    (CrackGrowth.linear(8.0, 10.0, 2000.0, 0.5), "after the end of the run"),
    (CrackGrowth(8.0, (10.0, 20.0), (0.3, 0.2)), "does not heal"),
    (CrackGrowth.step(8.0, -1.0, 0.2), ">= 0 s"),
    (CrackGrowth.step(8.0, 5.0, 0.0), "never gives"),
    (CrackGrowth(8.0, (1.0, float("nan")), (0.1, 0.2)), "finite"),
])
def test_validation_is_one_line(g, match):
    with pytest.raises(ValueError, match=match) as e:
        validate_growth(g, H, 1000.0)
    assert "\n" not in str(e.value)
    with pytest.raises(ValueError, match=match):
        DamageTimeline(_beam(), [g], 1000.0, n_modes=2)


def test_timeline_rejects_bad_positions_and_rules():
    with pytest.raises(ValueError, match="on the support at x = 20 m"):
        DamageTimeline(get_beam("paper-ex2-intact"), [CrackGrowth.step(20.0, 1.0, 0.2)], 10.0,
                       n_modes=2)
    with pytest.raises(ValueError, match="not inside the bridge"):
        DamageTimeline(_beam(), [CrackGrowth.step(25.0, 1.0, 0.2)], 10.0, n_modes=2)
    with pytest.raises(ValueError, match="time_step"):
        DamageTimeline(_beam(), [CrackGrowth.step(5.0, 1.0, 0.2)], 10.0, rule="time")
    with pytest.raises(ValueError, match="outside"):
        DamageTimeline(_beam(), [CrackGrowth.step(5.0, 1.0, 0.2)], 10.0).state_index(11.0)


def test_no_real_change_is_the_identity_bit_for_bit():
    q = np.random.default_rng(1).standard_normal(6) * 1e-3
    qd = np.random.default_rng(2).standard_normal(6) * 1e-2
    a = _beam([Crack(7.0, depth=0.3)])
    b = _beam([Crack(7.0, depth=0.3)])          # another object, same bridge
    qn, qdn = transfer_state(a, b, a.modes(6), b.modes(6), q, qd)
    assert np.array_equal(qn, q) and np.array_equal(qdn, qd) and qn is not q
    tl = DamageTimeline(_beam(), [CrackGrowth.step(7.0, 1.0, 0.3)], 10.0, n_modes=6)
    qn, qdn = tl.transfer(1, 1, q, qd)
    assert np.array_equal(qn, q) and np.array_equal(qdn, qd)
    # the quadrature itself gives the identity to round-off for identical bases
    T = modal_transfer(a.modes(6), a.modes(6), a, breaks=[7.0])
    np.testing.assert_allclose(T, np.eye(6), atol=1e-11)


def test_transfer_across_engines_and_bessel():
    ss = SimplySupportedModes(L, EI, MASS, 6)
    intact = _beam()
    T = modal_transfer(ss, intact.modes(6), intact)
    np.testing.assert_allclose(np.abs(T), np.eye(6), atol=1e-10)   # same shapes up to sign
    cracked = _beam([Crack(7.0, depth=0.5), Crack(13.0, depth=0.3)])
    sv = np.linalg.svd(modal_transfer(intact.modes(6), cracked.modes(6), cracked,
                                      breaks=[7.0, 13.0]), compute_uv=False)
    assert sv.max() <= 1 + 1e-12 and sv.min() > 0.9
    # an intact field (modes 1-3) in growing cracked bases: the mass-norm error falls
    q = np.array([1.0, -0.4, 0.2])
    x = np.linspace(0, L, 4001)
    w_old = intact.modes(3).shape(x).T @ q
    errs = []
    for n in (3, 6, 12, 24):
        new = cracked.modes(n)
        qn = modal_transfer(intact.modes(3), new, cracked, breaks=[7.0, 13.0]) @ q
        assert qn @ qn <= q @ q * (1 + 1e-12)                     # energy can only fall
        w_new = new.shape(x).T @ qn
        errs.append(math.sqrt(MASS * np.trapezoid((w_new - w_old) ** 2, x) / (q @ q)))
    assert all(b < a for a, b in zip(errs, errs[1:])), errs
    assert errs[-1] < 0.1 * errs[0], errs


def _run(segments, force, x_out, dt, zeta):
    """Exact zero-order-hold modal integration through basis changes.

    segments: list of (t_end, beam); force(t) -> (position, value N, downward +)."""
    out, t, state = [], 0.0, None
    prev = None
    for t_end, beam in segments:
        modes = beam.modes(8)
        n = modes.n_modes
        if state is None:
            q, qd = np.zeros(n), np.zeros(n)
        else:
            q, qd = transfer_state(prev[0], beam, prev[1], modes, *state)
        Ads, Bds = [], []
        for w in modes.omega:
            A = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
            E = expm(np.block([[A, np.array([[0.0], [1.0]])], [np.zeros((1, 3))]]) * dt)
            Ads.append(E[:2, :2])
            Bds.append(E[:2, 2])
        Ad, Bd = np.array(Ads), np.array(Bds)
        s = np.stack([q, qd], axis=1)
        phi_out = modes.shape(np.array([x_out]))[:, 0]
        steps = int(round((t_end - t) / dt))
        for _ in range(steps):
            xp, P = force(t)
            F = -P * modes.shape(np.array([xp]))[:, 0]
            s = np.einsum("nij,nj->ni", Ad, s) + Bd * F[:, None]
            t += dt
            out.append(phi_out @ s[:, 0])
        state, prev = (s[:, 0], s[:, 1]), (beam, modes)
    return np.array(out)


def test_crack_appearing_mid_run_reaches_the_cracked_steady_state():
    zeta, dt = 0.05, 2e-3
    cracked = _beam([Crack(7.0, depth=0.5)])
    w1 = cracked.modes(1).omega[0]
    Om = 0.8 * w1

    def force(t):
        return 0.37 * L, 1e4 * math.sin(Om * t)

    T_end, t_c = 8.0, 1.0
    a = _run([(t_c, _beam()), (T_end, cracked)], force, 0.5 * L, dt, zeta)
    b = _run([(T_end, cracked)], force, 0.5 * L, dt, zeta)
    n_last = int(1.0 / dt)
    amp = np.abs(b[-n_last:]).max()
    diff = np.abs(a[-n_last:] - b[-n_last:]).max()
    # the transient of the switch decays at least like exp(-zeta w1 t): 6 s after it
    assert diff < 2 * math.exp(-zeta * w1 * (T_end - 1.0 - t_c)) * amp, (diff, amp)
    assert np.abs(a[:int(t_c / dt)] - b[:int(t_c / dt)]).max() > 0.01 * amp   # they did differ
