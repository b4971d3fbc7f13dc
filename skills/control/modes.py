"""Controller modes: the names a tree YAML (`controller: {mode: NAME}`) or `--mode` may choose.

A mode is a stiffness source and a law (`skills.control.registry.ControllerMode`):

cartesian  reference stiffness, Cartesian impedance with null-space posture (paper 001).
joint_vs   reference stiffness, joint-space variable stiffness K_j = K_min + (K_jr - K_min)^2 /
           (K_max - K_min), K_jr = J^T K J (paper 000 Eq. 22-24).
aic        adaptive impedance: the skill's (learned, varying) stiffness, used as given.
hic        constant high impedance baseline (the reference stiffness replaced by a high constant).
lic        constant low impedance baseline (the reference stiffness replaced by a low constant).
fixed      fixed impedance baseline: one constant stiffness chosen in the controller settings.
position   stiff joint-space position control tracking the inverse-kinematics joints of the reference.
qp         paper 002: per control step a QP chooses the diagonal stiffness and damping that produce the
           reference's desired force, inside an energy tank (law `qp`).
qp_notank  the qp law without the tank constraint (ablation; the tank is still booked).
constant   paper 002's baseline: constant translational stiffness 500 N/m, applied by `law`.
kmax       paper 002's baseline: the QP's k_max (5000 N/m) all the time, applied by `law`.
amp        paper 003's learned behaviour: the reference's stiffness, lambda and force, law `hybrid`
           (Eq. 7).
pos        paper 003's position-control baseline: skills replay their recorded demonstration
           segment, stiff joint position control (law `position`).
imp        paper 003's fixed-impedance baseline: skills replay their recorded demonstration segment
           with the configured constant stiffness (`fixed` settings), Cartesian impedance, no force
           term.

aic, hic, lic and fixed choose the stiffness; the controller's `law` setting chooses how it is applied
(`cartesian`, as mode cartesian, or `joint`, as mode joint_vs), so a comparison of the three runs one
law with three stiffness sources. A new mode is one `register_mode` line.
"""

from __future__ import annotations

from skills.control.registry import ControllerMode, mode_names, register_mode

DEFAULT_MODE = "cartesian"

for _mode in (
    ControllerMode("cartesian", "reference", "cartesian", "Cartesian impedance, the reference's stiffness"),
    ControllerMode("joint_vs", "reference", "joint", "joint variable stiffness, the reference's stiffness"),
    ControllerMode("aic", "reference", None, "adaptive: the reference's stiffness, applied by `law`"),
    ControllerMode("hic", "hic", None, "constant high stiffness, applied by `law`"),
    ControllerMode("lic", "lic", None, "constant low stiffness, applied by `law`"),
    ControllerMode("fixed", "fixed", None, "configured constant stiffness, applied by `law`"),
    ControllerMode("position", "reference", "position", "joint position control (baseline)"),
    ControllerMode("qp", "reference", "qp", "QP stiffness/damping for the desired force, energy tank"),
    ControllerMode("qp_notank", "reference", "qp_notank", "qp without the tank constraint (ablation)"),
    ControllerMode("constant", "constant", None, "constant stiffness 500 N/m, applied by `law`"),
    ControllerMode("kmax", "kmax", None, "stiffness k_max 5000 N/m, applied by `law`"),
    ControllerMode("amp", "reference", "hybrid", "hybrid lambda law (paper 003 Eq. 7), learned behaviour"),
    ControllerMode("pos", "reference", "position", "replay of a demonstration, joint position control",
                   replays_demonstration=True),
    ControllerMode("imp", "fixed", "cartesian", "replay of a demonstration, fixed impedance",
                   replays_demonstration=True),
):
    register_mode(_mode)

__all__ = ["DEFAULT_MODE", "ControllerMode", "mode_names", "register_mode"]
