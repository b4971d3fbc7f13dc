"""The fast fuzz subset (300 seeded mutations) and the regression corpus: every hostile case of the
safety issue gives a located error (FILE:LINE:COL) or its documented behaviour."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from executive.errors import ValidationError
from executive.loader import load_tree
from tests.fuzz.fuzzer import ROOT, check, laughs, run, workspace

HEAD = "name: case\nscene: cutting_vegetable\n"

CORPUS: list[tuple[str, str, str | None, str]] = [
    # (name, tree text, object, expected message part)
    ("torque_rate_raised", HEAD + "controller: {mode: aic, torque_rate_limit_Nm_s: 1.0e+9}\nroot: succeed\n",
     None, "controller.torque_rate_limit_Nm_s must be a number > 0 and <= 1000"),
    ("stiffness_inf", HEAD + "controller: {mode: hic, hic: {stiffness_N_m: .inf}}\nroot: succeed\n",
     None, "controller.hic.stiffness_N_m must be a number > 0 and <= 10000"),
    ("stiffness_1e7", HEAD + "controller: {mode: hic, hic: {stiffness_N_m: 1.0e+7}}\nroot: succeed\n",
     None, "controller.hic.stiffness_N_m must be a number > 0 and <= 10000"),
    ("damping_1e-6", HEAD + "controller: {mode: hic, damping_ratio: 1.0e-6}\nroot: succeed\n",
     None, "controller.damping_ratio must be a number >= 0.1 and <= 5"),
    ("workspace_nan", HEAD + "root: {monitor: {abort_if: [{left_workspace: {min: [.nan, 0, 0], "
     "max: [1, 1, 1]}}], child: succeed}}\n", None, "must be a list of 3 numbers"),
    ("workspace_key_nan", HEAD + "blackboard: {box: {min: [0, 0, 0], max: [.nan, 1, 1]}}\n"
     "root: {monitor: {abort_if: [{left_workspace: box}], child: succeed}}\n", None,
     "workspace box max must be 3 finite numbers"),
    ("workspace_min_above_max", HEAD + "blackboard: {box: {min: [1, 0, 0], max: [0, 1, 1]}}\n"
     "root: {monitor: {abort_if: [{left_workspace: box}], child: succeed}}\n", None, "must be below max"),
    ("force_limit_huge", HEAD + "root: {monitor: {abort_if: [{force_above: 1.0e+6}], child: succeed}}\n",
     None, "is above the maximum 150 N"),
    ("int_2_64",
     HEAD + "root: {monitor: {abort_if: [{force_above: 18446744073709551616}], child: succeed}}\n",
     None, "is above the maximum 150 N"),
    ("int_10_400", HEAD + "root: {wait: 1" + "0" * 400 + "}\n", None, "must be a number"),
    ("int_5000_digits", HEAD + "root: {wait: 1" + "0" * 5000 + "}\n", None, "cannot be read as !!int"),
    ("seq_tag_on_map", "name: case\nroot: !!seq {a: 1}\n",
     None, "YAML tag !!seq is not allowed on a mapping"),
    ("map_tag_on_seq", "name: case\nroot: !!map [succeed]\n",
     None, "YAML tag !!map is not allowed on a sequence"),
    ("bool_maybe", "name: case\nroot: {sequence: {memory: !!bool maybe, children: [succeed]}}\n", None,
     "'maybe' cannot be read as !!bool"),
    ("python_tag", "name: case\nroot: !!python/object:os.system ls\n", None, "is not allowed on a scalar"),
    ("nul_include", 'name: case\nroot: {include: "a\\0b.yaml"}\n', None, "the path contains a NUL byte"),
    ("empty_include", "name: case\nroot: {include: empty.yaml}\n", None, "included file"),
    ("dev_zero_include", "name: case\nroot: {include: /dev/zero}\n",
     None, "a character device, not a regular file"),
    ("dev_urandom_include", "name: case\nroot: {include: /dev/urandom}\n", None, "not a regular file"),
    ("fifo_include", "name: case\nroot: {include: fifo.yaml}\n",
     None, "a FIFO (named pipe), not a regular file"),
    ("folder_include", "name: case\nroot: {include: folder}\n", None, "a folder, not a regular file"),
    ("laughs_7", "name: case\n" + laughs(7) + "root: succeed\n", None, "expands to more than 50000 values"),
    ("laughs_9", "name: case\n" + laughs(9) + "root: succeed\n", None, "expands to more than 50000 values"),
    ("recursive_alias", "name: case\nblackboard: {a: &a [*a]}\nroot: succeed\n", None, "nested more than"),
    ("deep_flow", "name: case\nroot: " + "[" * 5000 + "]" * 5000 + "\n", None, "nested more than 200"),
    ("tick_hz_0.01", HEAD + "tick_hz: 0.01\nmax_time_s: 1\nroot: succeed\n", None,
     "does not tick even once in max_time_s"),
    ("undefined_alias", "name: case\nroot: *nothing\n", None, "YAML syntax"),
    ("control_character", "name: case\nroot: su\x07cceed\n", None, "is not allowed in a YAML file"),
    ("object_without_scene_objects", "name: case\nscene: cutting_board\nroot: succeed\n", "potato",
     "places no object"),
]


@pytest.fixture(scope="module")
def folder():
    path = workspace()
    yield path
    shutil.rmtree(path, ignore_errors=True)


@pytest.mark.parametrize(("name", "text", "object_name", "expected"), CORPUS, ids=[c[0] for c in CORPUS])
def test_every_case_of_the_issue_gives_a_located_error(folder, name, text, object_name, expected):
    outcome = check(text, object_name, folder)
    assert outcome.kind == "located", (outcome.kind, outcome.detail)
    with pytest.raises(ValidationError) as err:
        load_tree(folder / "case.yaml", object_name)
    assert any(expected in p.message for p in err.value.problems), err.value
    assert all(p.loc.line >= 1 and p.loc.col >= 1 for p in err.value.problems)
    assert all(len(str(p)) < 1000 for p in err.value.problems)  # long values are shortened


def test_a_long_key_is_shortened_in_the_message(folder):
    key = "k" * 100_000
    outcome = check(f"name: case\nroot: {{sequence: {{{key}: 1, children: [succeed]}}}}\n", None, folder)
    assert outcome.kind == "located"
    with pytest.raises(ValidationError) as err:
        load_tree(folder / "case.yaml")
    assert all(len(str(p)) < 1000 for p in err.value.problems), [len(str(p)) for p in err.value.problems]


def test_an_object_file_limit_out_of_range_is_located_in_the_object_file(tmp_path):
    shutil.copy(ROOT / "trees" / "cutting.yaml", tmp_path / "cutting.yaml")
    shutil.copytree(ROOT / "trees" / "objects", tmp_path / "objects")
    for value, message in (("-1", "below the minimum 0.1 N"), ("1.0e+6", "above the maximum 150 N")):
        (tmp_path / "objects" / "carrot.yaml").write_text(f"params: {{force_limit_N: {value}}}\n")
        with pytest.raises(ValidationError) as err:
            load_tree(tmp_path / "cutting.yaml", "carrot")
        located = [p for p in err.value.problems if p.loc.file.endswith("carrot.yaml")]
        assert located and message in located[0].message and located[0].loc.line == 1, err.value


def test_validate_of_a_device_ends_at_once(capsys):
    from executive.cli import main

    assert main(["validate", "/dev/zero"]) == 1
    assert "/dev/zero:1:1: error: cannot read /dev/zero: it is a character device" in capsys.readouterr().err


def test_a_fast_seeded_fuzz_run_has_no_traceback_and_no_hang():
    import resource

    before_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    summary = run(300, seed=0, time_limit_s=30.0)  # generous on a loaded machine; the long run uses 10 s
    assert summary.failed == 0, [(i, o.kind, o.detail, t[:300]) for i, o, t in summary.failures[:3]]
    assert summary.counts.get("located", 0) > 250  # the mutations do reach validation
    # the peak of this process includes earlier tests: no case may raise it by more than 250 MB
    assert summary.peak_memory_mb - before_mb < 250


def test_the_fuzzer_detects_a_traceback(monkeypatch, folder):
    """The check can fail: a loader that raises is reported as a traceback."""
    import executive.loader

    def broken(*args, **kwargs):
        raise AttributeError("'NoneType' object has no attribute 'name'")

    monkeypatch.setattr(executive.loader, "load_tree", broken)
    assert check("name: x\nroot: succeed\n", None, folder).kind == "traceback"


def test_seed_trees_exist():
    from tests.fuzz.fuzzer import SEED_TREES

    assert all(Path(p).is_file() for p in SEED_TREES) and len(SEED_TREES) >= 5
