"""The ground truth as a timeline of damage states, for scoring.

Today a run has one state: the latched ``/vbi/ground_truth`` (or the bag's custom data). A
run whose damage changes (issue 15) re-publishes the ground truth at each change: every
message is a state that holds from its effective time until the next one. The effective time
is the message's ``t_effective_s`` (sim s) if it has one, else its log time minus the sim
epoch (headless bags log at the sim stamp; record live with ``use_sim_time``). The first
state holds from the start of the record. A state is damaged if its ``damaged`` is true (or,
without that key, if it lists cracks); its identity is its ``damage_state`` index if given,
else its crack list.

With an environment (issue 15) the state's frequencies are at the reference temperature and
every natural frequency at time t is ``sqrt(E(T(t))/E_ref)`` times them; the ratio E/E_ref is
the ``vector.z`` of ``/vbi/ground_truth/state`` (sampled at the scenario's truth_rate). The
truth of a window [t0, t1) is then the state's frequencies times the mean of sqrt(E/E_ref)
over the state samples stamped in the window (the one nearest the window's middle if none
is); without that stream the scale is 1.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import BagError

__all__ = ["TRUTH_TOPIC", "TruthState", "Onset", "TruthTimeline"]

TRUTH_TOPIC = "/vbi/ground_truth"
STATE_TOPIC = "/vbi/ground_truth/state"


@dataclass(frozen=True)
class TruthState:
    """One ground-truth state, in force from ``t_from`` (sim s; -inf for the first)."""

    t_from: float
    frequencies_hz: np.ndarray     # damaged (= actual) frequencies, ascending
    cracks: tuple                  # crack x positions (m)
    damaged: bool
    key: str                       # identity of the damage state


@dataclass(frozen=True)
class Onset:
    """A change into a (new) damaged state at sim time ``t``."""

    t: float
    state: int                     # index into TruthTimeline.states
    from_start: bool               # damaged from the start of the record


class TruthTimeline:
    """Ground-truth states in time order."""

    def __init__(self, states: list[TruthState], e_ratio=None):
        """``e_ratio``: optional ``(t, E/E_ref)`` arrays (sim s, -), the stiffness ratio of
        the environment over time; frequencies scale with its square root."""
        if not states:
            raise BagError("no ground truth (/vbi/ground_truth or vbi_ros.ground_truth)")
        self.states = sorted(states, key=lambda s: s.t_from)
        if e_ratio is None:
            self.ratio_t, self.ratio = np.zeros(0), np.zeros(0)
        else:
            t, r = (np.asarray(a, dtype=float) for a in e_ratio)
            if t.shape != r.shape or t.ndim != 1:
                raise ValueError("e_ratio: two 1-D arrays of the same length")
            if np.any(~np.isfinite(r)) or np.any(r <= 0):
                raise BagError(f"{STATE_TOPIC}: E/E_ref (vector.z) must be finite and > 0")
            order = np.argsort(t, kind="stable")
            self.ratio_t, self.ratio = t[order], r[order]

    @classmethod
    def from_dicts(cls, items, e_ratio=None) -> TruthTimeline:
        """From ``[(t_effective or None, ground-truth dict), ...]`` (and ``e_ratio``, see
        the constructor)."""
        states = []
        for i, (t, gt) in enumerate(items):
            t = -math.inf if i == 0 else float(gt.get("t_effective_s", t))
            states.append(_state(t, gt))
        return cls(states, e_ratio)

    @classmethod
    def from_bag(cls, bag) -> TruthTimeline:
        """From a loaded bag: every ``/vbi/ground_truth`` message, else the custom data."""
        s = bag.topics.get(TRUTH_TOPIC)
        items = []
        if s is not None and s.messages:
            for text, log in zip(s.messages, s.log_time):
                try:
                    gt = json.loads(text)
                except ValueError:
                    raise BagError(f"{bag.path}: a {TRUTH_TOPIC} message is not JSON") from None
                items.append((float(log) / 1e9 - bag.sim_epoch, gt))
        elif bag.ground_truth and "frequencies_damaged_hz" in bag.ground_truth:
            items.append((None, bag.ground_truth))
        if not items:
            raise BagError(f"{bag.path}: no ground truth ({TRUTH_TOPIC} or the custom data "
                           "vbi_ros.ground_truth); score a bag recorded beside a simulation, "
                           "or pass the simulation bag with --truth")
        st = bag.topics.get(STATE_TOPIC)
        e_ratio = None
        if st is not None and len(st):
            e_ratio = (np.asarray(st.t, dtype=float), np.asarray(st.fields["vector"])[:, 2])
        return cls.from_dicts(items, e_ratio)

    def scale_over(self, t0: float, t1: float) -> float:
        """Mean of sqrt(E/E_ref) over the state samples in [t0, t1) (nearest the middle if
        none; 1 without an E-ratio stream): the factor on the state's frequencies."""
        if not len(self.ratio):
            return 1.0
        i0, i1 = np.searchsorted(self.ratio_t, [t0, t1], side="left")
        if i1 > i0:
            return float(np.mean(np.sqrt(self.ratio[i0:i1])))
        k = int(np.argmin(np.abs(self.ratio_t - 0.5 * (t0 + t1))))
        return float(np.sqrt(self.ratio[k]))

    def frequencies_over(self, t0: float, t1: float) -> np.ndarray:
        """Truth frequencies (Hz) of a window [t0, t1): those of the state in force at t0
        times :meth:`scale_over` (temperature and damage both followed)."""
        return self.at(t0).frequencies_hz * self.scale_over(t0, t1)

    def index_at(self, t: float) -> int:
        """Index of the state in force at sim time ``t``."""
        starts = [s.t_from for s in self.states]
        return max(0, int(np.searchsorted(starts, t, side="right")) - 1)

    def at(self, t: float) -> TruthState:
        return self.states[self.index_at(t)]

    def change_in(self, t0: float, t1: float) -> bool:
        """Whether a state starts strictly inside (t0, t1) (a window [t0, t1) then mixes two)."""
        return any(t0 < s.t_from < t1 for s in self.states)

    def onsets(self) -> list[Onset]:
        """Every change into a damaged state differing from the previous one."""
        out = []
        prev = None
        for i, s in enumerate(self.states):
            if s.damaged and (prev is None or s.key != prev.key):
                out.append(Onset(s.t_from, i, prev is None))
            prev = s
        return out


def _state(t: float, gt: dict) -> TruthState:
    try:
        freqs = np.asarray(gt["frequencies_damaged_hz"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise BagError("a ground-truth message has no frequencies_damaged_hz list") from None
    cracks = tuple(float(c["x"]) for c in gt.get("cracks", []) or [])
    damaged = bool(gt["damaged"]) if "damaged" in gt else bool(cracks)
    key = str(gt["damage_state"]) if "damage_state" in gt else json.dumps(
        sorted([c.get("x"), c.get("depth"), c.get("flexibility")] for c in gt.get("cracks", [])))
    return TruthState(t, np.sort(freqs), cracks, damaged, key)
