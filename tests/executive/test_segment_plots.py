"""The segmentation plots (paper 003 Fig. 8 and Fig. 3/4 style) are written from a segmentation."""

from grating_synthetic import demonstrations

from executive.segment_plots import write_segmentation_plots
from skills.learning.segmentation import DemoData, segment


def test_segmentation_and_criteria_plots_are_written(tmp_path):
    demos = demonstrations(1, 2, paused=False)
    data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}) for d in demos]
    names = write_segmentation_plots(segment(data), data, 0.01, str(tmp_path))
    assert names == ["segmentation.png", "criteria.png"]
    for name in names:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
