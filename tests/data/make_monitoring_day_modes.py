"""Regenerate ``monitoring_day_modes.json.gz``: the reference pipeline's identified modes of
the two monitoring days, for tests/shm/test_day_rescore.py.

The file holds, per day (``damaged``: ``vbi-ros simulate monitoring-day``; ``intact``: the
same with ``--set damage=null``), every window's ``/vbi/shm/modes`` message as the monitor
published it (t_start, t_end, modes [frequency_hz, damping_ratio, shape], temperature_c,
vibration_log10; track, mac and state dropped: re-scoring recomputes them), so the stages
after identification can be re-run in seconds instead of a day's half hour of SSI.

Run (after ``benchmarks/bench_shm_acceptance.py monitoring-day --bags D I --out OUT``):
``.venv/bin/python tests/data/make_monitoring_day_modes.py OUT``
"""
from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path

from vbi_ros.bags import load

KEEP = ("t_start", "t_end", "temperature_c", "vibration_log10")


def day(monitor_bag: Path) -> list[dict]:
    out = []
    for text in load(monitor_bag).topics["/vbi/shm/modes"].messages:
        d = json.loads(text)
        out.append({**{k: d[k] for k in KEEP},
                    "modes": [{k: m[k] for k in ("frequency_hz", "damping_ratio", "shape")}
                              for m in d["modes"]]})
    return out


def main(acceptance_out: str) -> None:
    root = Path(acceptance_out)
    data = {label: day(root / f"{label}_monitor" / "monitor") for label in ("damaged", "intact")}
    dest = Path(__file__).with_name("monitoring_day_modes.json.gz")
    text = json.dumps(data, separators=(",", ":")).encode()
    with gzip.GzipFile(dest, "wb", compresslevel=9, mtime=0) as fh:   # the same bytes again
        fh.write(text)
    print(f"wrote {dest}: {', '.join(f'{k} {len(v)} windows' for k, v in data.items())}")


if __name__ == "__main__":
    main(sys.argv[1])
