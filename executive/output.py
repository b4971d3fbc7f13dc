"""The run output folder, written atomically: everything goes into a temporary sibling folder, which
is renamed into place only when complete.

Rules:
- An existing folder is replaced only when it is an earlier output of ours (it holds the `MARKER`
  file) or is empty: anything else under that name is the user's and is never touched.
- `--out` may be a symbolic link to a folder: the link is kept and its target is replaced.
- The output path must be writable, each name in it at most 255 bytes, and not under /proc or /sys.
- The commit renames the previous output aside, the new one into place, then deletes the previous
  one, with SIGINT and SIGTERM held off in between; a run killed even there (kill -9) leaves the
  previous output aside, and the next run into the same place puts it back before it starts.
- Hidden temporaries of an earlier run that was killed (`.NAME.tmp-PID-*`, `.NAME.old-PID-*`, and
  the `.NAME.*` folders of older versions, each holding the marker) are removed by the next run into
  the same place, unless the process that made them still runs.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
import signal
from typing import Any, TextIO

import numpy as np

from executive.trace import TraceRecorder, to_json

MARKER = ".hybridtree-output"
MAX_NAME_BYTES = 255
_FORBIDDEN_ROOTS = ("/proc", "/sys")


class OutputFolderError(ValueError):
    """The output folder cannot be written without losing something that is not ours."""


def output_target(final: str) -> str:
    """The absolute path an output to `final` is written at: `final`, or the target of the link
    `final` (the link itself stays)."""
    path = os.path.abspath(final)
    if os.path.islink(path):
        return os.path.realpath(path)
    return path


def check_output_folder(final: str) -> str:
    """The absolute path the output goes to if an output may be written at `final`; else
    OutputFolderError saying why.

    Called before a run starts (nothing has moved yet) and again when the output is committed.
    """
    if not final:
        raise OutputFolderError("output folder: the name is empty (hint: give a folder, e.g. "
                                "--out runs/NAME)")
    if "\0" in final:
        raise OutputFolderError("output folder: the name contains a NUL byte (hint: choose another --out)")
    path = output_target(final)
    try:
        names = os.fsencode(path).split(b"/")
    except (UnicodeError, ValueError):
        raise OutputFolderError(f"output folder {final!r}: the name cannot be encoded for the file system "
                                "(hint: choose another --out)") from None
    longest = max(names, key=len)
    # the temporary sibling adds a prefix and suffix to the last name
    if len(longest) > MAX_NAME_BYTES or len(names[-1]) + 40 > MAX_NAME_BYTES:
        raise OutputFolderError(f"output folder {final[:60]}...: a name in it is too long (at most "
                                f"{MAX_NAME_BYTES - 40} bytes for the folder's own name) "
                                "(hint: choose a shorter --out)")
    real = os.path.realpath(path)
    for root in _FORBIDDEN_ROOTS:
        if real == root or real.startswith(root + os.sep):
            raise OutputFolderError(f"output folder {final}: {root} is a kernel file system, not a place "
                                    "for files (hint: choose another --out)")
    if os.path.lexists(path) and not os.path.isdir(path):
        raise OutputFolderError(f"output folder {final}: a file of that name exists (hint: choose another "
                                f"--out, or move the file away)")
    if not os.path.isdir(path):
        _check_creatable(final, os.path.dirname(path))
        return path
    cwd = os.path.abspath(os.getcwd())
    if cwd == path or cwd.startswith(path.rstrip(os.sep) + os.sep):
        raise OutputFolderError(f"output folder {final}: it is (or contains) the current folder, which an "
                                f"output would replace (hint: choose a new folder, e.g. --out runs/NAME)")
    _check_creatable(final, os.path.dirname(path))
    try:
        entries = set(os.listdir(path))
    except OSError as exc:
        raise OutputFolderError(f"output folder {final}: cannot be read ({exc.strerror}) "
                                "(hint: choose another --out)") from None
    if entries and MARKER not in entries:
        raise OutputFolderError(
            f"output folder {final} exists and is not an output of hybridtree (no {MARKER} in it); "
            f"writing there would replace the {len(entries)} entr{'y' if len(entries) == 1 else 'ies'} in it "
            f"(hint: choose another --out, or "
            f"remove the folder yourself if you no longer need it)")
    return path


def check_output_file(out: str, option: str = "--out") -> str:
    """The absolute path of `out` if a file may be written there (an existing regular file is
    replaced); else OutputFolderError saying why. Checked before a command does its work."""
    if not out:
        raise OutputFolderError(f"{option}: the name is empty (hint: give a file name)")
    if "\0" in out:
        raise OutputFolderError(f"{option}: the name contains a NUL byte (hint: choose another file name)")
    path = os.path.abspath(out)
    try:
        names = os.fsencode(path).split(b"/")
    except (UnicodeError, ValueError):
        raise OutputFolderError(f"{option} {out!r}: the name cannot be encoded for the file system") from None
    if max(len(n) for n in names) > MAX_NAME_BYTES:
        raise OutputFolderError(f"{option} {out[:60]}...: a name in it is longer than {MAX_NAME_BYTES} bytes "
                                "(hint: choose a shorter name)")
    real = os.path.realpath(path)
    for root in _FORBIDDEN_ROOTS:
        if real == root or real.startswith(root + os.sep):
            raise OutputFolderError(f"{option} {out}: {root} is a kernel file system, not a place for files "
                                    "(hint: choose another path)")
    if os.path.isdir(path):
        raise OutputFolderError(f"{option} {out}: is a folder (hint: give a file name, e.g. {out}/out.txt)")
    if os.path.lexists(path):
        if not os.path.isfile(path):
            raise OutputFolderError(f"{option} {out}: exists and is not a regular file "
                                    "(hint: choose another path)")
        if not os.access(path, os.W_OK):
            raise OutputFolderError(f"{option} {out}: the file is read-only (hint: choose another path)")
    parent = os.path.dirname(path)
    if not os.path.isdir(parent):
        raise OutputFolderError(f"{option} {out}: the folder {parent} does not exist (hint: create it first, "
                                "or choose another path)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputFolderError(f"{option} {out}: no permission to write in {parent} "
                                "(hint: choose another path)")
    return path


def prepare_output_folder(final: str) -> str:
    """`check_output_folder`, then the recovery of an earlier killed run into the same place (see the
    module doc), before a command opens the simulation."""
    path = check_output_folder(final)
    if os.path.isdir(os.path.dirname(path)):
        recover(path)
    return path


def _check_creatable(final: str, parent: str) -> None:
    """OutputFolderError unless `parent` is (or can be made) a folder we may write in."""
    existing = parent
    while not os.path.lexists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise OutputFolderError(f"output folder {final}: cannot be made, {existing} is a file "
                                f"(hint: choose another --out)")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputFolderError(f"output folder {final}: no permission to write in {existing} "
                                f"(hint: choose another --out)")


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0
    return True


_TEMP_NAME = re.compile(r"^\.(?P<base>.+)\.(?P<kind>tmp|old)-(?P<pid>\d+)-[A-Za-z0-9_]+$")


def recover(path: str) -> None:
    """Before writing at `path`: put a previous output back that an interrupted commit left aside,
    and remove hidden temporaries of earlier runs into `path` that were killed (see the module doc)."""
    parent, base = os.path.split(path)
    try:
        names = os.listdir(parent)
    except OSError:
        return
    aside: list[str] = []
    for name in names:
        full = os.path.join(parent, name)
        match = _TEMP_NAME.match(name)
        if match and match["base"] == base:
            if _pid_alive(int(match["pid"])):
                continue
            if match["kind"] == "old":
                aside.append(full)
            else:
                shutil.rmtree(full, ignore_errors=True)
        elif (name.startswith(f".{base}.") and not match and os.path.isdir(full) and not os.path.islink(full)
              and os.path.exists(os.path.join(full, MARKER))):
            shutil.rmtree(full, ignore_errors=True)  # a temporary of an older version
    for full in sorted(aside, key=os.path.getmtime):
        if not os.path.lexists(path):
            os.rename(full, path)  # the commit was killed between its renames: the previous output
        else:
            shutil.rmtree(full, ignore_errors=True)


def _temp_name(path: str, kind: str) -> str:
    parent, base = os.path.split(path)
    return os.path.join(parent, f".{base}.{kind}-{os.getpid()}-{secrets.token_hex(4)}")


def _readable_by_umask(path: str) -> None:
    """mkdtemp makes 0700 folders; give the output the permissions of any folder made here."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o777 & ~umask)


class RunFolder:
    """Use as a context manager: write into `.tmp`, `commit()` to move it to `final`; on error it vanishes."""

    def __init__(self, final: str) -> None:
        self.requested = final
        self.final = check_output_folder(final)
        parent = os.path.dirname(self.final)
        os.makedirs(parent, exist_ok=True)
        recover(self.final)
        self.tmp = _temp_name(self.final, "tmp")
        os.mkdir(self.tmp)
        _readable_by_umask(self.tmp)
        with open(self.path(MARKER), "w", encoding="utf-8") as handle:
            handle.write("written by hybridtree; a later output to this folder replaces it\n")
        self._trace: TextIO | None = None
        self.committed = False

    def path(self, name: str) -> str:
        return os.path.join(self.tmp, name)

    def trace_writer(self):
        self._trace = open(self.path("trace.jsonl"), "w", encoding="utf-8")  # noqa: SIM115 (closed in commit)

        def write(entry: dict[str, Any]) -> None:
            self._trace.write(TraceRecorder.dumps(entry) + "\n")

        return write

    def write_json(self, name: str, data: dict[str, Any]) -> None:
        with open(self.path(name), "w", encoding="utf-8") as handle:
            json.dump(to_json(data), handle, indent=2)
            handle.write("\n")

    def write_timeseries(self, ts: dict[str, np.ndarray]) -> None:
        np.savez_compressed(self.path("timeseries.npz"), **{k: np.asarray(v) for k, v in ts.items()})

    def write_arrays(self, name: str, arrays: dict[str, np.ndarray]) -> None:
        np.savez_compressed(self.path(name), **{k: np.asarray(v) for k, v in arrays.items()})

    def commit(self) -> None:
        """Put the complete output in place of the previous one (see the module doc)."""
        if self._trace is not None:
            self._trace.close()
        check_output_folder(self.requested)
        signals = {signal.SIGINT, signal.SIGTERM}
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
        old = None
        try:
            if os.path.exists(self.final):
                old = _temp_name(self.final, "old")
                os.rename(self.final, old)
            os.rename(self.tmp, self.final)
            self.committed = True
        finally:
            if not self.committed and old is not None and not os.path.lexists(self.final):
                os.rename(old, self.final)
                old = None
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def discard(self) -> None:
        if self._trace is not None and not self._trace.closed:
            self._trace.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> RunFolder:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if not self.committed:
            self.discard()
