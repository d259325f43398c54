"""Job results as flat, self-describing tables (for CSV files and notebooks).

Each function returns an ordered dict of equal-length columns whose names carry their
units (``_n``, ``_m``, ``_deg``, ``_over_mg`` ...).  Angles are written in degrees.
"""

from __future__ import annotations

import numpy as np

from ..stability import StabilityWindows, center_of_pressure_from_wrench
from .ground import GroundResult
from .perch import PerchResult


def _window_columns(w: StabilityWindows) -> dict[str, np.ndarray]:
    deg = np.degrees
    return {
        "acceleration_angle_deg": deg(w.acceleration_angle_rad),
        "window_rear_edge_deg": deg(w.rear_edge_rad),
        "window_front_edge_deg": deg(w.front_edge_rad),
        "zero_torque_window_rear_edge_deg": deg(w.zero_torque_rear_edge_rad),
        "zero_torque_window_front_edge_deg": deg(w.zero_torque_front_edge_rad),
        "window_margin_deg": deg(w.margin_rad),
        "window_extension_deg": w.extension_deg,
    }


def perch_columns(result: PerchResult) -> dict[str, np.ndarray]:
    """Perch time series: reactions (dimensional and normalised), CoM, CoP, windows.

    ``cop_flat_foot_x_m``: where the reaction's line of action meets the perch line
    (x_c + M / F_y, from the wrench), i.e. the CoP a non-gripping flat foot would need;
    the gripping foot's CoP is the contact itself (``contact_x_m``).
    """
    r = result.reactions
    cx, cy = r.contact_point_world
    cop = center_of_pressure_from_wrench(r.force_world, r.moment_contact + cx * r.force_world[:, 1]
                                         - cy * r.force_world[:, 0], y_ground=cy,
                                         body_weight_n=r.weight_n)
    cols = {
        "t_s": r.t,
        "t_over_T": r.t_over_T,
        "fx_n": r.force_world[:, 0],
        "fy_n": r.force_world[:, 1],
        "torque_nm": r.moment_contact,
        "fx_over_mg": r.force_over_weight[:, 0],
        "fy_over_mg": r.force_over_weight[:, 1],
        "torque_over_mgl": r.torque_normalised,
        "com_x_m": r.com_position_world[:, 0],
        "com_y_m": r.com_position_world[:, 1],
        "com_ax_m_s2": r.com_acceleration_world[:, 0],
        "com_ay_m_s2": r.com_acceleration_world[:, 1],
        "contact_x_m": np.full(r.t.shape, cx),
        "cop_flat_foot_x_m": cop,
    }
    cols.update(_window_columns(result.windows))
    for j, name in enumerate(r.joint_names):
        cols[f"torque_{name}_nm"] = r.joint_torques[:, j]
    return cols


def ground_columns(result: GroundResult, toe_off_time_s: float | None = None) -> dict:
    """Ground simulation time series: root, CoM, per-toe and net forces, CoP, windows."""
    s = result.simulation
    W = s.total_mass_kg * 9.81
    T = toe_off_time_s or s.summary.take_off_time_s
    cols = {"t_s": s.t}
    if T:
        cols["t_over_T"] = s.t / T
    cols.update({
        "root_x_m": s.q[:, 0], "root_y_m": s.q[:, 1],
        "foot_pitch_deg": np.degrees(s.foot_pitch), "body_pitch_deg": np.degrees(s.body_pitch),
        "com_x_m": s.com_position[:, 0], "com_y_m": s.com_position[:, 1],
        "com_vx_m_s": s.com_velocity[:, 0], "com_vy_m_s": s.com_velocity[:, 1],
        "com_ax_m_s2": s.com_acceleration[:, 0], "com_ay_m_s2": s.com_acceleration[:, 1],
    })
    for k, name in enumerate(s.contact_names):
        cols[f"{name}_fx_n"] = s.contact_force[:, k, 0]
        cols[f"{name}_fy_n"] = s.contact_force[:, k, 1]
        cols[f"{name}_x_m"] = s.contact_position[:, k, 0]
        cols[f"{name}_y_m"] = s.contact_position[:, k, 1]
    cols.update({
        "grf_x_n": s.grf[:, 0], "grf_y_n": s.grf[:, 1],
        "grf_y_over_mg": s.grf[:, 1] / W,
        "grf_moment_origin_nm": s.grf_moment_origin,
        "cop_x_m": s.cop_x,
    })
    cols.update(_window_columns(result.windows))
    return cols
