"""The output folder: written atomically, replacing only an earlier output of ours, never the user's files."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from executive.cli import main
from executive.output import MARKER, OutputFolderError, RunFolder, check_output_folder

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _write(final: str, text: str) -> None:
    with RunFolder(final) as folder:
        folder.write_json("report.json", {"text": text})
        folder.commit()


def test_an_earlier_output_is_replaced_and_nothing_else_is_left(tmp_path):
    out = tmp_path / "out"
    _write(str(out), "first")
    (out / "extra.txt").write_text("written by the first run's user")
    _write(str(out), "second")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "report.json"]
    assert "second" in (out / "report.json").read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary or old folders left


def test_only_the_marker_makes_a_folder_ours(tmp_path):
    user = tmp_path / "results"
    user.mkdir()
    (user / "report.json").write_text("{}")  # a user's folder that happens to hold a report.json
    (user / "notes.txt").write_text("mine")
    with pytest.raises(OutputFolderError, match="is not an output of hybridtree"):
        _write(str(user), "never")
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt", "report.json"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert check_output_folder(str(empty)) == str(empty)


def test_a_symlinked_output_keeps_the_link_and_replaces_its_target(tmp_path):
    target = tmp_path / "run-2024"
    _write(str(target), "first")
    link = tmp_path / "latest"
    link.symlink_to(target)
    _write(str(link), "second")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert "second" in (target / "report.json").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["latest", "run-2024"]


def test_stale_temporaries_of_a_killed_run_are_removed_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    _write(str(out), "first")
    dead = _dead_pid()
    for name in (f".out.tmp-{dead}-ab12", f".out.old-{dead}-cd34", ".out.k3j2h1x9"):
        (tmp_path / name).mkdir()
        (tmp_path / name / MARKER).write_text("")
    (tmp_path / ".out.notes").mkdir()  # hidden, but not ours (no marker): kept
    _write(str(out), "second")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.notes", "out"]
    assert "second" in (out / "report.json").read_text()


def test_a_commit_killed_between_its_renames_is_recovered_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    _write(str(out), "first")
    aside = tmp_path / f".out.old-{_dead_pid()}-ef56"
    os.rename(out, aside)  # what kill -9 between the two renames of a commit leaves
    folder = RunFolder(str(out))  # the next run starts: the previous output is back before anything
    assert "first" in (out / "report.json").read_text()
    folder.discard()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize(("out", "message"), [
    ("/proc/x", "kernel file system"),
    ("/sys/kernel/x", "kernel file system"),
    ("", "the name is empty"),
    ("a" * 300, "too long"),
])
def test_impossible_output_paths_are_refused(out, message):
    with pytest.raises(OutputFolderError, match=message):
        check_output_folder(out)


def _dead_pid() -> int:
    """A process id that no process has (the child has exited and been reaped)."""
    child = subprocess.Popen(["true"])
    child.wait()
    return child.pid


@pytest.mark.parametrize("case", ["user_folder", "file", "current_folder", "parent_of_current"])
def test_what_is_not_ours_is_refused_and_left_untouched(tmp_path, monkeypatch, case):
    project = tmp_path / "project"
    (project / "src").mkdir(parents=True)
    (project / "src" / "main.py").write_text("print('mine')\n")
    target = {
        "user_folder": project / "src",
        "file": project / "src" / "main.py",
        "current_folder": project,
        "parent_of_current": project,
    }[case]
    monkeypatch.chdir(project / "src" if case == "parent_of_current" else project)
    expected = {"user_folder": "is not an output of hybridtree", "file": "a file of that name exists",
                "current_folder": "current folder", "parent_of_current": "current folder"}[case]
    with pytest.raises(OutputFolderError, match=expected):
        _write(str(target), "never")
    assert (project / "src" / "main.py").read_text() == "print('mine')\n"
    assert sorted(p.name for p in project.iterdir()) == ["src"]
    assert sorted(p.name for p in (project / "src").iterdir()) == ["main.py"]


def test_the_output_has_the_permissions_of_any_new_folder(tmp_path):
    out = tmp_path / "out"
    _write(str(out), "x")
    umask = os.umask(0)
    os.umask(umask)
    assert (out.stat().st_mode & 0o777) == (0o777 & ~umask)


def test_run_refuses_a_user_folder_before_opening_the_simulation(tmp_path, capsys):
    user = tmp_path / "notes"
    user.mkdir()
    (user / "todo.txt").write_text("keep me")
    code = main(["run", os.path.join(REPO, "trees", "reach.yaml"), "--out", str(user), "--quiet"])
    assert code == 1
    err = capsys.readouterr().err
    assert "not an output of hybridtree" in err and "nothing was run" in err
    assert sorted(p.name for p in user.iterdir()) == ["todo.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes"]


@pytest.mark.parametrize("option, value, message", [
    ("--tick-hz", "5000", "must be in (0, 1000] Hz"),
    ("--tick-hz", "0", "must be in (0, 1000] Hz"),
    ("--max-time", "nan", "finite number"),
    ("--seed", "-1", "must be 0 or more"),
])
def test_bad_numeric_options_stop_the_command_before_anything_runs(tmp_path, capsys, option, value, message):
    with pytest.raises(SystemExit) as stop:
        main(["run", os.path.join(REPO, "trees", "reach.yaml"), option, value, "--out", str(tmp_path / "o")])
    assert stop.value.code == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_sigterm_during_a_run_leaves_no_output_at_all(tmp_path):
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "run", os.path.join(REPO, "trees", "cutting.yaml"),
         "--object", "carrot", "--out", str(tmp_path / "out")],
        cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 120.0
    while not any(tmp_path.iterdir()):  # the temporary folder appears when the run starts ticking
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "terminated" in err
    assert list(tmp_path.iterdir()) == []


def test_an_output_under_a_file_is_refused_with_the_reason(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(OutputFolderError, match="is a file"):
        check_output_folder(str(tmp_path / "notes.txt" / "run"))


def test_show_into_a_missing_folder_says_so(tmp_path, capsys):
    code = main(["show", os.path.join(REPO, "trees", "reach.yaml"), "--format", "dot",
                 "--out", str(tmp_path / "missing" / "tree.dot")])
    assert code == 2 and "does not exist" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []

