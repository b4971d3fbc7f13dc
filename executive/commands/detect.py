"""`hybridtree detect [--scene NAME] [--object NAME] [--seed N] --out DIR`: what the robot sees.

Builds the scene, renders one RGB-D frame from its camera, runs the detector (with the calibration
file, never the simulator's camera pose) and writes DIR/annotated.png (boxes, classes, cutting
points), DIR/rgb.png and DIR/detections.json. The folder is written in full or not at all.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from executive.commands import options
from skills.tasks import camera_scene


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "detect",
        help="render the scene camera, detect the objects and write the annotated image and JSON",
        description="Render one RGB-D frame of the scene, detect and classify the objects on the board, "
        "compute their cutting points, and write OUT/annotated.png, OUT/rgb.png and OUT/detections.json.",
    )
    p.add_argument("--scene", default=camera_scene(),
                   help=f"scene preset (default {camera_scene()}, the first task's camera scene)")
    p.add_argument(
        "--object", metavar="NAME", help="object placed in the scene (default: drawn from the seed)"
    )
    p.add_argument("--seed", type=options.seed, default=0,
                   help="scene seed: object pose and colour (default 0)")
    p.add_argument(
        "--calibration", metavar="FILE", help="calibration file (default: the scene's shipped one)"
    )
    p.add_argument("--detector", metavar="YAML", help="detector configuration file ({detector: {type: ...}})")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.set_defaults(run=run)


def _detector_config(path: str | None) -> dict | None:
    if path is None:
        return None
    import yaml

    try:
        doc = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read detector configuration {path}: {exc}") from exc
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a mapping with a `detector:` entry")
    return doc.get("detector", doc)


def run(args: argparse.Namespace) -> int:
    import cv2

    from executive.output import RunFolder, prepare_output_folder
    from perception.calibration.file import default_calibration_path, load_calibration
    from perception.detection import make_detector
    from perception.detection.draw import annotate
    from perception.projection import project_robot_points
    from sim.scene import load_preset
    from sim.session import open_session

    try:
        prepare_output_folder(args.out)
        load_preset(args.scene)  # an unknown scene is named as such, before its calibration is looked for
        cal = load_calibration(args.calibration or default_calibration_path(args.scene))
        detector = make_detector(_detector_config(args.detector), cal)
        session = open_session(args.scene, seed=args.seed, object_name=args.object)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    try:
        if session.camera is None:
            print(f"error: scene {args.scene!r} has no camera", file=sys.stderr)
            return 1
        rgb, depth = session.camera.rgb(), session.camera.depth_m()
        detections = detector.detect(rgb, depth)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        session.close()
    with RunFolder(args.out) as folder:
        cv2.imwrite(folder.path("rgb.png"), rgb[:, :, ::-1])
        def project(points):
            return project_robot_points(cal.intrinsics, cal.T_robot_camera, points)

        cv2.imwrite(folder.path("annotated.png"), annotate(rgb, detections, project)[:, :, ::-1])
        folder.write_json(
            "detections.json",
            {
                "scene": args.scene,
                "object": args.object,
                "seed": args.seed,
                "calibration": str(args.calibration or default_calibration_path(args.scene).name),
                "detections": [d.as_dict() for d in detections],
            },
        )
        folder.commit()
    for d in detections:
        print(d.summary())
    if not detections:
        print("nothing detected on the board")
    print(f"wrote {args.out}")
    return 0
