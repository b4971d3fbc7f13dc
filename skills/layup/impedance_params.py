"""The impedance parameters the layup and collaborate skills both declare (paper 001 Table 1 defaults)."""

from __future__ import annotations

from skills.base import Param


def impedance_params(stiffness_doc: str, damping_doc: str, rotation_doc: str) -> tuple[Param, Param, Param]:
    """stiffness_N_m, damping_N_s_m and stiffness_rot_Nm_rad, with the bounds both skills use."""
    return (
        Param("stiffness_N_m", "vec3", default=(3000.0, 3000.0, 6000.0), unit="N/m", min=0.0, max=10000.0,
              doc=stiffness_doc),
        Param("damping_N_s_m", "vec3", default=(100.0, 100.0, 150.0), unit="N s/m", min=0.0, max=1000.0,
              doc=damping_doc),
        Param("stiffness_rot_Nm_rad", "float", default=150.0, unit="N m/rad", min=1.0, max=500.0,
              doc=rotation_doc),
    )
