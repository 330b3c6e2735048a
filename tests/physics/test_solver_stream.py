"""Issue 15 in the solver: runs that join and leave (cost follows the deck), an external
modal force, a stiffness ratio and a change of modal basis.

Independent answers:

* streaming: a fixed list run with every vehicle given at the start is the reference; the
  same runs added a window ahead of their start must give the same bits (numba; the numpy
  reference to round-off, its dense LU sees a smaller matrix);
* modal force: Newmark's average acceleration is the trapezoidal rule on (q, q'), i.e. the
  bilinear (Tustin) map ``s = (2/dt)(z - 1)/(z + 1)``; a sampled harmonic force
  ``Re(F0 e^{i W t_k})`` then has the exact discrete steady state ``q_k = Re(Q e^{i W t_k})``
  with ``Q = F0 / (s^2 + 2 zeta w s + w^2)`` at ``s = i (2/dt) tan(W dt / 2)`` and
  ``q'_k = Re(s Q e^{i W t_k})``; started on it, the solver must stay on it to round-off;
* stiffness ratio: undamped free vibration under the trapezoidal rule obeys
  ``q_{k+1} + q_{k-1} = 2 cos(w_d dt) q_k`` with ``w_d = (2/dt) arctan(w dt / 2)`` exactly
  (both eigenvalues of the step on the unit circle); with ``w = sqrt(r) w_ref`` the measured
  ``w_d`` must match that to round-off, and ``sqrt(r) w_ref`` within Newmark's period error
  ``|w_d / w - 1| <= (w dt)^2 / 12`` (``arctan x >= x - x^3 / 3``);
* basis change: a crack appearing mid-run must, once the transient has decayed, give the
  response of a run cracked from the start; the difference is a damped free vibration of
  amplitude at most twice the steady amplitude, so after ``t`` it is below
  ``2 e^{-zeta w_1 t}`` of the amplitude; a no-op change is bit-identical.
"""
import numpy as np
import pytest

from vbi_ros.physics import _kernel
from vbi_ros.physics.beam import Beam, Support, UniformPiece
from vbi_ros.physics.crack import Crack
from vbi_ros.physics.damage import CrackGrowth, DamageTimeline, transfer_state
from vbi_ros.physics.modal_basis import SimplySupportedModes
from vbi_ros.physics.roughness import RoadProfile
from vbi_ros.physics.solver import CoupledSolver, VehicleRun
from vbi_ros.physics.vehicles import MovingMass, SprungMass, Truck7DOF

needs_numba = pytest.mark.skipif(not _kernel.AVAILABLE, reason="numba not installed")
BACKENDS = ["numpy", pytest.param("numba", marks=needs_numba)]
L = 30.0


def _stream_runs(n):
    out = []
    for i in range(n):
        m = Truck7DOF() if i % 3 == 0 else SprungMass(1450.0, 6e4, 3e3, m_unsprung=170.0, k_tyre=8e5) \
            if i % 3 == 1 else MovingMass(900.0)
        out.append(VehicleRun(m, 15.0 + (i % 5), entry_time=0.9 * i + 0.4,
                              direction=1 if i % 2 == 0 else -1, approach=4.0))
    return out


@pytest.mark.parametrize("backend", BACKENDS)
def test_runs_added_ahead_give_the_fixed_list_result(backend):
    modes = SimplySupportedModes(L, 5e9, 1e4, 6)
    road = RoadProfile("C", x_min=-40, x_max=80, seed=1)
    runs = _stream_runs(12)
    kw = dict(road=road, damping=0.02, dt=1e-3, backend=backend, kinks=(12.0,))
    ref = CoupledSolver(modes, runs, **kw)
    hr = ref.advance(14000)
    st = CoupledSolver(modes, (), stream=True, **kw)
    pending = list(range(len(runs)))
    qs, rows, seen, most_live = [], {}, set(), 0
    for call in range(35):                       # 400 steps a call, runs added 1 s ahead
        t_ahead = st.t + 400 * st.dt + 1.0
        due = [i for i in pending if max(runs[i].start_time, 0.0) < t_ahead]
        ids = st.add_runs([runs[i] for i in due])
        assert ids == list(range(len(seen), len(seen) + len(due)))
        seen.update(due)
        pending = [i for i in pending if i not in due]
        h = st.advance(400)
        qs.append(h.q)
        most_live = max(most_live, len(h.run_ids))
        for rid, vh in zip(h.run_ids, h.vehicles):
            rows.setdefault(int(rid), []).append((h.t, vh))
    q = np.concatenate(qs)
    if backend == "numba":
        np.testing.assert_array_equal(q, hr.q)
    else:
        assert np.abs(q - hr.q).max() <= 1e-12 * np.abs(hr.q).max()
    for rid, parts in rows.items():
        t = np.concatenate([p[0] for p in parts])
        i = np.round(t / 1e-3).astype(int) - 1
        for f in ("y", "contact_force", "x", "active"):
            a = np.concatenate([getattr(p[1], f) for p in parts])
            b = getattr(hr.vehicles[rid], f)[i]
            act = np.concatenate([p[1].active for p in parts])
            if backend == "numba" or f in ("x", "active"):
                np.testing.assert_array_equal(a[act], b[act], err_msg=f"run {rid} {f}")
            elif a.size:
                assert np.abs(a[act] - b[act]).max() <= 1e-9 * max(np.abs(b).max(), 1.0)
    assert len(ref.impulses) == len(st.impulses) == 4
    if backend == "numba":
        assert st.impulses == ref.impulses
    else:
        np.testing.assert_allclose(np.array(st.impulses), np.array(ref.impulses), rtol=1e-9)
    # the live set stays small: at most the runs overlapping a chunk
    assert most_live <= 6 < len(runs)
    assert len(st.live_ids) <= 3


def test_cost_follows_the_deck_tables_hold_only_live_runs():
    modes = SimplySupportedModes(L, 5e9, 1e4, 6)
    runs = [VehicleRun(Truck7DOF(), 20.0, entry_time=5.0 * i, approach=2.0) for i in range(40)]
    s = CoupledSolver(modes, runs, dt=1e-3)
    sizes = []
    for _ in range(50):
        s.advance(4000)
        sizes.append(s.n_vdof)
    assert max(sizes) <= 3 * 7            # a truck crossing takes < 2.3 s: at most 2-3 trucks
    assert len(s.vehicle_states) == 40    # fixed-list view: every run


def test_add_runs_in_the_past_is_one_clear_error():
    modes = SimplySupportedModes(L, 5e9, 1e4, 3)
    s = CoupledSolver(modes, (), stream=True)
    s.advance(1000)
    with pytest.raises(ValueError, match="in the past"):
        s.add_runs([VehicleRun(SprungMass(1000.0, 4e4), 20.0, entry_time=0.5, approach=0.0)])
    with pytest.raises(ValueError, match="VehicleRun"):
        s.add_runs(["car"])


def test_retired_run_is_inactive_with_zero_contact_force():
    modes = SimplySupportedModes(L, 5e9, 1e4, 4)
    r = VehicleRun(Truck7DOF(), 20.0, entry_time=0.2, approach=2.0)
    s = CoupledSolver(modes, [r], stream=True)
    h = s.advance(int((r.end_time(L) + 0.2) / 1e-3))
    vh = h.vehicles[0]
    last = np.flatnonzero(vh.active)[-1]
    assert np.all(vh.contact_force[last + 1:] == 0) and not vh.active[last + 1:].any()
    s.advance(5000)
    assert not any(v.active for v in s.vehicle_states)
    (nid,) = s.add_runs([VehicleRun(SprungMass(1000.0, 4e4), 20.0, entry_time=s.t + 1.0,
                                    approach=0.0)])
    s.advance(5000)
    assert list(s.live_ids) == [nid]          # the retired run left when the new one joined


# ---------------------------------------------------------------- external modal force
@pytest.mark.parametrize("backend", BACKENDS)
def test_harmonic_modal_force_follows_the_exact_discrete_steady_state(backend):
    modes = SimplySupportedModes(L, 5e9, 1e4, 3)
    dt, zeta, W = 2e-3, 0.03, 2 * np.pi * 7.3
    w = modes.omega
    F0 = np.array([1.0, -0.4, 0.25])
    s_hat = 1j * (2 / dt) * np.tan(W * dt / 2)
    Q = F0 / (s_hat**2 + 2 * zeta * w * s_hat + w**2)
    force = lambda k0, k1: np.real(F0[None, :] * np.exp(1j * W * dt * np.arange(k0, k1))[:, None])
    s = CoupledSolver(modes, (), damping=zeta, dt=dt, backend=backend, q0=Q.real,
                      qd0=(s_hat * Q).real, modal_force=force)
    h = s.advance(6000)
    k = np.arange(1, 6001)
    ph = np.exp(1j * W * dt * k)[:, None]
    q_exact, qd_exact = np.real(Q * ph), np.real(s_hat * Q * ph)
    assert np.abs(h.q - q_exact).max() <= 1e-11 * np.abs(Q).max()
    assert np.abs(h.qd - qd_exact).max() <= 1e-11 * np.abs(s_hat * Q).max()
    # and the continuous steady state within the Tustin frequency warping (W dt small)
    Qc = F0 / (-W**2 + 2j * zeta * w * W + w**2)
    assert np.abs(Q - Qc).max() <= 2 * (W * dt) ** 2 / 12 * np.abs(Qc).max() * np.max(
        np.abs(W**2 / (w**2 - W**2 + 2j * zeta * w * W)))


@needs_numba
def test_modal_force_with_vehicles_agrees_between_backends():
    modes = SimplySupportedModes(L, 5e9, 1e4, 5)
    force = lambda k0, k1: 50.0 * np.sin(0.01 * np.arange(k0, k1))[:, None] * np.arange(1, 6)
    runs = lambda: [VehicleRun(Truck7DOF(), 18.0, entry_time=0.3, approach=2.0)]
    hs = [CoupledSolver(modes, runs(), damping=0.02, backend=b, modal_force=force).advance(3000)
          for b in ("numpy", "numba")]
    assert np.abs(hs[0].q - hs[1].q).max() <= 1e-12 * np.abs(hs[0].q).max()
    h0 = CoupledSolver(modes, runs(), damping=0.02, backend="numba").advance(3000)
    assert np.abs(h0.q - hs[1].q).max() > 1e-6 * np.abs(h0.q).max()   # the force does act


def test_bad_modal_force_shape_is_reported():
    modes = SimplySupportedModes(L, 5e9, 1e4, 3)
    with pytest.raises(ValueError, match="must return shape"):
        CoupledSolver(modes, (), modal_force=lambda k0, k1: np.zeros((k1 - k0, 2)))
    with pytest.raises(ValueError, match="callable"):
        CoupledSolver(modes, (), modal_force=3.0)


# ---------------------------------------------------------------- stiffness ratio
@pytest.mark.parametrize("backend", BACKENDS)
def test_stiffness_ratio_scales_the_discrete_frequency_exactly(backend):
    modes = SimplySupportedModes(L, 5e9, 1e4, 2)
    dt = 1e-3
    s = CoupledSolver(modes, (), dt=dt, backend=backend, q0=[1.0, 0.0])
    s.advance(500)
    r = 0.93
    s.set_stiffness_ratio(r)
    q = s.advance(4000).q[:, 0]
    big = np.flatnonzero(np.abs(q[1:-1]) > 0.5 * np.abs(q).max()) + 1
    c = (q[big + 1] + q[big - 1]) / (2 * q[big])
    w_meas = np.arccos(np.median(c)) / dt
    w = np.sqrt(r) * modes.omega[0]
    w_disc = (2 / dt) * np.arctan(w * dt / 2)
    assert abs(w_meas / w_disc - 1) <= 1e-9
    assert abs(w_meas / w - 1) <= (w * dt) ** 2 / 12
    assert abs(w_meas / modes.omega[0] - 1) > 0.03     # it did change (sqrt(0.93) = 0.964)
    np.testing.assert_allclose(s.omega, np.sqrt(r) * modes.omega, rtol=1e-15)


@needs_numba
def test_stiffness_ratio_one_is_bit_identical():
    modes = SimplySupportedModes(L, 5e9, 1e4, 4)
    runs = lambda: [VehicleRun(Truck7DOF(), 18.0, entry_time=0.1, approach=2.0)]
    a = CoupledSolver(modes, runs(), damping=0.02)
    b = CoupledSolver(modes, runs(), damping=0.02)
    ha = a.advance(1500)
    b.set_stiffness_ratio(1.0)
    hb = b.advance(1500)
    np.testing.assert_array_equal(ha.q, hb.q)
    with pytest.raises(ValueError, match="stiffness ratio"):
        b.set_stiffness_ratio(-1.0)


# ---------------------------------------------------------------- change of basis
def _beam(cracks=()):
    return Beam([UniformPiece.rectangular(L, 3.0e10, 2500.0, 1.0, 1.2)],
                [Support(0.0, "pinned"), Support(L, "pinned")], list(cracks))


@pytest.mark.parametrize("backend", BACKENDS)
def test_crack_appearing_mid_run_reaches_the_cracked_steady_state(backend):
    xc, depth, t_c, zeta, dt = 11.0, 0.5, 1.0, 0.05, 2e-3
    tl = DamageTimeline(_beam(), [CrackGrowth.step(xc, t_c, depth)], end_time=10.0, n_modes=6)
    m0, m1 = tl.modes(0), tl.modes(1)
    x0, P, W = 17.0, 1e5, 2 * np.pi * 2.1

    def force(modes):
        phi = modes.shape(np.array([x0]), 0)[:, 0]
        return lambda k0, k1: -P * np.sin(W * dt * np.arange(k0, k1))[:, None] * phi[None, :]

    kw = dict(damping=zeta, dt=dt, backend=backend)
    a = CoupledSolver(m0, (), modal_force=force(m0), **kw)
    a.advance(int(t_c / dt))
    q, qd = tl.transfer(0, 1, a.q, a.qd)
    a.change_basis(m1, q, qd, kinks=(xc,), modal_force=force(m1))
    b = CoupledSolver(m1, (), modal_force=force(m1), **kw)
    b.advance(int(t_c / dt))
    n_after = int(6.0 / dt)
    ha, hb = a.advance(n_after), b.advance(n_after)
    x = np.array([L / 2])
    wa, wb = ha.response(m1, x)[:, 0], hb.response(m1, x)[:, 0]
    amp = np.abs(wb[-int(2.0 / dt):]).max()
    bound = 2 * np.exp(-zeta * m1.omega[0] * 6.0)
    diff_end = np.abs(wa[-int(0.5 / dt):] - wb[-int(0.5 / dt):]).max()
    assert diff_end <= bound * amp
    # the change mattered right after it (the cracked and intact runs differ then)
    early = np.abs(wa[:int(0.2 / dt)] - wb[:int(0.2 / dt)]).max()
    assert early > 10 * diff_end


@needs_numba
def test_no_op_basis_change_is_bit_identical_with_vehicles_on_the_deck():
    beam = _beam([Crack(11.0, depth=0.3)])
    modes = beam.modes(6)
    twin = _beam([Crack(11.0, depth=0.3)])
    modes2 = twin.modes(6)
    road = RoadProfile("C", x_min=-20, x_max=60, seed=2)
    runs = lambda: [VehicleRun(Truck7DOF(), 18.0, entry_time=0.2, approach=2.0),
                    VehicleRun(MovingMass(800.0), 12.0, entry_time=0.5, direction=-1, approach=1.0)]
    kw = dict(road=road, damping=0.02, kinks=(11.0,))
    a, b = CoupledSolver(modes, runs(), **kw), CoupledSolver(modes, runs(), **kw)
    ha1 = a.advance(1200)
    hb1 = b.advance(1200)
    q, qd = transfer_state(beam, twin, None, None, b.q, b.qd)
    b.change_basis(modes2, q, qd, kinks=(11.0,))
    ha2, hb2 = a.advance(2000), b.advance(2000)
    for f in ("q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(ha1, f), getattr(hb1, f))
        np.testing.assert_array_equal(getattr(ha2, f), getattr(hb2, f))
    for va, vb in zip(ha2.vehicles, hb2.vehicles):
        np.testing.assert_array_equal(va.contact_force, vb.contact_force)
    assert a.impulses == b.impulses


def test_change_basis_rejects_another_size():
    modes = SimplySupportedModes(L, 5e9, 1e4, 3)
    s = CoupledSolver(modes, ())
    with pytest.raises(ValueError, match="3 modes"):
        s.change_basis(SimplySupportedModes(L, 5e9, 1e4, 4), np.zeros(4), np.zeros(4))
