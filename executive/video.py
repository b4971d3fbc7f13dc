"""`run --video FILE.mp4`: an offscreen rendering of a run, with the tree's state overlaid.

Every `1 / fps` s of run time (at the tick at or after it) a frame of the scene is rendered
(`sim.recording.FrameSource`) and the run time, the active node, the active strategy and the contact
force are drawn on it; frames are encoded as H.264 MP4 with PyAV (FFmpeg). The recorder only reads
the simulation, so a recorded run is the same run. The file is written next to its destination and
moved there when complete: an interrupted run leaves no partial video.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["VideoOptions", "VideoRecorder", "parse_size"]


@dataclass(frozen=True)
class VideoOptions:
    """Where and how to record: the MP4 path, frames per second of run time, frame size in pixels."""

    path: str
    fps: float = 25.0
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        if not 1.0 <= self.fps <= 120.0:
            raise ValueError(f"video frame rate must be in [1, 120] frames/s, got {self.fps:g}")
        for name in ("width", "height"):
            value = getattr(self, name)
            if not (16 <= value <= 4096 and value % 2 == 0):
                raise ValueError(f"video {name} must be an even number of pixels in [16, 4096], got {value}")


def parse_size(text: str) -> tuple[int, int]:
    """"640x480" -> (640, 480); ValueError saying what is wrong."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"video size must be WIDTHxHEIGHT in pixels, e.g. 640x480, got '{text}'") from None
    return width, height


class VideoRecorder:
    """Observes a run tick by tick (`__call__` with each trace entry) and writes the video on `close`."""

    def __init__(self, session: Any, options: VideoOptions, title: str = "") -> None:
        import av

        from sim.recording import FrameSource

        self.options = options
        self.title = title
        self.source = FrameSource(session, options.width, options.height)
        folder = os.path.dirname(os.path.abspath(options.path))
        while not os.path.isdir(folder):  # a run folder is created when the run is complete
            folder = os.path.dirname(folder)
        handle, self._tmp = tempfile.mkstemp(prefix=".video-", suffix=".mp4", dir=folder)
        os.close(handle)
        self._container = av.open(self._tmp, mode="w")
        self._stream = self._container.add_stream("libx264", rate=round(options.fps))
        self._stream.width, self._stream.height = options.width, options.height
        self._stream.pix_fmt = "yuv420p"
        self._next_t = 0.0
        self._statuses: dict[str, str] = {}
        self._strategy = "-"
        self.frames = 0

    def __call__(self, entry: dict[str, Any]) -> None:
        self._statuses.update(entry.get("status", {}))
        self._strategy = entry.get("strategy") or self._strategy
        t = float(entry["t"])
        if t + 1e-9 < self._next_t:
            return
        self._next_t += 1.0 / self.options.fps
        self._write(self._overlay(self.source.frame(), t))

    def _active_node(self) -> str:
        running = [path for path, status in self._statuses.items() if status == "RUNNING"]
        return max(running, key=lambda p: p.count("/"), default="-")

    def _overlay(self, frame: np.ndarray, t: float) -> np.ndarray:
        import cv2

        image = np.ascontiguousarray(frame)
        lines = [f"{self.title}  t = {t:6.2f} s", f"node: {self._active_node()}",
                 f"strategy: {self._strategy}   contact force {self.source.contact_force_N():5.1f} N"]
        scale = self.options.height / 480.0 * 0.5
        for i, text in enumerate(lines):
            y = int((18 + 20 * i) * self.options.height / 480.0)
            cv2.putText(image, text, (8, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, cv2.LINE_AA)
            cv2.putText(image, text, (8, y), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)
        return image

    def _write(self, image: np.ndarray) -> None:
        import av

        frame = av.VideoFrame.from_ndarray(image, format="rgb24")
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self.frames += 1

    def close(self, keep: bool = True) -> None:
        """Finish the file and move it into place (`keep`), or remove it."""
        try:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
        finally:
            self.source.close()
        if keep:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self._tmp, 0o666 & ~umask)  # as an ordinary new file, not mkstemp's 0600
            os.replace(self._tmp, self.options.path)
        elif os.path.exists(self._tmp):
            os.remove(self._tmp)
