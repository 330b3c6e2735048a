"""The sample bags in ``bags/samples/``: the seed's three examples, intact and with three
cracks, written headless (zstd) from the shipped scenarios. ``vbi-ros bag samples``
regenerates them; the data are deterministic (seeded), so a regeneration is byte-identical in
message data."""
from __future__ import annotations

import shutil
from pathlib import Path

from vbi_ros.bags.headless import write_bag

__all__ = ["SAMPLES", "DEFAULT_DIR", "write_samples", "markdown_table"]

#: bag name -> scenario preset
SAMPLES = {
    "ex1_intact": "paper-ex1-intact",
    "ex1_3cracks": "paper-ex1-3cracks",
    "ex2_intact": "paper-ex2-intact",
    "ex2_3cracks": "paper-ex2-3cracks",
    "ex3_intact": "paper-ex3-intact",
    "ex3_3cracks": "paper-ex3-3cracks",
}

DEFAULT_DIR = Path("bags") / "samples"


def write_samples(out_dir=DEFAULT_DIR, names=None, *, replace: bool = False) -> dict[str, Path]:
    """Write the sample bags under ``out_dir`` (each ``out_dir/<name>``); returns the paths."""
    from vbi_ros.sim.simulation import Simulation

    out_dir = Path(out_dir)
    out = {}
    for name in names or SAMPLES:
        path = out_dir / name
        if path.exists():
            if not replace:
                raise FileExistsError(f"{path}: exists (use --replace)")
            shutil.rmtree(path)
        write_bag(Simulation.load(SAMPLES[name]), path, compression="zstd_small", progress=False)
        out[name] = path
    return out


def markdown_table(out_dir=DEFAULT_DIR) -> str:
    """The README table of the sample bags: scenario, topics, duration, size, damage."""
    from vbi_ros.bags.info import bag_info

    rows = ["| bag | scenario | topics | messages | duration (s) | size (kB) | damage |",
            "|---|---|---|---|---|---|---|"]
    for name, scenario in SAMPLES.items():
        path = Path(out_dir) / name
        info = bag_info(path)
        cracks = info["ground_truth"].get("cracks") or []
        damage = "intact" if not cracks else "; ".join(
            f"x = {c['x']:g} m, {c['depth']:g} m deep (lambda {c['flexibility']:.3g} m)"
            for c in cracks)
        size = sum(p.stat().st_size for p in path.iterdir()) / 1024
        rows.append(f"| `{path.as_posix()}` | `{scenario}` | {len(info['topics'])} | "
                    f"{info['message_count']} | {info['duration_ns'] / 1e9:.2f} | {size:.0f} | "
                    f"{damage} |")
    return "\n".join(rows) + "\n"
