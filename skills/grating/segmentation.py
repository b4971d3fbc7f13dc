"""How the grating task's segmented demonstrations become its fsm tree (`hybridtree segment`).

Reaching states are played by `reach`, the contact state by `grate` (one pass per activation, the
fsm loops it until the pass count is reached or an end condition holds: the tool's height above the
blades at the end of a pass below `min_height_m` (the vegetable used up), or the pass's mean normal
force below `force_min_N` (nothing left to bite)). The tree first locates the
grater and the bowl from their markers (the states' frames come from perception) and ends by
releasing the remains over the bowl.
"""

from skills.fsm_recipe import FsmRecipe, TreeParam

RECIPE = FsmRecipe(
    tree_name="grating",
    scene="grating_table",
    mode="amp",
    skills={"reach": "reach", "contact": "grate"},
    stiffness_N_m={"reach": 800.0, "contact": 1500.0},
    prelude=({"locate": {"name": "locate_$frame", "marker": "$frame", "out": "$frame"}},),
    record=("grating", {"passes": 0, "height_m": 1.0, "force_mean_N": 0.0}),
    contact_fields={"force_min_N": "params.force_min_N", "force_max_N": "params.force_max_N"},
    contact_transitions=(
        {"on": "success", "if": {"compare": {"key": "grating.passes", "op": ">=", "value": "params.passes"}},
         "to": "$next"},
        {"on": "success", "if": {"compare": {"key": "grating.height_m", "op": "<=",
                                             "value": "params.min_height_m"}}, "to": "$next"},
        {"on": "success", "if": {"compare": {"key": "grating.force_mean_N", "op": "<",
                                             "value": "params.force_min_N"}}, "to": "$next"},
        {"on": "success", "to": "$self"},
    ),
    finale=("release", {"release": {}}),
    abort_if=("vegetable_broken",),
    params={
        "passes": TreeParam(5, "grating passes before carrying the remains to the bowl"),
        "min_height_m": TreeParam(0.03, "end condition: stop grating when the tool is this close to the "
                                        "blades (the vegetable used up)"),
        "force_min_N": TreeParam(2.0, "force band: the learned normal force is clipped to "
                                      "[force_min_N, force_max_N]; a pass pressing less on average "
                                      "ends grating"),
        "force_max_N": TreeParam(25.0, "(keep it below the softest vegetable's break force)"),
    },
    header=("Grating (paper 003), generated from demonstrations by `hybridtree segment`: locate the\n"
            "grater and the bowl from their markers, then the finite-state machine of the segmented\n"
            "states (reach the grater, grate pass after pass, reach the bowl) and release the remains.\n"
            "Edit freely: the pass count, the force band, a state's stiffness (`hybridtree validate`).\n"
            "Run:  hybridtree run trees/grating.yaml --object carrot --seed 10"),
)
