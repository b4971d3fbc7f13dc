"""Conditions as data: the checks monitors, guards, FSM transitions and condition leaves use.

`base` holds the `Condition` base class and the registry; `robot` the robot's force, torque and
workspace conditions; `blackboard` tests of blackboard values; `logic` not / all / any. Task packages
add their own kinds (e.g. `skills.cutting.conditions`).
"""
