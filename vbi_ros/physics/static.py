"""Exact static influence lines of a beam, and the residual (static-correction) table.

Influence line of a response ``r`` at a fixed point ``x_s``: ``r(x_s)`` caused by a unit
**upward** point load at ``xi`` (N -> m or 1/m), as a function of ``xi`` on [0, L].

* deflection ``w(x_s)``: by Maxwell's reciprocity ``G(x_s, xi) = G(xi, x_s)``, the deflected
  shape under a unit upward load at ``x_s``;
* curvature ``w''(x_s)`` (w up +, so sagging > 0; strain = c_bottom w''): away from a crack
  ``w'' = M/EI``, and by Mueller-Breslau (Betti) the influence line of the sagging moment
  ``M(x_s)`` is the deflected shape of the structure when a unit kink
  ``w'(x_s+) - w'(x_s-) = 1`` is imposed at ``x_s`` (no loads); at a crack node with
  flexibility ``lambda`` the curvature beside it is ``M/EI = (theta_R - theta_L)/lambda``,
  whose influence line is the deflection under a unit moment pair on the crack's spring
  divided by ``lambda``.

Both shapes are solutions under nodal actions only (point loads, moment pairs, imposed
kinks), so on uniform pieces the cubic Hermite finite elements of :mod:`vbi_ros.physics.fe`
with nodes at the supports, cracks, piece ends and sensor points reproduce them **exactly**
(the exact static solution is a cubic between such nodes); crack springs, spring supports and
fixed ends enter as in the modal FE. Haunched and tabulated pieces (EI varying) are meshed
finely (``nonuniform_h``): the error is ~(h/L)^4 (tests: <= 1e-8 of the peak, ~5e-9
measured, against an independent force-method quadrature). Curvature at a beam end or at a fixed support (where a
hinge cannot be inserted) uses the end curvature of the adjacent element (exact unless the
load is in that element).

:func:`residual_table` turns the influence lines into the **static correction** of a modal
response (docs/static_correction.md): ``R_s(xi) = G_s(xi) - sum_i r_i(x_s) phi_i(xi) /
omega_i^2`` with ``r_i`` the mode's value or curvature at ``x_s`` -- the static share of the
modes the basis leaves out -- as a piecewise cubic in ``xi`` on a grid that contains every FE
node (where ``G`` has kinks) and is fine enough for the highest retained mode.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vbi_ros.errors import InputError
from vbi_ros.physics._mesh import build_mesh
from vbi_ros.physics._piecewise import BeamModes
from vbi_ros.physics._residual import ResidualTable
from vbi_ros.physics.beam import UniformPiece
from vbi_ros.physics.fe import _assemble_sparse, _hermite, element_matrices

#: response kinds of :class:`StaticInfluence`
KINDS = ("deflection", "curvature")

#: element length limit on pieces whose EI varies (haunch, tabulated): element length
#: (m) = min(NONUNIFORM_H, piece length / 64); static Hermite FE error ~ (h/L)^4
NONUNIFORM_H = 0.125


class StaticInfluence:
    """Exact static influence lines of ``beam`` for responses at points ``x`` (m) of kinds
    ``kinds`` ("deflection" m/N, "curvature" 1/(m N)); unit load upward (+z).

    ``lines(xi)`` -> (len(xi), n_points): the responses for a unit upward load at each ``xi``
    (0 off the beam). ``nodes``: the FE nodes (the lines are cubic between them).

    Raises:
        ValueError: a point off the beam, an unknown kind, or supports that do not hold the
            beam (a rigid-body mechanism).
    """

    def __init__(self, beam, x, kinds, nonuniform_h: float = NONUNIFORM_H):
        x = np.atleast_1d(np.asarray(x, float))
        kinds = list(kinds)
        if len(kinds) != len(x):
            raise InputError("x and kinds must have the same length")
        L = beam.length
        tol = 1e-9 * L
        for xs, k in zip(x, kinds):
            if k not in KINDS:
                raise InputError(f"influence kind must be one of {KINDS}, got {k!r}")
            if not (np.isfinite(xs) and -tol <= xs <= L + tol):
                raise InputError(f"influence point x = {xs!r} m is off the beam [0, {L:g}] m")
        x = np.clip(x, 0.0, L)
        # a rigid body (cracks are finite springs) is held by two vertical restraints or one
        # vertical and one rotational
        n_w = sum(1 for s in beam.support_specs)
        n_r = sum(1 for s in beam.support_specs if s.kind == "fixed" or s.k_rot)
        if n_w < 2 and n_r < 1:
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)")
        self.beam, self.x, self.kinds, self.length = beam, x, tuple(kinds), L
        crack_x = np.array([c.x for c in beam.cracks], float)
        sup = {s.x: s for s in beam.support_specs}

        def near(a, pts):
            return len(pts) > 0 and bool(np.min(np.abs(np.asarray(pts) - a)) <= tol)

        # how each curvature point is handled: "hinge" (imposed kink), "crack", "end"/"fixed"
        # (adjacent element's curvature row), "zero" (moment-free end)
        self._mode = []
        for xs, k in zip(x, kinds):
            if k == "deflection":
                self._mode.append("w")
            elif near(xs, crack_x):
                self._mode.append("crack")
            elif xs <= tol or xs >= L - tol:
                s = next((s for sx, s in sup.items() if abs(sx - xs) <= tol), None)
                held = s is not None and (s.kind == "fixed" or (s.kind == "spring" and s.k_rot))
                self._mode.append("end" if held else "zero")
            elif any(abs(sx - xs) <= tol and s.kind == "fixed" for sx, s in sup.items()):
                self._mode.append("end")
            else:
                self._mode.append("hinge")
        hinges = sorted({float(xs) for xs, m in zip(x, self._mode) if m == "hinge"})

        def n_sub(ip, xa, xb):
            p = beam.pieces[ip]
            if isinstance(p, UniformPiece):
                return 1
            h = min(float(nonuniform_h), p.length / 64.0)
            return max(1, math.ceil((xb - xa) / h - 1e-9))

        mesh = build_mesh(beam, n_sub, extra=x, split=hinges)
        self.mesh = mesh
        self.nodes = mesh.nodes
        ke, _ = element_matrices(beam, mesh)
        K = _assemble_sparse(mesh, ke, True)
        nf = K.shape[0]
        pos = -np.ones(mesh.n_dof, int)
        pos[mesh.free] = np.arange(nf)

        def node_of(xs):
            return int(np.argmin(np.abs(mesh.nodes - xs)))

        def rot_dofs(j):
            """(theta_left, theta_right) global DOFs of node j."""
            tl = mesh.dofs[j - 1, 3] if j > 0 else mesh.dofs[0, 1]
            tr = mesh.dofs[j, 1] if j < mesh.n_elem else mesh.dofs[-1, 3]
            return int(tl), int(tr)

        # continuity constraints theta_R - theta_L = (0 or the imposed kink) at hinge nodes
        C = np.zeros((nf, len(hinges)))
        for c, xh in enumerate(hinges):
            tl, tr = rot_dofs(node_of(xh))
            for d, sgn in ((tr, 1.0), (tl, -1.0)):
                if pos[d] >= 0:
                    C[pos[d], c] += sgn
        nh = len(hinges)
        rhs = np.zeros((nf + nh, len(x)))
        for s, (xs, mode) in enumerate(zip(x, self._mode)):
            j = node_of(xs)
            if mode == "w":
                d = pos[mesh.dofs[j, 0] if j < mesh.n_elem else mesh.dofs[-1, 2]]
                if d >= 0:
                    rhs[d, s] = 1.0
            elif mode == "hinge":
                rhs[nf + hinges.index(float(xs)), s] = 1.0 / float(beam.EI(xs))
            elif mode == "crack":
                c = beam.cracks[int(np.argmin(np.abs(crack_x - xs)))]
                tl, tr = rot_dofs(j)
                for d, sgn in ((tr, 1.0), (tl, -1.0)):
                    if pos[d] >= 0:
                        rhs[pos[d], s] += sgn / c.flexibility
            elif mode == "end":
                e = min(j, mesh.n_elem - 1)
                sl = 0.0 if j < mesh.n_elem else 1.0
                _, B = _hermite(np.array([sl]), np.array([mesh.le[e]]))
                for a in range(4):
                    d = pos[mesh.dofs[e, a]]
                    if d >= 0:
                        rhs[d, s] += B[0, a]
        A = sp.bmat([[K, sp.csc_matrix(C)], [sp.csc_matrix(C.T), None]], format="csc") \
            if nh else K
        try:
            with np.errstate(all="ignore"):
                lu = spla.splu(A.tocsc())
                sol = lu.solve(rhs)
        except RuntimeError:
            sol = None
        if sol is None or not np.all(np.isfinite(sol)):
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)")
        U = np.zeros((mesh.n_dof, len(x)))
        U[mesh.free] = sol[:nf]
        self._de = U[mesh.dofs]                      # (ne, 4, n_points) element DOFs

    @property
    def n_points(self) -> int:
        return len(self.x)

    def lines(self, xi) -> np.ndarray:
        """Influence values (len(xi), n_points) for a unit upward load at ``xi`` (m); 0 off
        the beam."""
        xi = np.atleast_1d(np.asarray(xi, float))
        m = self.mesh
        e = np.clip(np.searchsorted(m.nodes, xi, side="right") - 1, 0, m.n_elem - 1)
        s = (xi - m.x0[e]) / m.le[e]
        N, _ = _hermite(s, m.le[e])                  # (k, 4)
        out = np.einsum("ka,kas->ks", N, self._de[e])
        out[(xi < 0.0) | (xi > self.length)] = 0.0
        return out


#: sample points (local s in [0, 1]) of the residual table's cubic on each interval, and the
#: matrix turning the samples into power coefficients in s
_S4 = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
_V4INV = np.linalg.inv(_S4[:, None] ** np.arange(4)[None, :])

#: residual grid: interval length <= KH_MAX / k_n, k_n = (m omega_n^2 / EI)^(1/4) the highest
#: retained mode's wavenumber (cubic interpolation error ~ (k h)^4 / 2000 of that mode's share)
KH_MAX = 0.2


def modal_static_share(modes, x, kinds, xi) -> np.ndarray:
    """``sum_i r_i(x_s) phi_i(xi) / omega_i^2`` (len(xi), n_points): what the modes carry of
    the influence lines (r = mode value or curvature at the points)."""
    x = np.atleast_1d(np.asarray(x, float))
    w2 = np.asarray(modes.omega, float) ** 2
    r = np.empty((modes.n_modes, len(x)))
    for s, (xs, k) in enumerate(zip(x, kinds)):
        r[:, s] = modes.shape(np.array([xs]), 0 if k == "deflection" else 2)[:, 0]
    return modes.shape(np.atleast_1d(np.asarray(xi, float)), 0).T @ (r / w2[:, None])


def residual_table(beam, modes, x, kinds, influence: StaticInfluence | None = None,
                   kh_max: float = KH_MAX) -> ResidualTable:
    """The static-correction table of ``modes`` (a basis of ``beam``) at points ``x`` with
    ``kinds`` (see :class:`ResidualTable`). ``influence`` reuses a built
    :class:`StaticInfluence` of the same points."""
    inf = influence if influence is not None else StaticInfluence(beam, x, kinds)
    L = beam.length
    om = float(np.asarray(modes.omega, float)[-1])
    nodes = [inf.nodes]
    if isinstance(modes, BeamModes) and modes.method == "fe":
        nodes.append(np.asarray(modes.breaks, float))
    base = np.unique(np.concatenate(nodes))
    base = base[np.concatenate([[True], np.diff(base) > 1e-9 * L])]
    base[-1] = L
    # wavenumber of the highest mode over each interval (9 samples each, one vectorised call)
    a, b = base[:-1], base[1:]
    xm = (a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, 9)[None, :]).ravel()
    k = ((beam.mass(xm) * om**2 / beam.EI(xm)).reshape(len(a), 9).max(axis=1)) ** 0.25
    nsub = np.maximum(1, np.ceil((b - a) * k / kh_max - 1e-9).astype(int))
    pts = [base[:1]] + [np.linspace(lo, hi, m + 1)[1:] for lo, hi, m in zip(a, b, nsub)]
    breaks = np.concatenate(pts)
    breaks[-1] = L
    h = np.diff(breaks)
    xi = (breaks[:-1, None] + h[:, None] * _S4[None, :]).ravel()
    # sample G inside each interval (not at a break, where the element choice is ambiguous
    # for the slope but not the value): the values are continuous, so the ends are fine
    xi[3::4] = breaks[1:]
    G = inf.lines(xi) - modal_static_share(modes, inf.x, inf.kinds, xi)
    samples = G.reshape(len(h), 4, -1)
    coefs = np.einsum("ab,ibs->ias", _V4INV, samples)
    return ResidualTable(L, breaks, 1.0 / h, np.ascontiguousarray(coefs), inf.x.copy(),
                         tuple(inf.kinds))


__all__ = ["KINDS", "StaticInfluence", "ResidualTable", "residual_table", "modal_static_share"]
