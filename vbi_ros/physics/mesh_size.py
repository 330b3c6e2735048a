"""How fine the meshes of the two modal methods are: the sizing rules, in one place, for the
methods that build the meshes (:mod:`vbi_ros.physics.exact`, :mod:`vbi_ros.physics.fe`) and
for whoever must know their size before any solve (the resource budget). numpy only, so asking
costs no import of the modal solvers.

A mesh has a node at every station (beam ends, piece boundaries, tabulated knots, supports,
cracks: :func:`vbi_ros.physics._mesh.segments`); each rule says how many elements one segment
between two stations gets.
"""
from __future__ import annotations

import math

from vbi_ros.physics._mesh import count_elements

__all__ = ["KL_CC1", "SAFETY", "MAX_KH", "MIN_PER_SEGMENT", "initial_cap", "member_rule", "member_count",
           "element_rule", "element_count"]

#: first clamped-clamped frequency parameter of a uniform beam (k L = 4.730...)
KL_CC1 = 4.730040744862704
#: exact method: every member's lowest clamped-clamped frequency exceeds SAFETY * omega_cap
SAFETY = 1.5
#: FE defaults: element length * k at the highest mode, and the fewest elements per segment
MAX_KH = 0.1
MIN_PER_SEGMENT = 2


def initial_cap(beam, n: int) -> float:
    """The first frequency cap (rad/s) the exact method tries for ``n`` modes:
    ``((n + 1) pi / L)^2 sqrt(EI_max / m_min)``, the (n+1)-th frequency of a simply
    supported span of the stiffest, lightest section."""
    bounds = [p.bounds(0.0, p.length) for p in beam.pieces]
    ei_max = max(b[1] for b in bounds)
    m_min = min(b[2] for b in bounds)
    return ((n + 1) * math.pi / beam.length) ** 2 * math.sqrt(ei_max / m_min)


def member_rule(beam, omega_cap: float, safety: float = SAFETY):
    """Exact method: ``n_sub(piece, xi_a, xi_b)``, the members of one segment, each no
    longer than ``k1 (EI_min / m_max)^(1/4) / sqrt(safety omega_cap)`` (k1 = 4.730)."""
    def n_sub(ip, xa, xb):
        ei_min, _, _, m_max = beam.pieces[ip].bounds(xa, xb)
        le_max = KL_CC1 * (ei_min / m_max) ** 0.25 / math.sqrt(safety * omega_cap)
        return math.ceil((xb - xa) / le_max * (1 + 1e-12))
    return n_sub


def member_count(beam, omega_cap: float, safety: float = SAFETY) -> int:
    """Members of the exact method's mesh valid up to ``omega_cap`` (rad/s), counted by its
    rule without building it."""
    return count_elements(beam, member_rule(beam, float(omega_cap), safety))


def element_rule(beam, omega_max: float, max_kh: float = MAX_KH,
                 min_per_segment: int = MIN_PER_SEGMENT, max_element_length=None,
                 elements_per_piece: int = 1):
    """FE method: ``n_sub(piece, xi_a, xi_b)``, the elements of one segment: the most of
    ``min_per_segment``, enough for ``element length * k <= max_kh`` at ``omega_max``
    (k = (m omega^2 / EI)^(1/4)), ``max_element_length`` (m) if given, and the segment's share
    of ``elements_per_piece``."""
    def n_sub(ip, xa, xb):
        piece = beam.pieces[ip]
        ei_min, _, _, m_max = piece.bounds(xa, xb)
        k = (m_max * omega_max**2 / ei_min) ** 0.25
        n = max(min_per_segment, math.ceil((xb - xa) * k / max_kh),
                math.ceil(elements_per_piece * (xb - xa) / piece.length - 1e-9))
        if max_element_length is not None:
            n = max(n, math.ceil((xb - xa) / max_element_length - 1e-9))
        return n
    return n_sub


def element_count(beam, omega_max: float, max_kh: float = MAX_KH,
                  min_per_segment: int = MIN_PER_SEGMENT,
                  max_element_length: float | None = None, elements_per_piece: int = 1) -> int:
    """Elements of the FE mesh for modes up to ``omega_max`` (rad/s), counted by its rule
    without building it. :func:`vbi_ros.physics.fe.fe_modes` takes ``omega_max`` from a
    coarse first pass; :func:`initial_cap` gives the order of the mesh before any solve."""
    return count_elements(beam, element_rule(beam, float(omega_max), max_kh,
                                             int(min_per_segment), max_element_length,
                                             int(elements_per_piece)))
