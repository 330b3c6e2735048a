"""The sensor kinds (sim/kinds.py), their bindings (bags/bindings.py), the scenario's sensor
types and the topic contract agree: adding a sensor kind is one scenario model, one kind, one
binding, one contract entry (docs/DESIGN.md), and these tests fail while one is missing."""
import dataclasses
import typing

import numpy as np
import pytest

from vbi_ros.bags import bindings, contract, streams
from vbi_ros.bags.cdr import LAYOUTS, FixedEncoder
from vbi_ros.bags.contract import load_contract
from vbi_ros.sim import kinds
from vbi_ros.sim import scenario as sc


def _scenario_models() -> dict:
    """scenario sensor type -> its pydantic model, from the scenario's ``Sensor`` union."""
    union = typing.get_args(sc.Sensor)[0]
    out = {}
    for model in typing.get_args(union):
        (literal,) = typing.get_args(model.model_fields["type"].annotation)
        out[literal] = model
    return out


def test_the_registry_the_bindings_and_the_scenario_name_the_same_kinds():
    models = _scenario_models()
    assert list(kinds.KINDS) == list(models), "kinds.py vs the scenario's Sensor union"
    assert set(bindings.BINDINGS) == set(kinds.KINDS), "bindings.py vs kinds.py"
    for t, k in kinds.KINDS.items():
        assert k.type == t and bindings.BINDINGS[t].kind == t


@pytest.mark.parametrize("sensor_type", list(kinds.KINDS))
def test_a_kind_is_mounted_where_its_scenario_model_says(sensor_type):
    k, fields = kinds.kind(sensor_type), _scenario_models()[sensor_type].model_fields
    assert k.mount in (kinds.BRIDGE, kinds.VEHICLE)
    assert ("x" in fields) == (k.mount == kinds.BRIDGE)
    assert ("vehicle" in fields) == (k.mount == kinds.VEHICLE)
    assert k.unit and k.label and k.measures
    if k.mount == kinds.BRIDGE:
        assert k.color.startswith("#") and len(k.color) == 7
    assert (k.check is None) or callable(k.check)
    assert k.static_response in (None, "deflection", "curvature")


def test_every_sensor_topic_of_the_contract_has_exactly_one_binding():
    c = load_contract()
    sensor_topics = {key for key, t in c.topics.items()
                     if t.name.startswith(("/vbi/bridge/", "/vbi/vehicle/"))}
    bound = [b.topic for b in bindings.BINDINGS.values()]
    assert sorted(bound) == sorted(sensor_topics)


def _written_ok(topic: contract.TopicSpec, path: str) -> bool:
    """``path`` is a field the contract describes (not a constant), or a group whose
    components it describes."""
    fields = {f.path: f for f in topic.fields}
    if path in fields:
        return fields[path].const is None
    comps = [f for p, f in fields.items() if p.startswith(path + ".")]
    return bool(comps) and any(f.const is None for f in comps)


@pytest.mark.parametrize("sensor_type", list(kinds.KINDS))
def test_a_binding_writes_fields_of_its_contract_topic(sensor_type):
    b, k = bindings.binding(sensor_type), kinds.kind(sensor_type)
    topic = load_contract().topics[b.topic]
    assert topic.type in LAYOUTS, f"{topic.type}: no fixed CDR layout (bags/cdr.py)"
    assert topic.primary is not None
    enc = FixedEncoder(topic.type, strings={"header.frame_id": "f"} if "{" in (
        topic.frame_id or "") else None)
    if b.encode is not None:
        paths = b.writes
        assert b.decode is not None and paths
    else:
        paths = b.paths(topic)
        assert paths[0] == topic.primary.path   # the first channel is the contract's main value
        if not b.per_channel:
            assert len(paths) == len(k.channels), "one field per channel"
    for path in paths:
        assert _written_ok(topic, path), f"{b.topic} has no (non-constant) field {path}"
        enc._resolve(path)   # and the CDR layout has it
    dims = len(k.channels) if k.channels else 4
    for key in b.covariance(np.full(dims, 0.5)):
        enc._resolve(key)
    # the placeholders name the topic completely
    spec = {"axle": 0}
    for _, ph, _ in b.streams("S1", "v1", spec, ("w1", "w2") if b.per_channel else ()):
        assert set(ph) == set(topic.placeholders)
        topic.name_for(**ph)
    assert k.message_bytes >= enc.size   # the budget's bytes per message cover the payload
    assert b.per_channel == (k.channels is None)


def _strain_contract(primary: str):
    """The contract with the strain topic's main value moved to ``primary``."""
    c = load_contract()
    t = c.topics["bridge_strain"]
    fields = tuple(dataclasses.replace(f, primary=f.path == primary,
                                       const=None if f.path == primary else
                                       (0.0 if f.path.startswith("vector.") else f.const))
                   for f in t.fields)
    topics = dict(c.topics, bridge_strain=dataclasses.replace(t, fields=fields))
    return dataclasses.replace(c, topics=topics)


def test_the_writer_and_the_reader_follow_the_contracts_primary_field(tmp_path, monkeypatch):
    """Edit the contract alone (strain on vector.y): the stream encoder writes vector.y, the
    reader reads it back, vector.x stays 0."""
    from vbi_ros.bags import reader
    from vbi_ros.bags.headless import write_bag
    from vbi_ros.sim.simulation import Simulation
    edited = _strain_contract("vector.y")
    for mod in (streams, reader, bindings):
        monkeypatch.setattr(mod, "load_contract", lambda path=None: edited)
    sim = Simulation.load(None, overrides=["solver.duration=0.05", "output.marker_rate=20",
                                           "sensors=[{type: strain_gauge, id: s1, x: 10, "
                                           "rate: 100, bias: 1.0e-6}]"])
    write_bag(sim, tmp_path / "bag", markers=False)
    data = reader.load(tmp_path / "bag")
    ser = data.sensors("bridge_strain")["s1"]
    sim.reset()
    b = sim.advance(sim.n_steps)
    np.testing.assert_array_equal(ser["vector.y"], b.sensors["s1"].measured[:, 0])
    np.testing.assert_array_equal(ser.value, ser["vector.y"])
    assert np.all(ser["vector.x"] == 0.0) and np.any(ser["vector.y"] != 0.0)


def test_an_unknown_type_is_named_with_the_known_ones():
    with pytest.raises(ValueError, match="unknown sensor type 'inclinometer'; known: "
                                         "accelerometer"):
        kinds.kind("inclinometer")
    with pytest.raises(ValueError, match="no binding for sensor type 'inclinometer'"):
        bindings.binding("inclinometer")
    with pytest.raises(ValueError, match="registered already"):
        kinds.register(kinds.KINDS["accelerometer"])


@pytest.mark.parametrize("module", ["vbi_ros.bags.bindings", "vbi_ros.sim.scenario"])
def test_a_kind_without_its_binding_or_scenario_model_fails_at_import(module):
    """Register an 'inclinometer' kind only: importing the bindings (or the scenario models)
    then fails, naming what is missing."""
    import subprocess
    import sys
    code = ("import dataclasses\nfrom vbi_ros.sim import kinds\n"
            "kinds.register(dataclasses.replace(kinds.KINDS['accelerometer'], "
            "type='inclinometer'))\n"
            f"import {module}\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode != 0
    last = res.stderr.strip().splitlines()[-1]
    assert last.startswith("RuntimeError") and "inclinometer" in last, res.stderr


@pytest.mark.parametrize("sensor_type", list(kinds.KINDS))
def test_a_covariance_is_nonzero_only_where_the_contract_says(sensor_type):
    """A contract field ``name[i]`` (e.g. ``linear_acceleration_covariance[8]``: "all other
    entries 0") means the binding writes the variance at index i and zero elsewhere."""
    b, k = bindings.binding(sensor_type), kinds.kind(sensor_type)
    topic = load_contract().topics[b.topic]
    dims = len(k.channels) if k.channels else 4
    for key, value in b.covariance(np.full(dims, 0.5)).items():
        indexed = {int(f.path[len(key) + 1:-1]) for f in topic.fields
                   if f.path.startswith(key + "[") and f.const is None}
        if not indexed or any(f.path == key for f in topic.fields):
            continue   # the whole array is described (e.g. "diag = noise variance")
        assert set(np.flatnonzero(np.asarray(value, dtype=float))) == indexed, key
