"""Hermite finite elements for cracked, stepped, haunched or tabulated continuous beams.

Cubic Hermite (w, w') elements with consistent mass; element integrals by 6-point Gauss
quadrature (exact for the haunch's EI ~ u^6 and m ~ u^2, and for piecewise-linear tabulated
heights/widths, since nodes sit at the table knots). A crack is a rotational spring
``EI(x_c)/lambda`` between two rotation DOFs of one node; supports are constraints or springs.
The mesh is chosen so that ``k h <= max_kh`` everywhere for the highest requested mode
(``k = (m omega^2/EI)^(1/4)``), estimated by a first coarse pass.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vbi_ros.errors import InputError
from vbi_ros.physics._mesh import add_springs, build_mesh, expand
from vbi_ros.physics._piecewise import BeamModes, upward_flips
from vbi_ros.physics.mesh_size import MAX_KH, MIN_PER_SEGMENT, element_rule

__all__ = ["element_matrices", "fe_modes"]

_GX, _GW = np.polynomial.legendre.leggauss(6)
_S = 0.5 * (_GX + 1.0)


def _hermite(s, le):
    """Shape functions N (..., 4) and second derivatives N'' (..., 4) at s in [0,1]."""
    s, le = np.broadcast_arrays(s, le)
    N = np.stack([1 - 3 * s**2 + 2 * s**3, le * (s - 2 * s**2 + s**3),
                  3 * s**2 - 2 * s**3, le * (-s**2 + s**3)], axis=-1)
    B = np.stack([(-6 + 12 * s) / le**2, (-4 + 6 * s) / le,
                  (6 - 12 * s) / le**2, (-2 + 6 * s) / le], axis=-1)
    return N, B


def _gauss_sections(beam, mesh):
    """EI (N m^2) and m (kg/m) at every element's Gauss points, (ne, ng)."""
    xi = mesh.xi0[:, None] + mesh.le[:, None] * _S[None, :]   # (ne, ng) local to the piece
    EI = np.empty_like(xi)
    m = np.empty_like(xi)
    for ip in np.unique(mesh.piece):
        sel = mesh.piece == ip
        EI[sel] = beam.pieces[ip].EI(xi[sel])
        m[sel] = beam.pieces[ip].mass(xi[sel])
    return EI, m


def element_matrices(beam, mesh):
    """Element stiffness and mass matrices (ne, 4, 4)."""
    EI, m = _gauss_sections(beam, mesh)
    le = mesh.le[:, None]
    N, B = _hermite(_S[None, :], le)                            # (ne, ng, 4)
    w = 0.5 * le * _GW[None, :]
    K = np.einsum("eg,egi,egj->eij", w * EI, B, B)
    M = np.einsum("eg,egi,egj->eij", w * m, N, N)
    return K, M


def _assemble_sparse(mesh, ke, springs):
    rows = np.repeat(mesh.dofs, 4, axis=1).ravel()
    cols = np.tile(mesh.dofs, (1, 4)).ravel()
    A = sp.coo_matrix((ke.reshape(len(ke), 16).ravel(), (rows, cols)),
                      shape=(mesh.n_dof, mesh.n_dof)).tolil()
    if springs:
        add_springs(mesh, A)
    A = A.tocsc()
    f = mesh.free
    return A[f][:, f]


def _mesh_for(beam, omega_max, max_kh, min_per_segment, max_element_length=None,
              elements_per_piece=1):
    return build_mesh(beam, element_rule(beam, omega_max, max_kh, min_per_segment,
                                         max_element_length, elements_per_piece))


def _solve(beam, mesh, n):
    ke, me = element_matrices(beam, mesh)
    K = _assemble_sparse(mesh, ke, True)
    M = _assemble_sparse(mesh, me, False)
    nf = K.shape[0]
    if n >= nf:
        raise InputError(f"the FE mesh has only {nf} free DOFs; ask for fewer modes or a finer "
                         f"mesh")
    # solve the inverse problem K^-1 M x = x / omega^2: the wanted low modes are then the
    # largest eigenvalues and come out to relative round-off (a direct K x = w^2 M x solve
    # loses ~eps * w_max^2 / w_1^2, ~1e-7 on fine meshes)
    if nf <= 400:
        try:
            Lc = sla.cholesky(K.toarray(), lower=True)
        except sla.LinAlgError:
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)") from None
        A = sla.solve_triangular(Lc, sla.solve_triangular(Lc, M.toarray(), lower=True).T,
                                 lower=True)
        mu, Y = sla.eigh(A, subset_by_index=[nf - n, nf - 1])
        mu, Y = mu[::-1], Y[:, ::-1]
        vecs = sla.solve_triangular(Lc, Y, lower=True, trans="T")
        vals = 1.0 / mu
    else:
        try:
            vals, vecs = spla.eigsh(K, k=n, M=M, sigma=0.0, which="LM", tol=0.0)
        except RuntimeError:  # singular K: splu fails
            raise InputError("the supports do not hold the beam: it can move as a rigid body "
                             "(add supports or springs)") from None
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
    # normalise against M exactly
    G = vecs.T @ (M @ vecs)
    lam, U = np.linalg.eigh(0.5 * (G + G.T))
    vecs = vecs @ (U / np.sqrt(lam)) @ U.T
    if vals[0] <= 0:
        raise InputError("the supports do not hold the beam: it can move as a rigid body "
                         "(add supports or springs)")
    return np.sqrt(vals), vecs, K, M


def _rayleigh(beam, mesh, q, coefs):
    """omega_i = sqrt(strain energy / kinetic energy) of the FE modes, with the energies summed
    element by element from the cubic pieces. The eigen-solver's omega carries a round-off of
    ~eps * cond(K) (1e-7..1e-5 on fine meshes); this quotient is second-order in the
    eigenvector error and computed without the large cancelling stiffness entries, so it keeps
    the FE frequencies to ~1e-10."""
    EI, m = _gauss_sections(beam, mesh)
    t = mesh.le[:, None] * _S[None, :]                                  # (ne, ng)
    w = 0.5 * mesh.le[:, None] * _GW[None, :]
    a0, a1, a2, a3 = (coefs[:, j] for j in range(4))                    # (ne, n)
    tt = t[:, :, None]
    curv = 2.0 * a2[:, None, :] + 6.0 * a3[:, None, :] * tt             # (ne, ng, n)
    val = a0[:, None, :] + tt * (a1[:, None, :] + tt * (a2[:, None, :] + tt * a3[:, None, :]))
    U = np.einsum("eg,egn->n", w * EI, curv**2)
    T = np.einsum("eg,egn->n", w * m, val**2)
    for i, j, k in mesh.pair_springs:
        U = U + k * (q[i] - q[j]) ** 2
    for i, k in mesh.ground_springs:
        U = U + k * q[i] ** 2
    return np.sqrt(U / T)


def fe_modes(beam, n_modes: int, max_kh: float = MAX_KH, min_per_segment: int = MIN_PER_SEGMENT,
             max_element_length: float | None = None, elements_per_piece: int = 1) -> BeamModes:
    """First ``n_modes`` modes of ``beam`` by Hermite FE, as :class:`BeamModes` (method "fe").

    The mesh has nodes at every piece boundary, table knot, support and crack; between them
    each stretch gets the most of: ``min_per_segment`` elements, enough for
    ``element length * k <= max_kh`` at the highest mode (k = (m omega^2/EI)^(1/4); 0.1 gives
    frequencies to ~1e-7 relative), ``max_element_length`` (m) if given, and its share of
    ``elements_per_piece``."""
    if not (0 < max_kh <= 2):
        raise InputError(f"max_kh must be in (0, 2], got {max_kh!r}")
    if max_element_length is not None and not (max_element_length > 0):
        raise InputError(f"max_element_length must be > 0 m, got {max_element_length!r}")
    if int(min_per_segment) < 1 or int(elements_per_piece) < 1:
        raise InputError("min_per_segment and elements_per_piece must be >= 1")
    # pass 1: a coarse mesh gives an upper bound of omega_n (conforming FE: Rayleigh-Ritz)
    coarse = _mesh_for(beam, 1.0, 1.0, max(8, n_modes + 2))
    w_c = _solve(beam, coarse, n_modes)[0]
    mesh = _mesh_for(beam, float(w_c[-1]), max_kh, int(min_per_segment), max_element_length,
                     int(elements_per_piece))
    omega, vecs, K, M = _solve(beam, mesh, n_modes)
    q = expand(mesh, vecs)                                       # (n_dof, n)
    de = q[mesh.dofs]                                            # (ne, 4, n)
    # deterministic sign: the first excursion from the left end is upward
    for i in np.flatnonzero(upward_flips(de[:, 0, :])):
        de[:, :, i] *= -1.0
    # cubic in t = x - x0: w = d0 N1 + d1 N2 + d2 N3 + d3 N4 with s = t/le
    le = mesh.le[:, None]
    d0, d1, d2, d3 = de[:, 0], de[:, 1], de[:, 2], de[:, 3]
    a0 = d0
    a1 = d1
    a2 = (-3 * d0 - 2 * le * d1 + 3 * d2 - le * d3) / le**2
    a3 = (2 * d0 + le * d1 - 2 * d2 + le * d3) / le**3
    coefs = np.stack([a0, a1, a2, a3], axis=1)
    omega = _rayleigh(beam, mesh, q, coefs)
    breaks = mesh.nodes
    info = {"n_elements": mesh.n_elem, "n_free_dofs": int(len(mesh.free)), "max_kh": max_kh,
            "max_element_length": max_element_length}
    return BeamModes(omega, beam.length, breaks, coefs, "fe", info, solution=(mesh, K, M, vecs))
