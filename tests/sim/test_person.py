"""The on-site person's push (`sim.person`): its share of the tool's applied wrench, and its start."""

import mujoco
import numpy as np

from sim.person import PersonParams, PersonPush

MODEL_XML = """
<mujoco><worldbody><body name="tool" pos="0.4 0 0.2"><freejoint/>
  <geom type="sphere" size="0.01" mass="0.1" pos="0 0 -0.02"/><site name="tcp" pos="0 0 -0.05"/>
</body></worldbody></mujoco>"""


def _tool():
    model = mujoco.MjModel.from_xml_string(MODEL_XML)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return model, data, model.body("tool").id


def test_the_push_keeps_the_wrench_other_hooks_apply_to_the_tool():
    model, data, tool = _tool()
    push = PersonPush(model, data, PersonParams(start_s=0.0, duration_s=1.0, force_N=(0.0, 5.0, 0.0),
                                                ramp_s=0.0))
    contact = np.array([1.0, -2.0, 3.0, 0.1, 0.2, 0.3])  # what a contact model added to the tool
    data.xfrc_applied[tool] += contact
    for t_s in (0.5, 0.6, 1.5):  # pushing, pushing, done
        data.time = t_s
        push(model, data)
    np.testing.assert_allclose(data.xfrc_applied[tool], contact, atol=1e-15)
    data.time = 0.5
    push(model, data)
    assert data.xfrc_applied[tool][1] == contact[1] + 5.0


def test_a_push_given_a_position_starts_when_the_tcp_reaches_it():
    model, data, tool = _tool()
    push = PersonPush(model, data, PersonParams(start_s=0.0, start_x_m=0.45, duration_s=0.3,
                                                force_N=(0.0, 5.0, 0.0), ramp_s=0.0))
    data.time = 1.0
    push(model, data)  # the TCP is at x = 0.4
    assert push.start_s is None and not data.xfrc_applied[tool].any()
    data.qpos[0] += 0.06  # the tool moved 6 cm along x
    mujoco.mj_kinematics(model, data)
    data.time = 2.0
    push(model, data)
    assert push.start_s == 2.0
    data.time = 2.1
    push(model, data)
    assert data.xfrc_applied[tool][1] == 5.0
    data.time = 2.4
    push(model, data)
    assert not data.xfrc_applied[tool].any()
