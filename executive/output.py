"""The run output folder, written atomically: everything goes into a temporary sibling folder, which
is renamed into place only when complete.

An existing folder is replaced in the same way, but only when it is an earlier output of ours (it
holds the `MARKER` file, or, from before the marker, a report.json / comparison.json /
detections.json) or is empty: anything else under that name is the user's and is never touched.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Any, TextIO

import numpy as np

from executive.trace import TraceRecorder, to_json

MARKER = ".hybridtree-output"
_EARLIER_OUTPUTS = ("report.json", "comparison.json", "detections.json")


class OutputFolderError(ValueError):
    """The output folder cannot be written without losing something that is not ours."""


def check_output_folder(final: str) -> str:
    """The absolute path of `final` if an output may be written there; else OutputFolderError saying why.

    Called before a run starts (nothing has moved yet) and again when the output is committed.
    """
    path = os.path.abspath(final)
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
    entries = set(os.listdir(path))
    if entries and MARKER not in entries and not entries.intersection(_EARLIER_OUTPUTS):
        raise OutputFolderError(
            f"output folder {final} exists and is not an output of hybridtree (no {MARKER} in it); "
            f"writing there would replace the {len(entries)} entr{'y' if len(entries) == 1 else 'ies'} in it "
            f"(hint: choose another --out, or "
            f"remove the folder yourself if you no longer need it)")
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


def _readable_by_umask(path: str) -> None:
    """mkdtemp makes 0700 folders; give the output the permissions of any folder made here."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o777 & ~umask)


class RunFolder:
    """Use as a context manager: write into `.tmp`, `commit()` to move it to `final`; on error it vanishes."""

    def __init__(self, final: str) -> None:
        self.final = check_output_folder(final)
        parent = os.path.dirname(self.final)
        os.makedirs(parent, exist_ok=True)
        self.tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(self.final)}.", dir=parent)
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
        if self._trace is not None:
            self._trace.close()
        check_output_folder(self.final)
        old = None
        if os.path.exists(self.final):
            old = tempfile.mkdtemp(
                prefix=f".{os.path.basename(self.final)}.old.", dir=os.path.dirname(self.final)
            )
            os.rmdir(old)
            os.rename(self.final, old)
        os.rename(self.tmp, self.final)
        self.committed = True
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
