"""vbi_ros/_gc.py: no cyclic collection while a program sets up, none over what lives to the
end at exit; the collector is on for the run itself."""
from __future__ import annotations

import gc
import os

import pytest
from fresh_python import run_python

from vbi_ros import _gc


@pytest.fixture(autouse=True)
def _collector_restored():
    yield
    gc.unfreeze()   # this test process's objects back to the oldest generation
    gc.enable()


def test_setup_holds_collection_then_freezes_what_it_made_and_resumes(monkeypatch):
    monkeypatch.delenv("VBI_ROS_GC", raising=False)
    gc.unfreeze()
    with _gc.setup():
        assert not gc.isenabled()
        made = [[] for _ in range(5000)]
    assert gc.isenabled()
    assert gc.get_freeze_count() >= len(made)   # never traversed again


def test_setup_resumes_collection_when_its_block_fails(monkeypatch):
    monkeypatch.delenv("VBI_ROS_GC", raising=False)
    with pytest.raises(ValueError), _gc.setup():
        raise ValueError("a bad scenario")
    assert gc.isenabled()


def test_setup_leaves_a_collector_that_was_off_off_and_the_opt_out_alone(monkeypatch):
    gc.unfreeze()
    gc.disable()
    with _gc.setup():
        pass
    assert not gc.isenabled() and gc.get_freeze_count() == 0
    gc.enable()
    monkeypatch.setenv("VBI_ROS_GC", "default")
    with _gc.setup():
        assert gc.isenabled()
    assert gc.get_freeze_count() == 0


EXIT = """
import sys
from vbi_ros import _gc
class Cycle:
    def __del__(self):
        sys.stdout.write("collected\\n")
c = Cycle(); c.me = c; del c      # cyclic garbage: only a collection frees it
import gc; gc.disable()           # none before exit
_gc.quick_exit(); _gc.quick_exit()
"""


@pytest.mark.parametrize("opt_out", [False, True])
def test_quick_exit_skips_the_final_collections(opt_out):
    env = {k: v for k, v in os.environ.items() if k != "VBI_ROS_GC"}
    if opt_out:
        env["VBI_ROS_GC"] = "default"
    out = run_python(EXIT, env=env, timeout=60)
    # the interpreter's final collection finalises the cycle unless everything is frozen
    assert out == ("collected\n" if opt_out else "")


def test_the_command_registers_quick_exit(monkeypatch, capsys):
    import atexit

    from vbi_ros.cli.main import main
    registered = []
    monkeypatch.setattr(atexit, "register", registered.append)
    monkeypatch.setattr(_gc, "_state", {})
    monkeypatch.delenv("VBI_ROS_GC", raising=False)
    assert main(["scenario", "list"]) == 0
    assert registered == [gc.freeze]


def test_a_node_is_built_without_collection_and_runs_with_it(monkeypatch):
    pytest.importorskip("rclpy")
    from vbi_ros.ros.process import run_node
    monkeypatch.delenv("VBI_ROS_GC", raising=False)
    seen = {}

    class Built:
        def destroy_node(self):
            pass

    def make_node():
        seen["building"] = gc.isenabled()
        return Built()

    def body(node, stopped):
        seen["running"] = gc.isenabled()
        return 0

    assert run_node("test_node", [], make_node, body) == 0
    assert seen == {"building": False, "running": True}
