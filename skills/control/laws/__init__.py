"""Control laws of the shared controller, one module per law, registered by name.

cartesian  Cartesian impedance with null-space posture (paper 001), `laws/cartesian.py`.
joint      joint variable stiffness (paper 000 Eq. 22-24), `laws/joint_vs.py`.
position   joint position control (baseline), `laws/position.py`.
qp         QP-tuned stiffness and damping for a desired force, with an energy tank (paper 002), `laws/qp.py`;
qp_notank  the same without the tank constraint (ablation).
hybrid     paper 003 Eq. 7: per-axis lambda-weighted stiffness plus a force, in a selection frame,
           `laws/hybrid.py`.

A new law is a module with a `ControlLaw` subclass (see `laws/base.py`) and one line below.
"""

from skills.control.laws.base import ControlLaw, LawContext, ReferenceTargets
from skills.control.laws.cartesian import CartesianImpedance
from skills.control.laws.hybrid import HybridImpedance
from skills.control.laws.joint_vs import JointVariableStiffness
from skills.control.laws.position import JointPosition
from skills.control.laws.qp import QpImpedance, QpImpedanceWithoutTank
from skills.control.registry import law_class, law_names, register_law, unregister_law

register_law(CartesianImpedance)
register_law(JointVariableStiffness)
register_law(JointPosition)
register_law(QpImpedance)
register_law(QpImpedanceWithoutTank)
register_law(HybridImpedance)

__all__ = ["ControlLaw", "LawContext", "ReferenceTargets", "law_class", "law_names", "register_law",
           "unregister_law"]
