"""The run output folder, written atomically: everything goes into a temporary sibling folder, which
is renamed into place only when complete (an existing folder is replaced in the same way)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Any, TextIO

import numpy as np

from executive.trace import TraceRecorder, to_json


class RunFolder:
    """Use as a context manager: write into `.tmp`, `commit()` to move it to `final`; on error it vanishes."""

    def __init__(self, final: str) -> None:
        self.final = os.path.abspath(final)
        parent = os.path.dirname(self.final)
        os.makedirs(parent, exist_ok=True)
        self.tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(self.final)}.", dir=parent)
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

    def commit(self) -> None:
        if self._trace is not None:
            self._trace.close()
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
