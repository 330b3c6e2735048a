"""Monitor settings suited to a scenario (``vbi-ros demo SCENARIO --monitor``).

The pipeline's windows and training must fit the run: training must end before the first
damage onset (else it learns the damaged bridge as the reference) and leave monitored intact
time. Named presets carry settings chosen for them; any other scenario gets 120 s windows
every 30 s with as many training windows as fit in 80 % of the time before the onset (or of
the run, without damage). ``overrides`` (``NAME=VALUE``, MonitorConfig fields) come last and
are checked the same way. The temperature topic is the scenario's first temperature sensor
(``/vbi/bridge/temperature/<id>``), none without one.
"""
from __future__ import annotations

import dataclasses
import math

from vbi_ros.bags.bindings import binding
from vbi_ros.bags.contract import load_contract
from vbi_ros.errors import ConfigError
from vbi_ros.shm.config import MonitorConfig

__all__ = ["GENERIC", "PRESETS", "TRAINING_SHARE", "MonitorSetup", "monitor_setup", "onset_of"]

#: settings per preset name (MonitorConfig fields; the rest are its defaults)
PRESETS: dict[str, dict] = {
    # 1 h, crack at 1200 s: training 120 + 29 x 30 = 990 s, 7 intact monitored windows;
    # alpha 1 % per window: 0.074 false alarms per intact hour (benchmarks/bench_shm_false_alarms.py)
    "monitoring-hour": {"window_s": 120.0, "step_s": 30.0, "training_windows": 30},
    # 24 h from 00:00, crack at 12:00: training 600 + 479 x 60 s = 8.15 h (the night and
    # morning: a temperature range to regress on), then ~3.9 h of intact monitoring; 951
    # monitored windows a day: alpha 1e-4 per window gives ~0.015 false alarms per day
    # (1e-3: 0.085, 1e-2: 1.1; benchmarks/bench_shm_false_alarms.py)
    "monitoring-day": {"window_s": 600.0, "step_s": 60.0, "training_windows": 480,
                       "false_alarm_rate": 1e-4},
}
GENERIC = {"window_s": 120.0, "step_s": 30.0}
TRAINING_SHARE = 0.8


@dataclasses.dataclass(frozen=True)
class MonitorSetup:
    config: MonitorConfig
    temperature_topic: str | None
    sensors: tuple                 # accelerometer ids of the scenario
    onset_s: float | None          # first damage onset (sim s), None: intact run
    training_end_s: float          # sim s at which the training period ends
    source: str                    # "preset <name>" | "derived"


def onset_of(scenario) -> float | None:
    """Sim time (s) of the first damage onset of a scenario's damage timeline (None: none;
    a scenario with static cracks is damaged from the start: 0)."""
    dmg = getattr(scenario, "damage", None)
    if dmg is not None and dmg.cracks:
        return float(min(c.times[0] for c in dmg.cracks))
    return 0.0 if scenario.cracks else None


def _parse(overrides) -> dict:
    names = MonitorConfig.names()
    types = {f.name: f.type for f in dataclasses.fields(MonitorConfig)}
    out = {}
    for item in overrides or ():
        name, sep, value = str(item).partition("=")
        name = name.strip()
        if not sep or name not in names:
            raise ConfigError(f"--monitor-set {item!r}: expected NAME=VALUE with NAME one of "
                              f"{', '.join(names)}")
        try:
            out[name] = int(value) if types[name] == "int" else float(value)
        except ValueError:
            raise ConfigError(f"--monitor-set {item!r}: {value!r} is not "
                              f"{'an integer' if types[name] == 'int' else 'a number'}") from None
    return out


def monitor_setup(scenario, preset: str | None = None, overrides=()) -> MonitorSetup:
    """The monitor configuration for ``scenario`` (loaded; ``preset`` its name as given).

    Raises:
        ConfigError: a bad override, no accelerometer, or training that does not end before
            the onset (or the run's end).
    """
    onset = onset_of(scenario)
    if onset == 0.0:
        raise ConfigError(f"scenario {scenario.name!r} is damaged from the start: the monitor "
                          "would train on the damaged bridge; use a damage timeline "
                          "(damage.cracks) or an intact scenario")
    try:
        duration = float(scenario.solver.duration)
    except (TypeError, ValueError):
        raise ConfigError(f"scenario {scenario.name!r} has no fixed solver.duration (it ends "
                          "after its vehicles): the monitor needs a long run (e.g. "
                          "monitoring-hour, monitoring-day)") from None
    avail = min(onset, duration) if onset is not None else duration
    name = preset if preset in PRESETS else scenario.name if scenario.name in PRESETS else None
    if name is not None:
        values, source = dict(PRESETS[name]), f"preset {name}"
    else:
        values, source = dict(GENERIC), "derived"
        fit = math.floor((TRAINING_SHARE * avail - values["window_s"]) / values["step_s"]) + 1
        values["training_windows"] = max(fit, 3)
    values.update(_parse(overrides))
    config = MonitorConfig(**values)
    end = config.window_s + (config.training_windows - 1) * config.step_s
    if end >= avail:
        what = f"the damage onset at {onset:g} s" if onset is not None and onset < duration \
            else f"the end of the run ({duration:g} s)"
        raise ConfigError(f"the monitor's training ({config.training_windows} windows of "
                          f"{config.window_s:g} s every {config.step_s:g} s) ends at {end:g} s, "
                          f"not before {what}; lower training_windows, window_s or step_s "
                          "(--monitor-set)")
    accels = tuple(s.id for s in scenario.sensors if s.type == "accelerometer")
    if not accels:
        raise ConfigError(f"scenario {scenario.name!r} has no accelerometer to monitor")
    temps = [s.id for s in scenario.sensors if s.type == "temperature"]
    topic = None
    if temps:
        spec = load_contract().topics[binding("temperature").topic]
        topic = spec.name_for(sensor_id=temps[0])
    return MonitorSetup(config, topic, accels, onset, end, source)
