"""Example: every node type of the language, ticked one tick at a time."""

from pathlib import Path

import fake_skills  # noqa: F401
import yaml

from executive.language import NODE_TYPES
from executive.testing import Harness

HERE = Path(__file__).parent
TREE = HERE / "nodes.yaml"


def test_include_condition_and_reactive_guard():
    h = Harness(TREE, scripts={"flaky": "SSF"})
    h.set("door", "closed")
    h.tick()  # the included approach (0.01 s) runs
    h.assert_status("approach_part/fake_move", "RUNNING")
    h.tick()  # move done, `set` writes approached, condition passes, the guard fails -> wait_for_door
    h.assert_status("approach_part", "SUCCESS")
    assert h.blackboard.get("approached") is True
    h.assert_status("reactive_choice/guard", "FAILURE")
    h.assert_status("wait_for_door", "RUNNING")
    h.set("door", "open")
    h.tick()  # reactive selector re-checks its first child: the guard now runs the cut
    h.assert_status("guard/fake_cut", "RUNNING")
    h.assert_status("wait_for_door", "INVALID")
    h.set("door", "closed")
    h.tick()  # the guard halts the running cut
    h.assert_status("guard", "FAILURE")
    h.assert_status("guard/fake_cut", "INVALID")
    h.assert_event("guard")


def test_parallel_repeat_retry_inverter_and_memory_selector():
    h = Harness(TREE, scripts={"flaky": "SSF"})
    h.set("door", "open")
    h.tick(3)  # approach (2 ticks), then the guarded cut runs
    h.assert_status("guard/fake_cut", "RUNNING")
    h.tick()  # the cut's third tick: SUCCESS; the parallel starts in the same tick
    h.assert_status("together/lifter", "RUNNING")  # repeat: 1 of 2 successes
    h.assert_status("together/background", "RUNNING")
    h.tick()  # lifter succeeded twice -> the selected child is done -> parallel SUCCESS
    h.assert_status("together", "SUCCESS")
    h.assert_status("together/background", "INVALID")
    # retry(inverter(flaky)): flaky S -> inverted F (retry 1), S -> F (retry 2), F -> S
    h.assert_status("retry", "RUNNING")
    h.tick()
    h.assert_status("retry", "RUNNING")
    h.tick()
    h.assert_status("retry", "SUCCESS")
    assert h.node("flaky").ticks == 3
    h.assert_status("memory_choice/fail", "FAILURE")
    h.assert_status("memory_choice/sequence/wait", "RUNNING")
    h.tick(2)
    h.assert_status("main", "SUCCESS")
    h.assert_tick_count("memory_choice/fail", 1)  # memory: not re-ticked while the sequence ran


def test_harness_examples_cover_every_node_type():
    used = set()

    def collect(data):
        if isinstance(data, dict):
            used.update(data)
            for value in data.values():
                collect(value)
        elif isinstance(data, list):
            for value in data:
                collect(value)
            used.update(v for v in data if isinstance(v, str))

    for path in HERE.rglob("*.yaml"):
        collect(yaml.safe_load(path.read_text()))
    assert set(NODE_TYPES) - used == set()


def test_parallel_policies_all_and_one(tmp_path):
    tree = tmp_path / "parallel.yaml"
    tree.write_text(
        "root:\n  sequence:\n"
        "    - parallel: {name: all_sync, policy: all, synchronise: true,\n"
        "                 children: [{fake_cut: {name: a, ticks: 1}}, {fake_cut: {name: b, ticks: 3}}]}\n"
        "    - parallel: {name: any, policy: one, children: [{fake_cut: {name: c, ticks: 2}}, running]}\n"
    )
    h = Harness(tree)
    h.tick()
    h.assert_status("all_sync/a", "SUCCESS")
    h.assert_status("all_sync", "RUNNING")
    h.tick(2)
    h.assert_tick_count("all_sync/a", 1)  # synchronise: a succeeded and is not ticked again
    h.assert_status("all_sync", "SUCCESS")
    h.assert_status("any/c", "RUNNING")
    h.tick()
    h.assert_status("any", "SUCCESS")  # one child succeeded; the running one is halted
    h.assert_status("any/running", "INVALID")
