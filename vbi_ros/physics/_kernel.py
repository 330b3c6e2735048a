"""Compiled hot loop of :class:`vbi_ros.physics.solver.CoupledSolver` (numba, optional).

Same equations as the pure-numpy reference (``CoupledSolver._solve_acc``), solved with the
structure of the effective matrix instead of a dense LU of the whole system:

* vehicles couple only through the deck, so each active vehicle's block
  ``A_v = M_v + cc C_v + ck K_v + sum_j s_j L_j L_j^T`` (constant while it is active) is
  inverted once; its DOFs are eliminated per step (cost linear in the vehicles);
* wheels of one vehicle at the same longitudinal offset (the left and right wheels of an
  axle) are one *contact point* for the deck: they share the mode values, so the modal work
  scales with the points (2 for a two-axle truck, not 4 wheels);
* the modal block is ``D + Phi X^T``: the constant diagonal ``D = 1 + cc 2 zeta omega +
  ck omega^2`` plus one rank-1 term per point on the deck (``Phi`` = mode values at the m
  points, ``X`` rows combine value/slope/curvature and the eliminated vehicles). With
  ``m <= n_modes`` it is solved by the Woodbury identity written in point quantities
  (``phi_a . D^-1 phi_b`` etc.: an m x m system), otherwise the n x n matrix is formed
  (``O(n^2 m)``: still linear in the vehicles) and factorised;
* mode slopes are evaluated and used only when some wheel has a tyre damper or a rigid
  (moving) mass, curvatures only with a rigid mass: otherwise they enter with zero
  coefficients (the paper's trucks: values only).

Units and sign conventions are those of :mod:`vbi_ros.physics.solver` (SI, z up, contact
force compression +). ``AVAILABLE`` is False when numba is missing; the solver then uses the
numpy reference path. Imports only numpy (and numba when present, through :mod:`vbi_ros._jit`).
"""
from __future__ import annotations

from typing import Any, Callable, NamedTuple, TypeVar

import numpy as np

from vbi_ros import _jit

_F = TypeVar("_F", bound=Callable[..., Any])

AVAILABLE = _jit.AVAILABLE


def _njit(f: _F) -> _F:
    # strict IEEE (no fastmath): fixed summation order and no FMA contraction, so a run gives
    # the same bits on any x86-64 machine (reassociation would vectorise the dot products but
    # make the bits depend on the host's SIMD width; docs/performance.md)
    return _jit.njit(f, nogil=True, fastmath=False)


@_njit
def piecewise_shapes(breaks: np.ndarray, c0: np.ndarray, c1: np.ndarray, c2: np.ndarray,
                     x: np.ndarray, out: np.ndarray, wsel: np.ndarray, nd: int) -> None:
    """Mode values (and slopes, curvatures for ``nd`` = 2, 3) of a piecewise polynomial basis
    (coefficients ``c_d`` (n_int, deg+1-d, n_modes) in the local coordinate from each break)
    at points ``x`` (B, np) m; writes ``out[b, d, j, :]`` for d < nd where ``wsel[b, j]`` (on
    the deck), leaves the others untouched. Points usually move a little per row, so the
    interval search starts from the previous row's."""
    nint = breaks.shape[0] - 1
    nm = c0.shape[2]
    deg = c0.shape[1] - 1
    B, npt = x.shape
    for j in range(npt):
        lo = 0
        for b in range(B):
            if not wsel[b, j]:
                continue
            xv = x[b, j]
            # i with breaks[i] <= x < breaks[i+1] (last piece closed): a short walk from the
            # last interval, else binary search
            if lo < nint - 1 and breaks[lo + 1] <= xv:
                if lo + 2 > nint - 1 or breaks[lo + 2] > xv:
                    lo = lo + 1
                else:
                    lo = -1
            elif breaks[lo] > xv:
                if lo >= 1 and breaks[lo - 1] <= xv:
                    lo = lo - 1
                else:
                    lo = -1
            if lo < 0:
                lo, hi = 0, nint - 1
                while lo < hi:
                    mid = (lo + hi + 1) // 2
                    if breaks[mid] <= xv:
                        lo = mid
                    else:
                        hi = mid - 1
            t = xv - breaks[lo]
            # Horner with the modes innermost (contiguous: vectorises)
            for m in range(nm):
                out[b, 0, j, m] = c0[lo, deg, m]
            for k in range(deg - 1, -1, -1):
                for m in range(nm):
                    out[b, 0, j, m] = out[b, 0, j, m] * t + c0[lo, k, m]
            if nd > 1:
                for m in range(nm):
                    out[b, 1, j, m] = c1[lo, deg - 1, m]
                for k in range(deg - 2, -1, -1):
                    for m in range(nm):
                        out[b, 1, j, m] = out[b, 1, j, m] * t + c1[lo, k, m]
            if nd > 2:
                for m in range(nm):
                    out[b, 2, j, m] = c2[lo, deg - 2, m]
                for k in range(deg - 3, -1, -1):
                    for m in range(nm):
                        out[b, 2, j, m] = out[b, 2, j, m] * t + c2[lo, k, m]


@_njit
def road_eval(c: np.ndarray, x_min: float, dx: float, n_grid: int, x: np.ndarray, sel: np.ndarray,
              R: np.ndarray, j: int) -> None:
    """Road elevation m, slope, curvature 1/m of a uniform-grid cubic spline (coefficients
    ``c`` (n_grid, 4), highest power first, knots ``x_min + i dx``) at ``x[b]`` where
    ``sel[b]``, into ``R[:, b, j]``; the arithmetic of ``RoadProfile.evaluate`` (the caller
    checks the range)."""
    for b in range(x.shape[0]):
        if not sel[b]:
            continue
        s = (x[b] - x_min) / dx
        i = int(s)
        if i > n_grid - 1:
            i = n_grid - 1
        t = (s - i) * dx
        c0, c1, c2, c3 = c[i, 0], c[i, 1], c[i, 2], c[i, 3]
        R[0, b, j] = ((c0 * t + c1) * t + c2) * t + c3
        R[1, b, j] = (3.0 * c0 * t + 2.0 * c1) * t + c2
        R[2, b, j] = 6.0 * c0 * t + 2.0 * c1


@_njit
def _lu_factor(A: np.ndarray, piv: np.ndarray, m: int) -> bool:
    """LU factorisation of ``A[:m, :m]`` in place (partial pivoting, row swaps in ``piv``);
    returns False if singular."""
    for c in range(m):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        piv[c] = p
        if big == 0.0:
            return False
        if p != c:
            for k in range(m):
                tmp = A[c, k]
                A[c, k] = A[p, k]
                A[p, k] = tmp
        inv = 1.0 / A[c, c]
        for r in range(c + 1, m):
            A[r, c] *= inv
            f = A[r, c]
            if f != 0.0:
                for k in range(c + 1, m):
                    A[r, k] -= f * A[c, k]
    return True


@_njit
def _lu_subst(A: np.ndarray, piv: np.ndarray, b: np.ndarray, m: int) -> None:
    """Solve with the factors of :func:`_lu_factor`: ``b[:m]`` is overwritten by x."""
    for c in range(m):
        p = piv[c]
        if p != c:
            tmp = b[c]
            b[c] = b[p]
            b[p] = tmp
    for c in range(m):
        for r in range(c + 1, m):
            b[r] -= A[r, c] * b[c]
    for c in range(m - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, m):
            s -= A[c, k] * b[k]
        b[c] = s / A[c, c]


@_njit
def woodbury_cheaper(m: int, n: int, nder: int = 1) -> bool:
    """True when the Woodbury solve (an m x m system) is expected to be faster than forming
    and solving the n x n matrix, for m contact points on the deck, n modes and ``nder``
    mode derivatives in use (1 values, 2 + slopes, 3 + curvatures).

    Time model fitted to both paths forced in B3 (benchmarks/bench_b3_scaling.py, 7-DOF
    trucks, 10-100 modes, 4-100 points; this AMD EPYC, ns): Woodbury ``2 nder m^2 n + 1.3 m^3``
    (the products ``phi^(d) D^-1 phi^T``, K0 symmetric, and the m x m LU), the n x n path
    ``1.2 n^2 m + 0.8 n^3`` (the rank-m update of the matrix and its LU). The flop count used
    before (3 m^2 n + m^3 / 1.5 against 2 n^2 m + n^3 / 1.5) overrated Woodbury for values
    only (nder = 1) and underrated the n x n LU."""
    return 2.0 * nder * m * m * n + 1.3 * m * m * m <= 1.2 * n * n * m + 0.8 * n * n * n


class Newmark(NamedTuple):
    """Newmark-beta constants of a step: ``dt`` (s); predictor factors ``h1 = dt^2 (1/2 -
    beta)``, ``h2 = dt (1 - gamma)``; corrector factors ``cc = gamma dt``, ``ck = beta dt^2``."""

    dt: float
    h1: float
    h2: float
    cc: float
    ck: float


class ModalTable(NamedTuple):
    """Per mode (n,): ``c_b = 2 zeta omega`` (1/s), ``k_b = omega^2`` (1/s^2) and ``Dinv = 1 /
    (1 + cc c_b + ck k_b)``, the inverse of the modal block's constant diagonal."""

    c_b: np.ndarray
    k_b: np.ndarray
    Dinv: np.ndarray


class VehicleTable(NamedTuple):
    """Wheels, contact points and eliminated vehicle blocks; constant over a solver's life.

    Per wheel (nw,): ``wveh`` vehicle, ``wpt`` contact point, ``wv`` signed speed m/s, ``wk``
    tyre stiffness N/m (0 = none), ``wc`` tyre damping N s/m, ``wm`` rigid mass kg, ``wf0``
    static force N; ``Lw`` (nw, maxdof) hub rows in the vehicle's own DOFs. Per point:
    ``pveh`` vehicle. Per vehicle: ``off``/``wsl`` DOF and wheel offsets (nveh + 1,), ``blk``
    offsets of its flat row-major blocks. With A_v the vehicle's effective block: ``ag = A^-1
    g`` (N,), ``AiC = A^-1 C``, ``AiK = A^-1 K`` (flat blocks), ``AiL`` (nw, maxdof) = A^-1 L_j,
    ``lg = L_j.ag``, ``LC``/``LK`` (nw, maxdof) = L_j^T AiC / AiK, ``H`` (nw, nw) = L_j^T A^-1
    L_k (wheels of one vehicle, else 0)."""

    wveh: np.ndarray
    wpt: np.ndarray
    pveh: np.ndarray
    wv: np.ndarray
    wk: np.ndarray
    wc: np.ndarray
    wm: np.ndarray
    wf0: np.ndarray
    Lw: np.ndarray
    off: np.ndarray
    wsl: np.ndarray
    blk: np.ndarray
    ag: np.ndarray
    AiC: np.ndarray
    AiK: np.ndarray
    AiL: np.ndarray
    lg: np.ndarray
    LC: np.ndarray
    LK: np.ndarray
    H: np.ndarray


class ChunkTable(NamedTuple):
    """What depends only on time, per chunk row: ``P`` (B, nder, n_points, n) mode values
    (and slopes, curvatures) at the contact points, ``R`` (3, B, nw) road elevation m, slope,
    curvature 1/m under each wheel, ``on`` (B, n_points) point on the deck, ``F`` (B, n) the
    external modal force on the right side of the modal equations (or (0, n): none; then no
    arithmetic is done with it, so the bits are those without the input)."""

    P: np.ndarray
    R: np.ndarray
    on: np.ndarray
    F: np.ndarray


class State(NamedTuple):
    """The solver state, updated in place: modal ``q`` (m kg^1/2), ``qd``, ``qdd`` (n,);
    vehicle DOFs ``y``, ``yd``, ``ydd`` (N,); contact forces ``F`` (nw,) N."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray
    F: np.ndarray


class Rows(NamedTuple):
    """History arrays, one row per step: ``Q``, ``QD``, ``QDD`` (steps, n), ``Y``, ``YD``,
    ``YDD`` (steps, N), ``F`` (steps, nw)."""

    Q: np.ndarray
    QD: np.ndarray
    QDD: np.ndarray
    Y: np.ndarray
    YD: np.ndarray
    YDD: np.ndarray
    F: np.ndarray


@_njit
def _any_active(vact: np.ndarray) -> bool:
    """True when some vehicle is active (``vact`` 1/0). A loop, not ``vact.max()``: numba's
    array reductions live in a module whose import loads scipy.linalg (~0.4 s of a start)."""
    for i in range(vact.shape[0]):
        if vact[i] != 0.0:
            return True
    return False


@_njit
def _run_steps_flat(k0: int, k1: int, i0: int, P: np.ndarray, R: np.ndarray, onp: np.ndarray,
                    Fx: np.ndarray, wact: np.ndarray, vact: np.ndarray, nder: int, dt: float,
                    h1: float, h2: float, cc: float, ck: float, c_b: np.ndarray, k_b: np.ndarray,
                    Dinv: np.ndarray, wveh: np.ndarray, wpt: np.ndarray, pveh: np.ndarray,
                    wv: np.ndarray, wk: np.ndarray, wc: np.ndarray, wm: np.ndarray,
                    wf0: np.ndarray, Lw: np.ndarray, off: np.ndarray, wsl: np.ndarray,
                    blk: np.ndarray, ag: np.ndarray, AiC: np.ndarray, AiK: np.ndarray,
                    AiL: np.ndarray, lg: np.ndarray, LC: np.ndarray, LK: np.ndarray,
                    H: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, y: np.ndarray,
                    yd: np.ndarray, ydd: np.ndarray, F: np.ndarray, Q: np.ndarray, QD: np.ndarray,
                    QDD: np.ndarray, Y: np.ndarray, YD: np.ndarray, YDD: np.ndarray,
                    FF: np.ndarray, path: int = 0) -> int:
    """:func:`run_steps` on the fields of its tables (same names as the table fields), as one
    loop. The step is written out in one function on purpose: numba's inlined step helpers
    (``inline="always"``) made B2's core ~8-10 % slower in CPU time with the same bits, and
    called (not inlined) helpers slower still (docs/performance.md, "Kernel tables")."""
    hasF = Fx.shape[0] > 0
    slope = nder >= 2
    curv = nder >= 3
    n = q.shape[0]
    N = y.shape[0]
    nw = wv.shape[0]
    npt = pveh.shape[0]
    nveh = off.shape[0] - 1
    dq = np.empty(n)
    vq = np.empty(n)
    yb = np.empty(n)
    rq = np.empty(n)
    aq = np.empty(n)
    dy = np.empty(N)
    vy = np.empty(N)
    ay = np.empty(N)
    Ft = np.empty(nw)
    S = np.empty(nw)
    wl = np.empty(nw)
    sw = np.empty(nw)
    tw = np.empty(nw)
    gw = np.empty(nw)
    g0 = np.zeros(npt)      # point: phi.dq, phi'.dq, phi''.dq, phi.vq, phi'.vq
    g1 = np.zeros(npt)
    g2 = np.zeros(npt)
    v0 = np.zeros(npt)
    v1 = np.zeros(npt)
    s0 = np.zeros(npt)      # point: phi.aq, phi'.aq, phi''.aq
    s1 = np.zeros(npt)
    s2 = np.zeros(npt)
    fp = np.empty(npt)
    pact = np.empty(npt)
    idx = np.empty(npt, np.int64)
    vlo = np.empty(npt, np.int64)   # on-deck points of the same vehicle: idx[vlo[a]:vhi[a]]
    vhi = np.empty(npt, np.int64)
    mm = max(npt, n)
    U = np.empty((npt, n))
    X = np.empty((npt, n))
    e0 = np.empty(npt)
    e1 = np.empty(npt)
    e2 = np.empty(npt)
    K0 = np.empty((npt, npt))
    K1 = np.empty((npt, npt))
    K2 = np.empty((npt, npt))
    M = np.empty((mm, mm))
    piv = np.empty(mm, np.int64)
    c = np.empty(mm)
    # per-wheel coefficients (activity is fixed over the call), summed per point:
    # the rank-1 term of point p is phi_p x_p^T with
    # x_p = sum_q C0[p, q] phi_q + C1[p, q] phi'_q + C2[p] phi''_p
    C0 = np.zeros((npt, npt))
    C1 = np.zeros((npt, npt))
    C2 = np.zeros(npt)
    for p in range(npt):
        pact[p] = vact[pveh[p]]
    for j in range(nw):
        a = wact[j]
        kw, cw, mw, v = wk[j] * a, wc[j] * a, wm[j] * a, wv[j]
        sw[j] = cc * cw + ck * kw
        tw[j] = ck * cw * v
        p = wpt[j]
        C0[p, p] += mw + cc * cw + ck * kw
        C1[p, p] += cc * 2.0 * mw * v + ck * cw * v
        C2[p] += ck * mw * v * v
    for j in range(nw):
        if sw[j] == 0.0:
            continue
        for jj in range(nw):
            h = H[j, jj]
            if h != 0.0 and wveh[jj] == wveh[j]:
                C0[wpt[j], wpt[jj]] -= sw[j] * h * sw[jj]
                C1[wpt[j], wpt[jj]] -= sw[j] * h * tw[jj]
    if nveh == 0 or not _any_active(vact):
        # no vehicle active: free vibration of the modes, vehicles frozen (the general step
        # with every load term zero: the same operations on what is left, the same bits)
        for k in range(k0, k1):
            r = i0 + k - k0
            for i in range(n):
                d = q[i] + dt * qd[i] + h1 * qdd[i]
                v = qd[i] + h2 * qdd[i]
                if hasF:
                    a = Dinv[i] * (-(c_b[i] * v + k_b[i] * d) + Fx[k, i])
                else:
                    a = Dinv[i] * -(c_b[i] * v + k_b[i] * d)
                q[i] = d + ck * a
                qd[i] = v + cc * a
                qdd[i] = a
                Q[r, i] = q[i]
                QD[r, i] = qd[i]
                QDD[r, i] = a
            for i in range(N):
                y[i] = (y[i] + dt * yd[i] + h1 * ydd[i]) + ck * 0.0
                yd[i] = (yd[i] + h2 * ydd[i]) + cc * 0.0
                ydd[i] = 0.0
                Y[r, i] = y[i]
                YD[r, i] = yd[i]
                YDD[r, i] = 0.0
            for j in range(nw):
                F[j] = 0.0
                FF[r, j] = 0.0
        return -1
    for k in range(k0, k1):
        # ---- geometry only: points on the deck, Woodbury matrix and its factors ----
        m = 0
        for p in range(npt):
            if onp[k, p] and pact[p] != 0.0:
                idx[m] = p
                m += 1
        a = 0
        while a < m:    # points are numbered vehicle by vehicle
            b = a
            while b < m and pveh[idx[b]] == pveh[idx[a]]:
                b += 1
            for t in range(a, b):
                vlo[t] = a
                vhi[t] = b
            a = b
        # Woodbury or the n x n matrix, whichever is cheaper (or as ``path`` forces)
        wood = m > 0 and (path == 1 or path == 0 and woodbury_cheaper(m, n, nder))
        if wood:
            for a in range(m):
                p = idx[a]
                for i in range(n):
                    U[a, i] = Dinv[i] * P[k, 0, p, i]
            for a in range(m):
                p = idx[a]
                for b in range(m):
                    t0 = t1 = t2 = 0.0
                    if b >= a:      # K0 = phi D^-1 phi^T is symmetric
                        for i in range(n):
                            t0 += P[k, 0, p, i] * U[b, i]
                        K0[a, b] = t0
                        K0[b, a] = t0
                    if slope:
                        for i in range(n):
                            t1 += P[k, 1, p, i] * U[b, i]
                    if curv:
                        for i in range(n):
                            t2 += P[k, 2, p, i] * U[b, i]
                    K1[a, b], K2[a, b] = t1, t2
            for a in range(m):
                pa = idx[a]
                for b in range(m):
                    s = C2[pa] * K2[a, b] if curv else 0.0
                    for bb in range(vlo[a], vhi[a]):
                        s += C0[pa, idx[bb]] * K0[bb, b] + C1[pa, idx[bb]] * K1[bb, b]
                    M[a, b] = s + (1.0 if a == b else 0.0)
            if not _lu_factor(M, piv, m):
                return k
        # ---- predictor and the parts that need only the predicted state ----
        for i in range(n):
            dq[i] = q[i] + dt * qd[i] + h1 * qdd[i]
            vq[i] = qd[i] + h2 * qdd[i]
            rq[i] = -(c_b[i] * vq[i] + k_b[i] * dq[i])
            if hasF:
                rq[i] += Fx[k, i]
            yb[i] = Dinv[i] * rq[i]
        for i in range(N):
            dy[i] = y[i] + dt * yd[i] + h1 * ydd[i]
            vy[i] = yd[i] + h2 * ydd[i]
        for iv in range(nveh):
            o, nd, b0 = off[iv], off[iv + 1] - off[iv], blk[iv]
            for d in range(nd):
                s = ag[o + d]
                if vact[iv] == 0.0:
                    ay[o + d] = 0.0
                    continue
                for e in range(nd):
                    s -= AiC[b0 + d * nd + e] * vy[o + e] + AiK[b0 + d * nd + e] * dy[o + e]
                ay[o + d] = s
        for j in range(nw):
            iv = wveh[j]
            o = off[iv]
            s = lg[j]
            for d in range(off[iv + 1] - o):
                s -= LC[j, d] * vy[o + d] + LK[j, d] * dy[o + d]
            wl[j] = s
        for a in range(m):
            p = idx[a]
            t0 = t1 = t2 = u0 = u1 = 0.0
            for i in range(n):
                t0 += P[k, 0, p, i] * dq[i]
                u0 += P[k, 0, p, i] * vq[i]
            if slope:
                for i in range(n):
                    t1 += P[k, 1, p, i] * dq[i]
            g0[p], g1[p], v0[p] = t0, t1, u0
            if curv:
                for i in range(n):
                    t2 += P[k, 2, p, i] * dq[i]
                    u1 += P[k, 1, p, i] * vq[i]
                g2[p], v1[p] = t2, u1
            if wood:
                t0 = t1 = t2 = 0.0
                for i in range(n):
                    t0 += P[k, 0, p, i] * yb[i]
                if slope:
                    for i in range(n):
                        t1 += P[k, 1, p, i] * yb[i]
                if curv:
                    for i in range(n):
                        t2 += P[k, 2, p, i] * yb[i]
                e0[a], e1[a], e2[a] = t0, t1, t2
        # ---- tyre forces and the point loads ----
        for j in range(nw):
            if wact[j] == 0.0:
                S[j] = 0.0
                Ft[j] = 0.0
                continue
            v = wv[j]
            p = wpt[j]
            if onp[k, p]:
                u = g0[p] + R[0, k, j]
                ud = v0[p] + v * (g1[p] + R[1, k, j])
            else:
                u = R[0, k, j]
                ud = v * R[1, k, j]
            iv = wveh[j]
            o = off[iv]
            Ld = 0.0
            Lv = 0.0
            for d in range(off[iv + 1] - o):
                Ld += Lw[j, d] * dy[o + d]
                Lv += Lw[j, d] * vy[o + d]
            S[j] = wk[j] * (u - Ld) + wc[j] * (ud - Lv)
            Ft[j] = wf0[j] + S[j]
            if curv:
                if onp[k, p]:
                    Ft[j] += wm[j] * (2.0 * v * v1[p] + v * v * (g2[p] + R[2, k, j]))
                else:
                    Ft[j] += wm[j] * v * v * R[2, k, j]
        # the load of point p on the deck: its tyre forces less the part carried by the
        # eliminated vehicle DOFs at zero deck acceleration (L_j . A^-1 (residual))
        for p in range(npt):
            fp[p] = 0.0
        for j in range(nw):
            if wact[j] == 0.0:
                continue
            s = wl[j]
            for jj in range(wsl[wveh[j]], wsl[wveh[j] + 1]):
                s += H[j, jj] * S[jj]
            fp[wpt[j]] += Ft[j] - sw[j] * s
        # ---- modal accelerations: (D + sum_p phi_p x_p^T) aq = rq - sum_p phi_p fp ----
        if m == 0:
            for i in range(n):
                aq[i] = yb[i]
        elif wood:
            # with y0 = D^-1 (rq - sum phi fp): e = phi . y0, then Woodbury
            for a in range(m):
                t0, t1, t2 = e0[a], e1[a], e2[a]
                for b in range(m):
                    f = fp[idx[b]]
                    t0 -= K0[a, b] * f
                    t1 -= K1[a, b] * f
                    t2 -= K2[a, b] * f
                e0[a], e1[a], e2[a] = t0, t1, t2
            for a in range(m):
                pa = idx[a]
                s = C2[pa] * e2[a] if curv else 0.0
                for bb in range(vlo[a], vhi[a]):
                    s += C0[pa, idx[bb]] * e0[bb] + C1[pa, idx[bb]] * e1[bb]
                c[a] = s
            _lu_subst(M, piv, c, m)
            for i in range(n):
                s = yb[i]
                for a in range(m):
                    s -= U[a, i] * (fp[idx[a]] + c[a])
                aq[i] = s
            for a in range(m):
                p = idx[a]
                t0, t1, t2 = e0[a], e1[a], e2[a]
                for b in range(m):
                    t0 -= K0[a, b] * c[b]
                    t1 -= K1[a, b] * c[b]
                    t2 -= K2[a, b] * c[b]
                s0[p], s1[p], s2[p] = t0, t1, t2
        else:
            # more points than modes: form the n x n matrix D + Phi X^T
            for i in range(n):
                s = rq[i]
                for a in range(m):
                    s -= P[k, 0, idx[a], i] * fp[idx[a]]
                c[i] = s
            for a in range(m):
                pa = idx[a]
                for i in range(n):
                    s = C2[pa] * P[k, 2, pa, i] if curv else 0.0
                    for bb in range(vlo[a], vhi[a]):
                        pb = idx[bb]
                        s += C0[pa, pb] * P[k, 0, pb, i]
                        if slope:
                            s += C1[pa, pb] * P[k, 1, pb, i]
                    X[a, i] = s
            for i in range(n):
                for r in range(n):
                    M[i, r] = 0.0
                M[i, i] = 1.0 / Dinv[i]
            for a in range(m):
                p = idx[a]
                for i in range(n):
                    f = P[k, 0, p, i]
                    if f != 0.0:
                        for r in range(n):
                            M[i, r] += f * X[a, r]
            if not _lu_factor(M, piv, n):
                return k
            _lu_subst(M, piv, c, n)
            for i in range(n):
                aq[i] = c[i]
            for a in range(m):
                p = idx[a]
                t0 = t1 = t2 = 0.0
                for i in range(n):
                    t0 += P[k, 0, p, i] * aq[i]
                if slope:
                    for i in range(n):
                        t1 += P[k, 1, p, i] * aq[i]
                if curv:
                    for i in range(n):
                        t2 += P[k, 2, p, i] * aq[i]
                s0[p], s1[p], s2[p] = t0, t1, t2
        # ---- vehicle accelerations: ay = A^-1 (residual + sum_j L_j (S_j + g_j)) ----
        for j in range(nw):
            p = wpt[j]
            gw[j] = S[j]
            if onp[k, p] and wact[j] != 0.0:
                gw[j] += sw[j] * s0[p] + tw[j] * s1[p]
        for iv in range(nveh):
            if vact[iv] == 0.0:
                continue
            o, nd = off[iv], off[iv + 1] - off[iv]
            for j in range(wsl[iv], wsl[iv + 1]):
                f = gw[j]
                for d in range(nd):
                    ay[o + d] += AiL[j, d] * f
        # ---- contact forces at the new state (linear in the accelerations) ----
        for j in range(nw):
            if wact[j] == 0.0:
                F[j] = 0.0
                continue
            p = wpt[j]
            if onp[k, p]:
                a0, a1, a2 = s0[p], s1[p], s2[p]
            else:
                a0 = a1 = a2 = 0.0
            iv = wveh[j]
            o = off[iv]
            La = 0.0
            for d in range(off[iv + 1] - o):
                La += Lw[j, d] * ay[o + d]
            v = wv[j]
            F[j] = Ft[j] + (wm[j] * (a0 + cc * 2.0 * v * a1 + ck * v * v * a2)
                            + wk[j] * ck * (a0 - La) + wc[j] * (cc * (a0 - La) + ck * v * a1))
        # ---- Newmark update and history ----
        r = i0 + k - k0
        for i in range(n):
            q[i] = dq[i] + ck * aq[i]
            qd[i] = vq[i] + cc * aq[i]
            qdd[i] = aq[i]
            Q[r, i] = q[i]
            QD[r, i] = qd[i]
            QDD[r, i] = qdd[i]
        for i in range(N):
            y[i] = dy[i] + ck * ay[i]
            yd[i] = vy[i] + cc * ay[i]
            ydd[i] = ay[i]
            Y[r, i] = y[i]
            YD[r, i] = yd[i]
            YDD[r, i] = ydd[i]
        for j in range(nw):
            FF[r, j] = F[j]
    return -1


@_njit
def run_steps(k0: int, k1: int, i0: int, chunk: ChunkTable, wact: np.ndarray, vact: np.ndarray,
              nder: int, nk: Newmark, modal: ModalTable, veh: VehicleTable, st: State, rows: Rows,
              path: int = 0) -> int:
    """Newmark steps for chunk rows ``k0 .. k1-1`` with a fixed set of active vehicles.

    The deck sees the wheels through *contact points*: wheels of one vehicle at the same
    longitudinal offset (the left and right wheels of an axle) share mode values, so the
    modal work and the rank of the update scale with the points, not the wheels.
    ``chunk`` (:class:`ChunkTable`): mode value (nder = 1), slope (2: some wheel has a tyre
    damper or a rigid mass) and curvature (3: some wheel has a rigid mass) at every point
    (the terms they would multiply are zero otherwise), the road, the points on the
    deck and the external modal force (none when empty); ``wact`` (nw,) / ``vact`` (nveh,)
    activity (1/0); ``nk`` (:class:`Newmark`), ``modal`` (:class:`ModalTable`), ``veh``
    (:class:`VehicleTable`).

    Each step first does the work that depends only on the geometry (mode values at the
    points: the Woodbury matrix and its LU factors) and on the predicted state, so the chain
    of dependent operations from the predictor to the new accelerations stays short.
    ``st`` (:class:`State`) is updated in place; rows i0.. of ``rows`` (:class:`Rows`) are
    written. ``path`` picks the modal solve: 0 the faster by :func:`woodbury_cheaper`, 1
    Woodbury, 2 the n x n matrix (both exact; forcing one is for tests and benchmarks).
    Returns -1 on success, else the chunk row that was singular.
    """
    P, R, onp, Fx = chunk
    dt, h1, h2, cc, ck = nk
    c_b, k_b, Dinv = modal
    (wveh, wpt, pveh, wv, wk, wc, wm, wf0, Lw, off, wsl, blk, ag, AiC, AiK, AiL, lg, LC, LK,
     H) = veh
    q, qd, qdd, y, yd, ydd, F = st
    Q, QD, QDD, Y, YD, YDD, FF = rows
    return _run_steps_flat(k0, k1, i0, P, R, onp, Fx, wact, vact, nder, dt, h1, h2, cc, ck, c_b,
                           k_b, Dinv, wveh, wpt, pveh, wv, wk, wc, wm, wf0, Lw, off, wsl, blk,
                           ag, AiC, AiK, AiL, lg, LC, LK, H, q, qd, qdd, y, yd, ydd, F,
                           Q, QD, QDD, Y, YD, YDD, FF, path)


@_njit
def columns_sum(p: np.ndarray, g: np.ndarray, out: np.ndarray) -> None:
    """out[k, i] = sum_s p[k, s] * g[i, s], summed from the first term in the order of s: the
    same operations, and bits, as numpy's ``out = p[:, 0:1] * g[:, 0]; out += p[:, s:s + 1] *
    g[:, s]`` (each product rounded, then added; no FMA), without a temporary per term.
    ``p`` (k, ns), ``g`` (n, ns), ``out`` (k, n); ns >= 1."""
    k, ns = p.shape
    n = g.shape[0]
    for r in range(k):
        for i in range(n):
            out[r, i] = p[r, 0] * g[i, 0]
        for s in range(1, ns):
            c = p[r, s]
            for i in range(n):
                out[r, i] += c * g[i, s]


@_njit
def rows_dot(aT: np.ndarray, idx: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    """out[r] = sum_j aT[idx[j], r] * w[j], summed from 0.0 in the order of ``idx``: the
    same operations, and bits, as numpy's ``out = zeros(R); for i: out += aT[i] * v[i]``
    (a product rounded, then a sum; no FMA), in one pass per term instead of two array ops."""
    R = out.shape[0]
    for r in range(R):
        out[r] = 0.0
    for j in range(idx.shape[0]):
        row = aT[idx[j]]
        c = w[j]
        for r in range(R):
            out[r] += row[r] * c


@_njit
def residual_correction(breaks: np.ndarray, inv_h: np.ndarray, coefs: np.ndarray, length: float,
                        X: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Static correction ``out[r, s] += R_s(X[r, j]) * p[r, j]`` wheel by wheel (j in order)
    for points on the deck with ``p != 0``; R_s a piecewise cubic in ``s = (x - breaks[i]) *
    inv_h[i]`` with power coefficients ``coefs`` (n_int, 4, n_points): the same operations
    and bits as :meth:`vbi_ros.physics.static.ResidualTable.correction`'s numpy path. The
    interval search starts from the previous row's (points move a little per row)."""
    nint = inv_h.shape[0]
    k, nw = X.shape
    ns = coefs.shape[2]
    for j in range(nw):
        i = 0
        for r in range(k):
            x = X[r, j]
            pj = p[r, j]
            if not (x >= 0.0 and x <= length and pj != 0.0):
                continue
            if x < breaks[i]:
                i = 0
            while i < nint - 1 and breaks[i + 1] <= x:
                i += 1
            s = (x - breaks[i]) * inv_h[i]
            for q in range(ns):
                v = ((coefs[i, 3, q] * s + coefs[i, 2, q]) * s + coefs[i, 1, q]) * s \
                    + coefs[i, 0, q]
                out[r, q] += v * pj


__all__ = ["AVAILABLE", "Newmark", "ModalTable", "VehicleTable", "ChunkTable", "State", "Rows",
           "run_steps", "piecewise_shapes", "road_eval", "rows_dot", "columns_sum",
           "residual_correction", "woodbury_cheaper"]
