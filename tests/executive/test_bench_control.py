"""`hybridtree bench control`'s per-mode measurement: the controller, the full step, the minimal law and
the bare mj_step of the same loop are all timed, and a bare mj_step costs less than a control step
that contains one."""

from __future__ import annotations

import pytest

from executive.bench.control import measure_mode


@pytest.mark.slow
def test_a_mode_is_measured_with_the_host_s_floor_of_the_same_loop():
    out = measure_mode("cartesian", 400)
    assert set(out) == {"controller", "controller_cpu", "step", "minimal_osc", "floor"}
    for median, p99 in out.values():
        assert 0.0 < median <= p99
    assert out["floor"][0] < out["step"][0]
