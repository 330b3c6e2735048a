"""The ground truth as a timeline of damage states, for scoring.

Today a run has one state: the latched ``/vbi/ground_truth`` (or the bag's custom data). A
run whose damage changes (issue 15) re-publishes the ground truth at each change: every
message is a state that holds from its effective time until the next one. The effective time
is the message's ``t_effective_s`` (sim s) if it has one, else its log time minus the sim
epoch (headless bags log at the sim stamp; record live with ``use_sim_time``). The first
state holds from the start of the record. A state is damaged if its ``damaged`` is true (or,
without that key, if it lists cracks); its identity is its ``damage_state`` index if given,
else its crack list.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from vbi_ros.errors import BagError

__all__ = ["TRUTH_TOPIC", "TruthState", "Onset", "TruthTimeline"]

TRUTH_TOPIC = "/vbi/ground_truth"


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

    def __init__(self, states: list[TruthState]):
        if not states:
            raise BagError("no ground truth (/vbi/ground_truth or vbi_ros.ground_truth)")
        self.states = sorted(states, key=lambda s: s.t_from)

    @classmethod
    def from_dicts(cls, items) -> TruthTimeline:
        """From ``[(t_effective or None, ground-truth dict), ...]``."""
        states = []
        for i, (t, gt) in enumerate(items):
            t = -math.inf if i == 0 else float(gt.get("t_effective_s", t))
            states.append(_state(t, gt))
        return cls(states)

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
        return cls.from_dicts(items)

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
