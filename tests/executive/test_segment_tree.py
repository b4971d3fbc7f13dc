"""The fsm tree text `hybridtree segment` writes, for a recipe without monitor and finale."""

import yaml
from grating_synthetic import demonstrations

from executive.segment import tree_text
from skills.fsm_recipe import FsmRecipe, TreeParam
from skills.learning.segmentation import DemoData, segment
from skills.learning.state_models import fit_state_models
from skills.tasks import Task

RECIPE = FsmRecipe(tree_name="toy", scene="toy_scene", mode="cartesian",
                   skills={"reach": "reach", "contact": "press"},
                   params={"n": TreeParam(2, "a parameter")})


def test_states_follow_the_segmentation_and_transitions_are_generic():
    demos = demonstrations(1, 3, paused=False)
    data = [DemoData(d.x, d.F, {k: (f.rotation, f.translation) for k, f in d.frames.items()}) for d in demos]
    seg = segment(data)
    states = fit_state_models(data, [d.q for d in demos], seg, 0.01)
    names = ["reach_grater", "press", "reach_bowl"]
    text = tree_text(Task("toy", "a toy task"), RECIPE, seg, states, names,
                     [f"{i:02d}" for i in range(len(demos))], "demos")
    tree = yaml.safe_load(text.replace("{on:", "{'on':").replace("- on:", "- 'on':"))
    assert tree["name"] == "toy" and tree["params"] == {"n": 2}
    fsm = tree["root"]["sequence"]["children"][0]["fsm"]
    assert fsm["initial"] == "reach_grater"
    st = fsm["states"]
    assert list(st) == ["reach_grater", "press", "reach_bowl", "done", "failed"]
    assert st["reach_grater"]["do"]["reach"]["frame"] == "grater"
    assert st["press"]["do"]["press"]["variables"] == ["position", "position", "force"]
    assert st["press"]["transitions"] == [{"on": "success", "to": "reach_bowl"},
                                          {"on": "failure", "to": "failed"}]
    assert st["reach_bowl"]["transitions"][0] == {"on": "success", "to": "done"}
    assert "# state 2: frame grater; variables of interest: x position, y position, z force" in text
