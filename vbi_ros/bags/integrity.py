"""What a bag says about its own completeness (custom data written by the recorder and by
``bag recover``), as lines for ``vbi-ros bag info``.

- ``vbi_ros.recording`` (recorder node): JSON ``{"lost": {topic: n}, "published": {...},
  "recorded": {...}, "dds_lost": {...}, "verified": bool}`` -- the sim node's own per-topic
  counts compared with what was written.
- ``vbi_ros.recovery`` (``bag recover``): JSON per file ``{status, kept_messages,
  bad_chunks, lost_bytes, lost_messages, ...}``.
"""
from __future__ import annotations

import json

__all__ = ["RECORDING_KEY", "RECOVERY_KEY", "completeness_lines"]

RECORDING_KEY = "vbi_ros.recording"
RECOVERY_KEY = "vbi_ros.recovery"


def _json(custom: dict, key: str):
    try:
        value = json.loads(custom.get(key) or "null")
    except (TypeError, ValueError):
        return None
    return value if isinstance(value, dict) else None


def completeness_lines(custom: dict) -> list[str]:
    """``Completeness:`` lines (empty when the bag says nothing about it: headless bags)."""
    out = []
    rec = _json(custom, RECORDING_KEY)
    if rec is not None:
        lost = rec.get("lost") if isinstance(rec.get("lost"), dict) else {}
        lost = {str(t): n for t, n in lost.items() if isinstance(n, int) and n > 0}
        if lost:
            out.append(f"Completeness:      LOST {sum(lost.values())} messages while recording: "
                       + ", ".join(f"{t} {n}" for t, n in sorted(lost.items())))
        elif rec.get("verified"):
            out.append("Completeness:      every message the sim node published on the "
                       "recorded topics was recorded (checked against its counts)")
        else:
            out.append("Completeness:      not verified (the sim node's final counts did not "
                       "reach the recorder)")
    recovery = _json(custom, RECOVERY_KEY)
    if recovery is not None:
        head = "Recovered:         "
        for name, r in sorted(recovery.items()):
            if not isinstance(r, dict):
                continue
            lost_m = r.get("lost_messages")
            bits = [f"{r.get('status')}", f"kept {r.get('kept_messages')} messages"]
            if r.get("bad_chunks"):
                bits.append(f"{r['bad_chunks']} bad chunk(s)")
            if r.get("lost_bytes"):
                bits.append(f"{r['lost_bytes']} bytes lost")
            if lost_m:
                bits.append(f"{lost_m} messages lost")
            out.append(f"{head}{name}: " + ", ".join(bits))
            head = "                   "
    return out
