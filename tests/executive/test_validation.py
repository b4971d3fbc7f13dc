"""Validation: every broken tree under tests/broken_trees reports the right FILE:LINE:COL, the
shipped trees validate, nothing runs or is written for an invalid tree, and random mutations of
valid trees only ever produce validation errors (never tracebacks)."""

from __future__ import annotations

import glob
import os
import re
import shutil
from pathlib import Path

import fake_skills  # noqa: F401  (registers fake_* skills used by some trees)
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive.builder import build_tree
from executive.cli import main
from executive.errors import ValidationError
from executive.loader import load_tree
from executive.testing import ScriptedRobot

TESTS = Path(__file__).resolve().parents[1]
ROOT = TESTS.parent
BROKEN = sorted(glob.glob(str(TESTS / "broken_trees" / "*.yaml")))
EXAMPLES = sorted(glob.glob(str(TESTS / "trees" / "*.yaml")))
SHIPPED = sorted(glob.glob(str(ROOT / "trees" / "*.yaml")))


def _expectations(path: str) -> tuple[list[tuple[str, str]], list[str]]:
    expected, extra = [], []
    for line in Path(path).read_text().splitlines():
        if match := re.match(r"# expect: (\d+:\d+) (.*)$", line):
            expected.append((match.group(1), match.group(2)))
        if match := re.match(r"# expect-object: (\S+)", line):
            extra = ["--object", match.group(1)]
    return expected, extra


def test_every_error_kind_has_a_broken_tree():
    names = {Path(p).stem for p in BROKEN}
    assert {
        "yaml_syntax",
        "unknown_node_type",
        "unknown_parameter",
        "missing_parameter",
        "wrong_type",
        "out_of_range",
        "undefined_strategy",
        "missing_object",
        "missing_include",
        "duplicate_names",
        "unwritten_key",
        "controller_settings",
        "fsm_errors",
        "unknown_record_field",
        "unknown_model",
        "detect_values",
        "vector_values",
    } <= names


@pytest.mark.parametrize("path", BROKEN, ids=lambda p: Path(p).stem)
def test_broken_tree_reports_file_line_col(path, capsys):
    expected, extra = _expectations(path)
    assert expected, f"{path} has no '# expect: LINE:COL message' line"
    assert main(["validate", path, *extra]) == 1
    err = capsys.readouterr().err
    for position, message in expected:
        prefix = f"{path}:{position}: error: "
        assert any(line.startswith(prefix) and message in line for line in err.splitlines()), (
            f"expected a line starting {prefix!r} containing {message!r}; got:\n{err}"
        )
    assert "Traceback" not in err


@pytest.mark.parametrize("path", BROKEN, ids=lambda p: Path(p).stem)
def test_broken_tree_runs_nothing_and_writes_nothing(path, tmp_path, capsys):
    _, extra = _expectations(path)
    out = tmp_path / "run"
    assert main(["run", path, *extra, "--out", str(out)]) == 1
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("path", SHIPPED + EXAMPLES, ids=lambda p: os.path.relpath(p, ROOT))
def test_shipped_and_example_trees_validate(path, capsys):
    assert main(["validate", path]) == 0, capsys.readouterr().err


def test_object_files_validate(capsys):
    assert main(["validate", str(TESTS / "trees" / "monitor_force.yaml"), "--object", "fragile"]) == 0


def _cutting_tree_with(folder: Path, old: str, new: str) -> tuple[Path, int]:
    """trees/cutting.yaml with `old` replaced by `new`, next to its object files; (path, edited line)."""
    source = (ROOT / "trees" / "cutting.yaml").read_text()
    assert old in source
    shutil.copytree(ROOT / "trees" / "objects", folder / "objects")
    path = folder / "cutting.yaml"
    path.write_text(source.replace(old, new, 1))
    return path, source[: source.index(old)].count("\n") + 1


# (text in trees/cutting.yaml, its replacement, expected error)
CUTTING_MISTAKES = {
    "model": (
        "{saw: {target: target}}",
        "{saw: {target: target, model: cutting/nonexistent}}",
        "unknown model 'cutting/nonexistent'",
    ),
    "target class": (
        "detect: {target: any, out: target}",
        "detect: {target: banana, out: target}",
        "the detector reports no class 'banana' (hint: known classes: any, carrot,",
    ),
    "detector type": (
        "detect: {target: any, out: target}",
        "detect: {target: any, out: target, detector: {type: yolo}}",
        "detector.type 'yolo' is not known",
    ),
    "detect calibration": (
        "detect: {target: any, out: target}",
        "detect: {target: any, out: target, calibration: /nope.yaml}",
        "calibration file /nope.yaml not found",
    ),
    "chop stiffness": (
        "{chop: {target: target}}",
        "{chop: {target: target, stiffness_N_m: [800.0, 1500.0]}}",
        "parameter 'stiffness_N_m' of 'chop' must be a list of 3 numbers in N/m, got [800.0, 1500.0]",
    ),
    "chop calibration": (
        "{chop: {target: target}}",
        "{chop: {target: target, calibration: nope.yaml}}",
        "parameter 'calibration' of 'chop': calibration file nope.yaml not found",
    ),
}


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if anything opens a simulation session."""
    import sim.session

    def no_session(*args, **kwargs):
        raise AssertionError("the simulation was opened for an invalid tree")

    monkeypatch.setattr(sim.session, "open_session", no_session)


@pytest.mark.parametrize("mistake", CUTTING_MISTAKES)
def test_cutting_tree_mistakes_stop_run_before_the_simulation_opens(mistake, tmp_path, no_simulation, capsys):
    old, new, message = CUTTING_MISTAKES[mistake]
    tree, line = _cutting_tree_with(tmp_path, old, new)
    assert main(["validate", str(tree), "--object", "carrot"]) == 1
    assert any(
        ln.startswith(f"{tree}:{line}:") and message in ln for ln in capsys.readouterr().err.splitlines()
    )
    out = tmp_path / "run"
    assert main(["run", str(tree), "--object", "carrot", "--out", str(out)]) == 1
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_an_object_the_scene_cannot_place_stops_validate_and_run(tmp_path, no_simulation, capsys):
    tree, _ = _cutting_tree_with(tmp_path, "name: cutting", "name: cutting")
    (tmp_path / "objects" / "empty.yaml").write_text("description: nothing on the board\n")
    expected = (
        f"{tmp_path / 'objects' / 'empty.yaml'}:1:1: error: scene 'cutting_vegetable' cannot place "
        "object 'empty': the object file's name is taken as the kind of object to place, and the scene "
        "knows no such kind (hint: objects of scene cutting_vegetable: potato, cucumber, carrot, eggplant, "
        "carrot_woody; for a variant under a new name, add `kind: KIND` to the object file)"
    )
    assert main(["validate", str(tree), "--object", "empty"]) == 1
    assert expected in capsys.readouterr().err.splitlines()
    out = tmp_path / "run"
    assert main(["run", str(tree), "--object", "empty", "--out", str(out)]) == 1
    assert expected in capsys.readouterr().err.splitlines()
    assert not out.exists()
    # a scene that places no object refuses --object: the run would not have the object it names
    shutil.copy(ROOT / "trees" / "reach.yaml", tmp_path / "reach.yaml")
    assert main(["validate", str(tmp_path / "reach.yaml"), "--object", "empty"]) == 1
    assert "--object empty: scene 'cutting_board' places no object" in capsys.readouterr().err


def test_a_relative_calibration_path_is_read_from_the_working_folder(tmp_path, monkeypatch):
    from perception.calibration.file import default_calibration_path

    (tmp_path / "cal").mkdir()
    (tmp_path / "trees").mkdir()
    shutil.copy(default_calibration_path("cutting_vegetable"), tmp_path / "cal" / "camera.yaml")
    tree = tmp_path / "trees" / "tree.yaml"
    tree.write_text("root: {detect: {calibration: cal/camera.yaml}}\n")
    monkeypatch.chdir(tmp_path)
    load_tree(tree)
    monkeypatch.chdir(tmp_path / "trees")
    with pytest.raises(ValidationError, match=r"tree.yaml:1:30: error: .*calibration file cal/camera.yaml"):
        load_tree(tree)


def test_the_tree_params_calibration_is_checked_where_a_skill_reads_it(tmp_path):
    tree = tmp_path / "tree.yaml"
    tree.write_text("params: {calibration: missing.yaml}\nroot:\n  detect: {out: target}\n")
    with pytest.raises(ValidationError, match=r"tree.yaml:3:3: error: parameter 'calibration' of 'detect': "
                       r"calibration file missing.yaml not found.*\(from the tree's params.calibration\)"):
        load_tree(tree)


def test_a_vertical_offset_direction_is_reported(tmp_path):
    tree = tmp_path / "tree.yaml"
    node = "root:\n  approach: {to: [0.5, 0.0, 0.3], offset: [0.1, 0, 0], offset_along: %s}\n"
    tree.write_text(node % "[0, 0, 1]")
    with pytest.raises(ValidationError, match=r"tree.yaml:2:70: error: parameter 'offset_along' of "
                       r"'approach': \[0.0, 0.0, 1.0\] has no horizontal component"):
        load_tree(tree)
    tree.write_text(node % "[0, 1, 1]")
    load_tree(tree)


def test_unknown_object_parameter_is_reported(tmp_path):
    (tmp_path / "objects").mkdir()
    (tmp_path / "tree.yaml").write_text("params: {force_limit_N: 60}\nroot: {succeed: {}}\n")
    (tmp_path / "objects" / "pear.yaml").write_text("params:\n  force_limt_N: 30\n")
    with pytest.raises(ValidationError) as info:
        load_tree(tmp_path / "tree.yaml", "pear")
    assert str(info.value).startswith(
        f"{tmp_path / 'objects' / 'pear.yaml'}:2:3: error: object parameter 'force_limt_N' is not declared"
    )
    assert "did you mean 'force_limit_N'?" in str(info.value)


def test_include_inserts_the_other_file_and_detects_cycles(tmp_path):
    (tmp_path / "part.yaml").write_text("sequence: [succeed, {set: {key: done, value: true}}]\n")
    (tmp_path / "tree.yaml").write_text(
        "root:\n  sequence:\n    - include: {file: part.yaml, name: part}\n    - condition: {exists: done}\n"
    )
    doc = load_tree(tmp_path / "tree.yaml")
    assert [n.path for n in doc.nodes()] == [
        "sequence",
        "sequence/part",
        "sequence/part/succeed",
        "sequence/part/set",
        "sequence/condition",
    ]
    (tmp_path / "loop.yaml").write_text("root: {include: loop.yaml}\n")
    with pytest.raises(ValidationError, match="include cycle"):
        load_tree(tmp_path / "loop.yaml")


# -- property-based: mutations of valid trees never crash the loader ---------------------------------

_VALID = [Path(p).read_text() for p in EXAMPLES]
_WORDS = [
    "sequence",
    "selector",
    "children",
    "child",
    "name",
    "seconds",
    "fake_cut",
    "ticks",
    "monitor",
    "abort_if",
    "force_above",
    "strategies",
    "decide",
    "on",
    "cases",
    "states",
    "do",
    "to",
    "final",
    "include",
    "params.force_limit_N",
    "target.class",
    "x",
    "",
]
_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True),
    st.sampled_from(_WORDS),
    st.lists(st.sampled_from(_WORDS), max_size=3),
    st.dictionaries(st.sampled_from(_WORDS), st.integers(), max_size=2),
)


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from _paths(value, (*prefix, i))


def _mutate(data, path, action, value, word):
    if not path:
        return value if action == "replace" else data
    parent = data
    for step in path[:-1]:
        parent = parent[step]
    last = path[-1]
    if action == "replace":
        parent[last] = value
    elif action == "delete":
        del parent[last]
    elif action == "rename" and isinstance(parent, dict):
        parent[word] = parent.pop(last)
    elif action == "duplicate" and isinstance(parent, list):
        parent.append(parent[last])
    return data


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    source=st.sampled_from(_VALID),
    choice=st.integers(0, 10_000),
    action=st.sampled_from(["replace", "delete", "rename", "duplicate"]),
    value=_VALUES,
    word=st.sampled_from(_WORDS),
)
def test_mutated_trees_give_validation_errors_only(tmp_path_factory, source, choice, action, value, word):
    data = yaml.safe_load(source)
    paths = list(_paths(data))
    mutated = _mutate(data, paths[choice % len(paths)], action, value, word)
    folder = tmp_path_factory.mktemp("mutant")
    (folder / "tree.yaml").write_text(yaml.safe_dump(mutated, sort_keys=False))
    try:
        doc = load_tree(folder / "tree.yaml")
    except ValidationError as exc:
        assert exc.problems
        for problem in exc.problems:
            assert re.match(r".+:\d+:\d+: error: .+", str(problem))
    else:  # a tree that validates also builds
        robot = ScriptedRobot()
        build_tree(doc, clock=robot, robot=robot)


@settings(max_examples=100, deadline=None)
@given(source=st.sampled_from(_VALID), position=st.integers(0, 10_000), junk=st.text(max_size=4))
def test_text_corruption_gives_validation_errors_only(tmp_path_factory, source, position, junk):
    position %= len(source)
    folder = tmp_path_factory.mktemp("corrupt")
    (folder / "tree.yaml").write_text(
        source[:position] + junk + source[position + len(junk) :], encoding="utf-8"
    )
    try:
        load_tree(folder / "tree.yaml")
    except ValidationError as exc:
        assert exc.problems


def test_an_empty_object_file_names_the_object(tmp_path):
    (tmp_path / "objects").mkdir()
    (tmp_path / "tree.yaml").write_text("root: succeed\n")
    (tmp_path / "objects" / "leek.yaml").write_text("# nothing to change for leeks\n")
    assert load_tree(tmp_path / "tree.yaml", "leek").object_name == "leek"


def test_a_non_number_where_a_threshold_is_read_is_reported(tmp_path):
    (tmp_path / "objects").mkdir()
    (tmp_path / "tree.yaml").write_text(
        "params: {force_limit_N: 60}\nroot:\n  monitor:\n"
        "    abort_if: [{force_above: params.force_limit_N}]\n    child: running\n"
    )
    (tmp_path / "objects" / "bad.yaml").write_text("description: too hard\nparams: {force_limit_N: high}\n")
    load_tree(tmp_path / "tree.yaml")
    with pytest.raises(ValidationError) as info:
        load_tree(tmp_path / "tree.yaml", "bad")
    assert [str(p) for p in info.value.problems] == [  # at the object file's value, not where it is read
        f"{tmp_path / 'objects' / 'bad.yaml'}:2:25: error: 'params.force_limit_N' must be a number, "
        "got 'high' (it is read as a number at tree.yaml line 4) (hint: write a plain number)"
    ]


def test_a_non_number_parameter_default_is_reported_where_it_is_set(tmp_path):
    (tmp_path / "part.yaml").write_text(
        "params: {limit: {force_N: high}}\nroot:\n  monitor:\n"
        "    abort_if: [{force_above: params.limit.force_N},"
        " {force_above: {threshold_N: params.limit.force_N}}]\n"
        "    child: running\n"
    )
    (tmp_path / "tree.yaml").write_text("root: {include: part.yaml}\n")
    with pytest.raises(ValidationError) as info:
        load_tree(tmp_path / "tree.yaml")
    assert [str(p) for p in info.value.problems] == [
        f"{tmp_path / 'part.yaml'}:1:27: error: 'params.limit.force_N' must be a number, got 'high' "
        "(it is read as a number at part.yaml line 4) (hint: write a plain number)"
    ]


def test_a_hint_without_a_close_match_lists_the_names_or_the_command_that_does(tmp_path, capsys):
    (tmp_path / "tree.yaml").write_text("root:\n  sequence: [{xqzvwk: {}}, {condition: {wobble: 3}}]\n")
    with pytest.raises(ValidationError) as info:
        load_tree(tmp_path / "tree.yaml")
    node_hint, condition_hint = (p.hint for p in info.value.problems)
    assert node_hint.endswith("names are known; `hybridtree nodes` lists them")
    assert condition_hint.startswith("expected one of: ") or condition_hint.endswith(
        "`hybridtree nodes` lists them"
    )
    assert main(["nodes"]) == 0
    listed = capsys.readouterr().out
    from executive.conditions import condition_types
    from executive.language import NODE_TYPES
    from skills.base import registered_skills

    for name in [*NODE_TYPES, *registered_skills(), *condition_types()]:
        assert re.search(rf"^{re.escape(name)}[ :]", listed, re.M), f"`hybridtree nodes` does not list {name}"
    (tmp_path / "tree.yaml").write_text("root: succeed\n")
    names = [f"veg{i:02d}" for i in range(14)]
    (tmp_path / "objects").mkdir()
    for name in names:
        (tmp_path / "objects" / f"{name}.yaml").write_text("")
    with pytest.raises(ValidationError) as info:
        load_tree(tmp_path / "tree.yaml", "banana")
    (missing,) = (p for p in info.value.problems if "object file not found" in p.message)
    assert missing.hint == "expected one of: " + ", ".join(names)


def test_detect_declares_the_fields_of_the_record_it_writes():
    import numpy as np

    from perception.boxes import OrientedBox
    from perception.detection.result import Detection
    from skills.sensing.detect import Detect, detection_record

    box = OrientedBox(0.5, 0.0, 0.08, 0.03, 0.2)
    points = np.array([[0.48, 0.0, 0.03], [0.5, 0.0, 0.03], [0.52, 0.0, 0.03]])
    detection = Detection(
        "carrot", 0.9, OrientedBox(320.0, 240.0, 80.0, 30.0, 0.2), box_board_m=box,
        centre_robot_m=np.array([0.5, 0.0, 0.0]), size_m=np.array([0.08, 0.03, 0.03]),
        cutting_points_robot_m=points, cutting_points_px=np.zeros((3, 2)),
        cutting_direction=np.array([0.0, 1.0, 0.0]), cutting_quat_wxyz=np.array([0.0, 1.0, 0.0, 0.0]),
    )  # fmt: skip
    assert sorted(Detect.record_fields["out"]) == sorted(detection_record(detection, 1))


def test_record_fields_are_checked_only_when_every_writer_declares_them(tmp_path):
    detect = "scene: cutting_vegetable\nroot:\n  sequence:\n    - detect: {out: target}\n"
    read = "    - approach: {to: target.cut_pont}\n"
    tree = tmp_path / "tree.yaml"
    tree.write_text(detect + read)
    with pytest.raises(ValidationError, match="record 'target' written by detect has no field 'cut_pont'"):
        load_tree(tree)
    for valid in (
        "inputs: [target]\n" + detect + read,  # an input: its layout is unknown
        "blackboard: {target: {cut_pont: [0.5, 0, 0.1]}}\n" + detect + read,  # an initial value
        detect + "    - set: {key: target, value: {cut_pont: [0.5, 0, 0.1]}}\n" + read,  # a `set` of it
        detect + "    - set: {key: target.cut_pont, value: [0.5, 0, 0.1]}\n" + read,  # the field itself
    ):
        tree.write_text(valid)
        load_tree(tree)



def test_a_missing_tree_on_the_command_line_is_looked_for_from_the_current_folder(tmp_path, capsys,
                                                                                    monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "nosuch.yaml"]) == 1
    err = capsys.readouterr().err
    assert "file not found: nosuch.yaml" in err and "relative to the current folder" in err
