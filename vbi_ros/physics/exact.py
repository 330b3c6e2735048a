"""Exact natural frequencies and mode shapes of cracked, stepped and haunched continuous beams.

Method (initial parameters + exact dynamic stiffness):

* the beam is cut at piece boundaries, supports and cracks, and each stretch into short members
  whose exact solutions are the fundamental solutions ``S_0..S_3`` of
  :mod:`vbi_ros.physics._members` (uniform: the seed's S-bar functions; parabolic haunch: powers
  of ``(1 + beta x)``);
* each member's exact dynamic stiffness ``D_e(omega)`` maps end displacements
  (w, w', w, w') to end forces; members are joined at nodes, a crack is a rotational spring
  ``EI(x_c)/lambda`` between the rotations on its two sides (so the slope jumps by
  ``lambda w''`` while w, M, Q stay continuous), supports are constraints (pins, clamps) or
  springs; an intermediate support's reaction is the unknown nodal force at its node;
* the number of natural frequencies below ``omega`` is the number of negative eigenvalues of
  the assembled ``D(omega)`` (Wittrick-Williams; members are kept short enough that none has a
  clamped-clamped frequency in the search range, so ``J0 = 0``). Bisection on that count
  isolates every root (none can be skipped), and Brent's method on ``det D`` refines it;
* each mode is the null vector of ``D(omega_i)``, expanded into exact member fields and
  mass-normalised by Gauss quadrature (20 points per member).

Short members keep the Krylov functions well conditioned at any mode number (the global
transfer-matrix form loses precision above ``beta L ~ 25``).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.linalg import eigh, lu_factor, lu_solve
from scipy.linalg.lapack import dsytrf as _sytrf
from scipy.optimize import brentq

from vbi_ros.errors import InputError
from vbi_ros.physics._members import (
    haunch_params,
    haunch_raw_at0,
    haunch_raw_basis,
    uniform_fundamental,
)
from vbi_ros.physics._mesh import assemble_dense, build_mesh, expand
from vbi_ros.physics._piecewise import BeamModes, quintic_hermite, upward_flips
from vbi_ros.physics.mesh_size import SAFETY, initial_cap, member_rule

__all__ = ["ExactModel", "natural_frequencies", "exact_modes", "evaluate_exact"]

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(20)


class ExactModel:
    """The assembled exact dynamic stiffness of a beam, valid for ``0 <= omega <= omega_cap``.

    ``safety`` (> 1): every member's lowest clamped-clamped frequency exceeds
    ``safety * omega_cap`` (a Rayleigh bound with the member's minimum EI and maximum m).
    """

    def __init__(self, beam, omega_cap: float, safety: float = SAFETY):
        self.beam = beam
        self.omega_cap = float(omega_cap)
        for i, p in enumerate(beam.pieces):
            if p.kind not in ("uniform", "haunch"):
                raise InputError(f"the exact method handles uniform and parabolic-haunch pieces; "
                                 f"piece {i} is {p.kind!r}: use method='fe'")

        self.mesh = mesh = build_mesh(beam, member_rule(beam, self.omega_cap, safety))
        ne = mesh.n_elem
        kinds = np.array([beam.pieces[i].kind for i in mesh.piece])
        self.uni = np.flatnonzero(kinds == "uniform")
        self.hau = np.flatnonzero(kinds == "haunch")
        pieces = [beam.pieces[i] for i in mesh.piece]
        xi0, le = mesh.xi0, mesh.le
        self.EI0 = np.array([float(p.EI(a)) for p, a in zip(pieces, xi0)])
        self.EIL = np.array([float(p.EI(a + b)) for p, a, b in zip(pieces, xi0, le)])
        self.dEI0 = np.array([float(p.dEI(a)) for p, a in zip(pieces, xi0)])
        self.dEIL = np.array([float(p.dEI(a + b)) for p, a, b in zip(pieces, xi0, le)])
        self.m_over_EI = np.zeros(ne)
        for e in self.uni:
            self.m_over_EI[e] = pieces[e].mass_value / pieces[e].EI_value
        ua = np.array([1.0 + pieces[e].beta * xi0[e] for e in self.hau])
        self.h_alpha = np.array([pieces[e].alpha for e in self.hau]) * ua**6
        self.h_beta = np.array([pieces[e].beta for e in self.hau]) / ua
        self.h_gamma = np.array([pieces[e].gamma for e in self.hau]) * ua**2
        self._pieces = pieces
        self.n_evals = 0
        D0 = self._assemble(0.0)[0]
        d = np.diag(D0)
        if np.any(d <= 0):
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)")
        self.scale = 1.0 / np.sqrt(d)
        # static stiffness (scaled to unit diagonal) must be positive definite
        if np.linalg.eigvalsh(D0 * np.outer(self.scale, self.scale))[0] < 1e-12:
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)")

    # ---- member solutions ---------------------------------------------------------------
    def _hparams(self, omega):
        Omega = self.h_gamma * omega**2 / (self.h_alpha * self.h_beta**4)
        return Omega, haunch_params(Omega, 4)

    def basis(self, omega: float, xi: np.ndarray, nderiv: int = 4) -> np.ndarray:
        """Member solutions and derivatives at local xi (ne, npts): (ne, nderiv, 4, npts).
        Uniform members: the fundamental solutions; haunches: the raw power-type solutions."""
        out = np.empty((self.mesh.n_elem, nderiv, 4, xi.shape[1]))
        if len(self.uni):
            out[self.uni] = uniform_fundamental(self.m_over_EI[self.uni] * omega**2,
                                                xi[self.uni], nderiv)
        if len(self.hau):
            Omega, par = self._hparams(omega)
            out[self.hau] = haunch_raw_basis(Omega, self.h_beta, xi[self.hau], nderiv, par)
        return out

    def _basis_ends(self, omega):
        ne = self.mesh.n_elem
        B0 = np.zeros((ne, 4, 4))
        B0[self.uni] = np.eye(4)
        if len(self.hau):
            B0[self.hau] = haunch_raw_at0(self.h_beta, self._hparams(omega)[1])
        BL = self.basis(omega, self.mesh.le[:, None])[:, :, :, 0]
        return B0, BL

    def _element(self, omega):
        """Member dynamic stiffness (ne, 4, 4) and C^-1 (end displacements -> coefficients)."""
        ne = self.mesh.n_elem
        B0, BL = self._basis_ends(omega)                     # (ne, d, j)
        C = np.empty((ne, 4, 4))
        C[:, 0], C[:, 1], C[:, 2], C[:, 3] = B0[:, 0], B0[:, 1], BL[:, 0], BL[:, 1]
        F = np.empty((ne, 4, 4))
        F[:, 0] = self.dEI0[:, None] * B0[:, 2] + self.EI0[:, None] * B0[:, 3]    # Q(0)
        F[:, 1] = -self.EI0[:, None] * B0[:, 2]                                   # -M(0)
        F[:, 2] = -(self.dEIL[:, None] * BL[:, 2] + self.EIL[:, None] * BL[:, 3])  # -Q(L)
        F[:, 3] = self.EIL[:, None] * BL[:, 2]                                    # M(L)
        Cinv = np.linalg.inv(C)
        De = F @ Cinv
        De = 0.5 * (De + np.transpose(De, (0, 2, 1)))
        return De, Cinv

    def _assemble(self, omega):
        De, Cinv = self._element(omega)
        D = assemble_dense(self.mesh, De)
        f = self.mesh.free
        return D[np.ix_(f, f)], Cinv

    def matrix(self, omega: float) -> np.ndarray:
        """The reduced, diagonally scaled dynamic stiffness ``D(omega)``."""
        self.n_evals += 1
        D = self._assemble(omega)[0]
        return D * np.outer(self.scale, self.scale)

    def count(self, omega: float) -> tuple[int, int, float]:
        """(number of natural frequencies below omega, sign(det D), log|det D|)."""
        return _inertia_logdet(self.matrix(omega))

    # ---- fields -------------------------------------------------------------------------
    def member_coefficients(self, omega, q_free):
        """Coefficients (ne, 4, ...) of every member's basis for reduced DOF vectors q_free."""
        Cinv = self._assemble(omega)[1]
        q = expand(self.mesh, q_free * self.scale.reshape((-1,) + (1,) * (q_free.ndim - 1)))
        de = q[self.mesh.dofs]              # (ne, 4, ...)
        return np.einsum("eij,ej...->ei...", Cinv, de)

    def member_mass(self, xi):
        """m (kg/m) at local member positions xi (ne, npts)."""
        out = np.empty_like(xi)
        for e, p in enumerate(self._pieces):
            out[e] = p.mass(self.mesh.xi0[e] + xi[e])
        return out


def _inertia_logdet(A):
    """(number of negative eigenvalues, sign of det, log|det|) of symmetric A, from the
    Bunch-Kaufman factorisation A = L D L^T (Sylvester's law of inertia)."""
    ldu, ipiv, info = _sytrf(A, lower=1)
    if info < 0:  # pragma: no cover - bad argument to LAPACK
        raise RuntimeError(f"dsytrf failed (info={info})")
    diag = np.diag(ldu)
    one = ipiv > 0
    neg = int(np.count_nonzero(diag[one] < 0))
    with np.errstate(divide="ignore"):
        logdet = float(np.sum(np.log(np.abs(diag[one]))))
    sign = float(np.prod(np.sign(diag[one])))
    k = 0
    two = np.flatnonzero(~one)
    while k < len(two):  # 2x2 blocks: consecutive equal negative pivots
        i = two[k]
        a, b, c = diag[i], ldu[i + 1, i], diag[i + 1]
        det = a * c - b * b
        if det < 0:
            neg += 1
        elif a + c < 0:
            neg += 2
        sign *= float(np.sign(det))
        logdet += math.log(abs(det)) if det != 0 else -math.inf
        k += 2
    return neg, sign, logdet


def natural_frequencies(beam, n: int, safety: float = SAFETY, rtol: float = 1e-14):
    """First ``n`` natural circular frequencies (rad/s) and the model used to find them."""
    cap = initial_cap(beam, n)
    for _ in range(60):
        model = ExactModel(beam, cap, safety)
        if model.count(cap)[0] >= n:
            break
        cap *= 2.0
    else:  # pragma: no cover - 60 doublings
        raise InputError("could not bracket the requested number of frequencies")

    evals = {0.0: (0, 1.0, 0.0), cap: model.count(cap)}

    def cnt(w):
        if w not in evals:
            evals[w] = model.count(w)
        return evals[w]

    roots: list[float] = []
    while len(roots) < n:
        i = len(roots) + 1  # looking for root i: N(a) <= i-1 < i <= N(b)
        keys = sorted(evals)
        a = max(k for k in keys if evals[k][0] <= i - 1)
        b = min(k for k in keys if evals[k][0] >= i)
        while not (evals[a][0] == i - 1 and evals[b][0] == i):
            if b - a <= 4 * rtol * b:  # a multiple root
                break
            mid = 0.5 * (a + b)
            if cnt(mid)[0] <= i - 1:
                a = mid
            else:
                b = mid
        na, nb = evals[a][0], evals[b][0]
        if nb - na == 1:
            sa, la = evals[a][1], evals[a][2]

            def g(w, sa=sa, la=la):
                _, s, lg = cnt(w)
                return s * math.exp(min(lg - la, 700.0)) * sa

            root = brentq(g, a, b, xtol=1e-300, rtol=rtol, maxiter=200)
            roots.append(root)
        else:
            roots.extend([0.5 * (a + b)] * (nb - i + 1))
    return np.array(roots[:n]), model


def exact_modes(beam, n_modes: int, safety: float = SAFETY, table_kh: float = 0.08) -> BeamModes:
    """Exact first ``n_modes`` modes of ``beam`` as a :class:`BeamModes` (method "exact").

    ``table_kh``: fast-evaluation table spacing as a fraction of the local wavelength/2pi of
    the highest mode (0.08 keeps value, slope and curvature within ~1e-9 of their peaks)."""
    omega, model = natural_frequencies(beam, n_modes, safety)
    mesh = model.mesh
    ne = mesh.n_elem
    # null vectors of D(omega_i); equal roots share an eigenspace
    groups: list[list[int]] = []
    for i, w in enumerate(omega):
        if groups and abs(w - omega[groups[-1][0]]) <= 1e-12 * w:
            groups[-1].append(i)
        else:
            groups.append([i])
    gx = 0.5 * (_GAUSS_X + 1.0)
    xg = mesh.le[:, None] * gx[None, :]
    wg = 0.5 * mesh.le[:, None] * _GAUSS_W[None, :]
    mg = model.member_mass(xg)
    coef = np.empty((ne, 4, n_modes))
    for grp in groups:
        w = float(np.mean(omega[grp]))
        vecs = _null_vectors(model.matrix(w), grp)
        c = model.member_coefficients(w, vecs)                    # (ne, 4, g)
        S = model.basis(w, xg, 1)[:, 0]                     # (ne, 4, npts)
        phi = np.einsum("ejp,ejg->epg", S, c)                     # (ne, npts, g)
        G = np.einsum("ep,epg,eph->gh", wg * mg, phi, phi)        # mass Gram matrix
        lam, U = np.linalg.eigh(G)
        T = U / np.sqrt(lam)                                      # G^(-1/2)-style orthonormaliser
        coef[:, :, grp] = np.einsum("ejg,gh->ejh", c, T)
    # fast table: quintic Hermite pieces inside every member
    kmax = _member_k(model, omega[-1])
    n_tab = max(2, int(math.ceil((kmax * mesh.le).max() / table_kh)))
    t = np.linspace(0.0, 1.0, n_tab + 1)
    xk = mesh.le[:, None] * t[None, :]                            # (ne, n_tab+1)
    vals = np.empty((ne, n_tab + 1, 3, n_modes))
    for i, w in enumerate(omega):
        S = model.basis(w, xk, 3)                           # (ne, 3, 4, npts)
        vals[:, :, :, i] = np.einsum("edjp,ej->epd", S, coef[:, :, i])
    # deterministic sign: the first excursion from the left end is upward
    for j in np.flatnonzero(upward_flips(vals[:, :, 0, :].reshape(-1, n_modes))):
        vals[..., j] *= -1.0
        coef[:, :, j] *= -1.0
    f0 = vals[:, :-1].reshape(-1, 3, n_modes)
    f1 = vals[:, 1:].reshape(-1, 3, n_modes)
    h = np.repeat(mesh.le / n_tab, n_tab)
    breaks = np.concatenate([(mesh.x0[:, None] + xk[:, :-1]).ravel(), [beam.length]])
    coefs = quintic_hermite(h, f0, f1)
    info = {"n_members": ne, "omega_cap": model.omega_cap, "n_matrix_evaluations": model.n_evals,
            "table_intervals": len(h)}
    # the member solutions are kept for exact evaluation (evaluate_exact: tests, diagnostics)
    return BeamModes(omega, beam.length, breaks, coefs, "exact", info,
                     solution=(model, omega, coef))


def _null_vectors(D, grp):
    """Orthonormal basis (n, len(grp)) of the near-null space of D at a root of multiplicity
    len(grp): two steps of block inverse iteration (|lambda_0/lambda_1| ~ 1e-13 per step)."""
    g = len(grp)
    n = len(D)
    X = np.cos(np.outer(np.arange(1, n + 1) * 0.7548776662, np.arange(1, g + 1)))  # fixed start
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a pivot may be exactly 0 at the root: that is the aim
        lu, piv = lu_factor(D, check_finite=False)
    d = np.abs(np.diag(lu))
    tiny = 1e-300 + 1e-17 * d.max()
    idx = np.flatnonzero(d < tiny)
    lu[idx, idx] = tiny
    for _ in range(2):
        X = lu_solve((lu, piv), X, check_finite=False)
        X, _ = np.linalg.qr(X)
    if not np.all(np.isfinite(X)):  # pragma: no cover - cannot happen with the guard above
        # D(omega_i) has exactly i-1 negative eigenvalues; the next len(grp) are ~0
        X = eigh(D, subset_by_index=[grp[0], grp[-1]])[1]
    return X


def _member_k(model, omega):
    """Largest wavenumber (1/m) per member at omega, from max m / min EI over the member."""
    ks = np.empty(model.mesh.n_elem)
    for e, p in enumerate(model._pieces):
        a = model.mesh.xi0[e]
        ei_min, _, _, m_max = p.bounds(a, a + model.mesh.le[e])
        ks[e] = (m_max * omega**2 / ei_min) ** 0.25
    return ks


def evaluate_exact(modes: BeamModes, x, deriv: int = 0) -> np.ndarray:
    """Mode shapes of an exact :class:`BeamModes` evaluated from the member solutions
    themselves (no table): (n_modes, len(x)). Slower; for checks."""
    if modes.method != "exact" or modes.solution is None:
        raise InputError("evaluate_exact needs modes from the exact method (not truncated)")
    model, omega, coef = modes.solution
    x = np.atleast_1d(np.asarray(x, dtype=float))
    mesh = model.mesh
    e = np.clip(np.searchsorted(mesh.x0, x, side="right") - 1, 0, mesh.n_elem - 1)
    # pad the points into a (member, slot) grid so every member is evaluated only at its own
    order = np.argsort(e, kind="stable")
    counts = np.bincount(e, minlength=mesh.n_elem)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slot = np.empty(len(x), int)
    slot[order] = np.arange(len(x)) - np.repeat(starts, counts)
    xi = np.zeros((mesh.n_elem, max(1, counts.max())))
    xi[e, slot] = x - mesh.x0[e]
    out = np.empty((len(omega), len(x)))
    for i, w in enumerate(omega):
        S = model.basis(w, xi, deriv + 1)[:, deriv]                # (ne, 4, slots)
        full = np.einsum("ejp,ej->ep", S, coef[:, :, i])
        out[i] = full[e, slot]
    return out
