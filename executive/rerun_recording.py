"""`run --rerun FILE.rrd`: a recording of the run for the Rerun viewer (`rerun FILE.rrd`).

On one timeline, `run_time` (s of run time), at every tick: the tool pose (`world/tool`), the
controller's reference (`world/reference`), the simulator's force on the tool (`force/contact_N`),
the controller's stiffness (`stiffness/K_xx`, `K_yy`, `K_zz`, N/m), the node status changes and the
tree's events (`tree/status`, `tree/events`), and every image the camera gave a skill (`camera/rgb`,
when it was taken). The recording only reads the run: a recorded run is the same run. It is written
next to its destination and moved there when complete.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any

import numpy as np

from executive.replay import describe_event

__all__ = ["RerunRecording"]


class RerunRecording:
    """Observes a run tick by tick (`__call__` with each trace entry); `close` finishes the file."""

    def __init__(self, session: Any, path: str, title: str = "hybridtree") -> None:
        try:
            import rerun as rr
        except ImportError as exc:
            raise RuntimeError("--rerun needs the Rerun SDK: pip install -e '.[rerun]'") from exc
        self.rr = rr
        self.session = session
        self.path = path
        folder = os.path.dirname(os.path.abspath(path))
        handle, self._tmp = tempfile.mkstemp(prefix=".rerun-", suffix=".rrd", dir=folder)
        os.close(handle)
        self.rec = rr.RecordingStream(application_id="hybridtree", recording_id=title)
        self.rec.save(self._tmp)
        self._t = 0.0
        camera = getattr(session, "camera", None)
        if camera is not None and hasattr(camera, "rgb"):
            take = camera.rgb

            def rgb() -> np.ndarray:
                image = take()
                self.rec.set_time("run_time", duration=self._t)
                self.rec.log("camera/rgb", rr.Image(image))
                return image

            camera.rgb = rgb

    def __call__(self, entry: dict[str, Any]) -> None:
        rr, rec = self.rr, self.rec
        self._t = float(entry["t"])
        rec.set_time("run_time", duration=self._t)
        controller = self.session.robot.controller
        rec.log("world/tool", rr.Transform3D(translation=np.asarray(controller.dyn.position),
                                             mat3x3=np.asarray(controller.dyn.rotation)))
        rec.log("world/reference", rr.Points3D([np.asarray(controller.smoother.p)], radii=0.004))
        force = float(np.linalg.norm(self.session.robot.force_on_tool_truth()))
        rec.log("force/contact_N", rr.Scalars(force))
        K = np.asarray(controller.smoother.K)[:3, :3]
        for i, axis in enumerate("xyz"):
            rec.log(f"stiffness/K_{axis}{axis}", rr.Scalars(float(K[i, i])))
        for node, status in entry.get("status", {}).items():
            rec.log("tree/status", rr.TextLog(f"{node}: {status}"))
        for event in entry.get("events", ()):
            rec.log("tree/events", rr.TextLog(describe_event(event)))

    def close(self, keep: bool = True) -> None:
        """Finish the file and move it into place (`keep`), or remove it."""
        self.rec.flush()
        self.rec.disconnect()
        if keep:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self._tmp, 0o666 & ~umask)
            os.replace(self._tmp, self.path)
        elif os.path.exists(self._tmp):
            os.remove(self._tmp)
