"""Nodes, elements and degrees of freedom shared by the exact and the FE methods.

Nodes sit at the beam ends, piece boundaries, tabulated knots, supports and cracks, plus
subdivision nodes. Each node has a deflection DOF ``w`` and a rotation DOF ``theta``; a
cracked node has two rotations (left and right of the crack) joined by a rotational spring
``EI(x_c) / lambda``. Supports constrain DOFs (pinned: w; fixed: w and theta) or add springs.
Element DOF order: (w_a, theta_a, w_b, theta_b).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Mesh:
    nodes: np.ndarray        # (nn,) x, m
    x0: np.ndarray           # (ne,) element start, m
    le: np.ndarray           # (ne,) element length, m
    piece: np.ndarray        # (ne,) piece index
    xi0: np.ndarray          # (ne,) element start in the piece's local coordinate, m
    dofs: np.ndarray         # (ne, 4) global DOF indices
    n_dof: int
    pair_springs: list       # (dof_i, dof_j, k): k (q_i - q_j)^2 / 2
    ground_springs: list     # (dof, k): k q^2 / 2
    free: np.ndarray         # unconstrained DOFs, ascending

    @property
    def n_elem(self) -> int:
        return len(self.le)


def _stations(beam, extra=()) -> np.ndarray:
    """Where every mesh has a node (m): beam ends, piece boundaries, tabulated knots,
    supports, cracks and ``extra`` positions, merged to 1e-9 L."""
    L = beam.length
    tol = 1e-9 * L
    x0s = beam.piece_starts
    marks = [0.0, L, *x0s]
    for i, p in enumerate(beam.pieces):
        marks.extend(x0s[i] + p.knots())
    marks.extend(beam.supports)
    marks.extend(c.x for c in beam.cracks)
    marks.extend(float(x) for x in extra)
    stations = np.unique(np.asarray(marks, dtype=float))
    keep = np.concatenate([[True], np.diff(stations) > tol])
    stations = stations[keep]
    stations[-1] = L
    return stations


def segments(beam, extra=()) -> list[tuple[int, float, float, float, float]]:
    """The stretches between the stations (:func:`_stations`) a mesh subdivides, as
    ``(piece_index, x_a, x_b, xi_a, xi_b)``: m along the beam and local to the piece."""
    stations = _stations(beam, extra)
    x0s = beam.piece_starts
    a, b = stations[:-1], stations[1:]
    ips = beam._piece_index(0.5 * (a + b))
    return [(int(ip), float(xa), float(xb), float(xa - x0s[ip]), float(xb - x0s[ip]))
            for ip, xa, xb in zip(ips, a, b)]


def count_elements(beam, n_sub, extra=()) -> int:
    """Elements of the mesh :func:`build_mesh` makes with ``n_sub`` (none is built): the
    same segments and the same rule, summed."""
    return sum(max(1, int(n_sub(ip, xa, xb))) for ip, _, _, xa, xb in segments(beam, extra))


def build_mesh(beam, n_sub, extra=(), split=()) -> Mesh:
    """Mesh of ``beam``; ``n_sub(piece_index, xi_a, xi_b) -> int >= 1`` elements per segment.
    ``extra``: more positions (m) to put a node at; ``split``: positions (m, among the nodes)
    whose node gets separate left and right rotation DOFs with no spring between them (a
    hinge, for imposing a kink; cracked nodes are split anyway)."""
    L = beam.length
    x0s = beam.piece_starts
    segs = segments(beam, [*(float(x) for x in extra), *(float(x) for x in split)])

    node_list = [segs[0][1]]
    piece_of: list[int] = []
    xi0: list[float] = []
    for ip, a, b, xa, xb in segs:
        n = max(1, int(n_sub(ip, xa, xb)))
        pts = np.linspace(a, b, n + 1)
        node_list.extend(pts[1:])
        piece_of.extend([ip] * n)
        xi0.extend(pts[:-1] - x0s[ip])
    nodes = np.asarray(node_list)
    nodes[-1] = L

    nn = len(nodes)
    crack_at = {}
    for c in beam.cracks:
        j = int(np.argmin(np.abs(nodes - c.x)))
        crack_at[j] = c
    hinged = {int(np.argmin(np.abs(nodes - float(x)))) for x in split}
    # DOF numbering: per node w, theta_left, [theta_right if cracked]
    w_dof = np.empty(nn, int)
    tl_dof = np.empty(nn, int)
    tr_dof = np.empty(nn, int)
    k = 0
    for j in range(nn):
        w_dof[j] = k
        tl_dof[j] = k + 1
        if j in crack_at or j in hinged:
            tr_dof[j] = k + 2
            k += 3
        else:
            tr_dof[j] = k + 1
            k += 2
    dofs = np.stack([w_dof[:-1], tr_dof[:-1], w_dof[1:], tl_dof[1:]], axis=1)

    pair_springs = []
    for j, c in crack_at.items():
        pair_springs.append((tl_dof[j], tr_dof[j], float(beam.EI(c.x)) / c.flexibility))

    fixed, ground = set(), []
    for s in beam.support_specs:
        j = int(np.argmin(np.abs(nodes - s.x)))
        if s.kind == "pinned":
            fixed.add(w_dof[j])
        elif s.kind == "fixed":
            fixed.update((w_dof[j], tl_dof[j], tr_dof[j]))
        else:
            ground.append((w_dof[j], s.k))
            if s.k_rot:
                ground.append((tl_dof[j], s.k_rot))
    free = np.array(sorted(set(range(k)) - fixed), dtype=int)
    x0 = nodes[:-1]
    return Mesh(nodes, x0, np.diff(nodes), np.asarray(piece_of), np.asarray(xi0), dofs, k,
                pair_springs, ground, free)


def assemble_dense(mesh: Mesh, ke: np.ndarray, springs: bool = True) -> np.ndarray:
    """Global (n_dof, n_dof) matrix from element matrices ``ke`` (ne, 4, 4), plus the crack
    and support springs when ``springs``."""
    A = np.zeros((mesh.n_dof, mesh.n_dof))
    rows = np.repeat(mesh.dofs, 4, axis=1)
    cols = np.tile(mesh.dofs, (1, 4))
    np.add.at(A, (rows.ravel(), cols.ravel()), ke.reshape(len(ke), 16).ravel())
    if springs:
        add_springs(mesh, A)
    return A


def add_springs(mesh: Mesh, A) -> None:
    for i, j, k in mesh.pair_springs:
        A[i, i] += k
        A[j, j] += k
        A[i, j] -= k
        A[j, i] -= k
    for i, k in mesh.ground_springs:
        A[i, i] += k


def expand(mesh: Mesh, q_free: np.ndarray) -> np.ndarray:
    """Full DOF vectors (n_dof, ...) from reduced ones (n_free, ...), zeros where constrained."""
    out = np.zeros((mesh.n_dof,) + q_free.shape[1:])
    out[mesh.free] = q_free
    return out
