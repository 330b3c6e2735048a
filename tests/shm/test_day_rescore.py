"""The monitoring-day acceptance, re-scored: the reference pipeline's modes of the two
simulated days (tests/data/monitoring_day_modes.json.gz, made by the monitor on the day
bags: see tests/data/make_monitoring_day_modes.py) through the stages after identification
with the day preset's settings.

Expected (docs/shm.md, "Acceptance runs (monitoring-day)"): the intact day raises no alarm
in its 15.8 h of monitoring; the damaged day none before the crack appears at 12:00, and the
alarm within the 0.3 m state (13:00-14:00; the 0.2 m state is below what 600 s windows can
resolve, D = 1.9 per window against the limit's 6.0). Without the vibration covariate the
intact day alarms in the afternoon: the covariate is what removes the traffic effect."""
from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from vbi_ros.shm.alarm import ALARM
from vbi_ros.shm.config import MonitorConfig
from vbi_ros.shm.messages import identified_window
from vbi_ros.shm.pipeline import MonitorPipeline
from vbi_ros.shm.presets import PRESETS

pytestmark = pytest.mark.slow

DATA = Path(__file__).resolve().parents[1] / "data" / "monitoring_day_modes.json.gz"
ONSET = 43200.0           # the crack appears (0.2 m)
SECOND = 46800.0          # the 0.3 m state
SENSORS = ["span1_accel", "span2_accel", "span3_accel"]


@pytest.fixture(scope="module")
def days():
    with gzip.open(DATA, "rt") as fh:
        return json.load(fh)


def _rescore(windows, vibration=True):
    pipe = MonitorPipeline(SENSORS, MonitorConfig(**PRESETS["monitoring-day"]))
    out = []
    for k, w in enumerate(windows):
        t0, t1, modes, (temp, vib) = identified_window(w)
        out.append(pipe.process_identified(k, t0, t1, modes, (temp, vib if vibration
                                                              else np.nan)))
    return out


def _alarms(results) -> list[float]:
    """Sim times at which an alarm was raised."""
    return [r.t_end for i, r in enumerate(results)
            if r.state == ALARM and (i == 0 or results[i - 1].state != ALARM)]


def test_the_intact_day_raises_no_alarm(days):
    res = _rescore(days["intact"])
    monitored = [r for r in res if r.state != "training"]
    assert len(res) == 1431 and len(monitored) == 951
    assert _alarms(res) == []


def test_the_damaged_day_alarms_after_the_onset_and_not_before(days):
    res = _rescore(days["damaged"])
    raised = _alarms(res)
    assert raised, "no alarm"
    assert not any(r.exceeded for r in res if r.t_end <= ONSET)   # not even one window
    assert ONSET < raised[0] <= SECOND + 3600.0
    assert all(r.state == ALARM for r in res if r.t_end >= 20 * 3600.0)   # 0.8 m: stays


def test_without_the_vibration_covariate_the_intact_day_alarms(days):
    assert _alarms(_rescore(days["intact"], vibration=False))
