"""The human summaries the ``avianid`` command prints, from a job's JSON ``info``."""

from __future__ import annotations


def _when(x) -> str:
    return "none" if x is None else f"{x:.4f} s"


def _force_plate_line(info: dict) -> list[str]:
    fp = info.get("force_plate")
    if not fp:
        return []
    how = "estimated from F_y" if fp["time_offset_estimated"] else "given"
    cop = (f", CoP {1e3 * fp['rms_error_cop_x_m']:.1f} mm" if fp.get("rms_error_cop_x_m") is not None
           else "")
    return [f"  force plate {fp['source']}: time offset {1e3 * fp['time_offset_s']:.2f} ms ({how}); "
            f"RMS error F_x {fp['rms_error_fx_over_weight']:.3f}, F_y {fp['rms_error_fy_over_weight']:.3f} "
            f"m g{cop}; R^2 of F_y {fp['r2_fy']:.3f}; peak F_y measured "
            f"{fp['peak_fy_measured_over_weight']:.3f}, predicted "
            f"{fp['peak_fy_predicted_over_weight']:.3f} m g"] + [
        f"  force plate warning: {w}" for w in fp.get("warnings", ())]


def _warning_lines(info: dict) -> list[str]:
    return [f"  warning: {w}" for w in info.get("warnings") or ()]


def _wings_line(info: dict) -> str:
    if "wings" not in info:
        return "  wings: not recorded"
    why = f" ({info['wings_reason']})" if info.get("wings_reason") else ""
    return f"  wings: {'yes' if info['wings'] else 'no'}{why}"


def format_model_info(info: dict) -> str:
    """``avianid info``'s text.

    info: the dict :func:`avianid.jobs.model_info.model_info` returns.
    """
    lines: list[str] = []
    add = lines.append
    a, b = info["body_semi_axes_m"]
    add(f"{info['species']} ({info['scientific_name']}) from {info['source_file']}")
    add(f"  mass {info['mass_kg']:g} kg; body {info['body_mass_kg']:.4g} kg with wings "
        f"({info['wing_mass_kg_each']:.4g} kg per wing), spheroid a={a:.4g} m, b={b:.4g} m")
    add("  body inertia about CoG (x, y, z) [kg m^2]: "
        + ", ".join(f"{v:.4g}" for v in info["body_inertia_about_cog_kg_m2"]))
    if "body_mass_kg_no_wings" in info:
        add(f"  without wings (their mass lumped into the body): body "
            f"{info['body_mass_kg_no_wings']:.4g} kg, inertia about CoG "
            + ", ".join(f"{v:.4g}" for v in info["body_inertia_about_cog_kg_m2_no_wings"]))
    seg = info["segment_lengths_m"]
    add("  leg segments [m]: " + ", ".join(f"{k} {v:.4g}" for k, v in seg.items()))
    add(f"  L_max = {info['leg_length_max_m']:.4g} m ({info['leg_length_max_definition']})")
    add(f"  joints ({len(info['joints'])}): {', '.join(info['joints'])}")
    add(f"  nq: perch {info['nq_perch']}, ground {info['nq_ground']} (without wings: perch "
        f"{info['nq_perch_no_wings']}, ground {info['nq_ground_no_wings']})")
    return "\n".join(lines)


def format_perch(info: dict) -> str:
    """``avianid perch``'s text.

    info: a :class:`avianid.jobs.perch.PerchJob`'s ``info`` (its ``run.json``).
    """
    lines: list[str] = []
    add = lines.append
    tag = "RECONSTRUCTED kinematics" if info["reconstructed"] else "kinematics"
    add(f"perch take-off of {info['species']} ({tag}: {info['kinematics']})")
    add(_wings_line(info))
    add(f"  toe-off time T = {info['toe_off_time_s']:g} s; figures over t/T <= "
        f"{info['valid_region_t_over_T']} (the perch model ignores toe disengagement)")
    add(f"  vertical force F_y/mg: min {info['min_vertical_force_over_weight']:.3f}, "
        f"zero crossing at t/T = {info['vertical_force_zero_crossing_over_T']:.3f}, "
        f"peak {info['peak_vertical_force_over_weight']:.3f}")
    add(f"  horizontal force F_x turns negative at t/T = "
        f"{info['horizontal_force_turns_negative_over_T']:.3f}")
    signs = info.get("sign_changes")
    if signs:
        fx, fy = signs["horizontal_force"], signs["vertical_force"]
        add(f"  (a crossing counts when the new sign holds >= {signs['min_hold_over_T']:g} T; "
            f"longest F_x > 0 {fx['longest_positive_interval_over_T']:.3f} T, F_x < 0 "
            f"{fx['longest_negative_interval_over_T']:.3f} T, F_y > 0 "
            f"{fy['longest_positive_interval_over_T']:.3f} T)")
    add(f"  grip torque T/(m g L_max): min {info['min_grip_torque_normalised']:.3f}, "
        f"peak {info['peak_grip_torque_normalised']:.3f} (positive nose-up)")
    add(f"  window extension by the grip at t/T = 0.7: "
        f"{info['window_extension_deg_at_disengagement']:.1f} deg")
    if "wing_effect_peak_vertical_force" in info:
        add(f"  wings: peak F_y {100 * info['wing_effect_peak_vertical_force']:+.1f} %, "
            f"peak torque {100 * info['wing_effect_peak_grip_torque']:+.1f} %")
    lines += _warning_lines(info)
    lines += _force_plate_line(info)
    return "\n".join(lines)


def format_ground(info: dict) -> str:
    """``avianid ground``'s text.

    info: a :class:`avianid.jobs.ground.GroundJob`'s ``info`` (its ``run.json``).
    """
    lines: list[str] = []
    add = lines.append
    tag = "RECONSTRUCTED kinematics" if info["reconstructed"] else "kinematics"
    add(f"ground take-off of {info['species']} on {info['stiffness']} ground "
        f"({info['stiffness_n_per_m']:g} N/m; {tag}: {info['kinematics']})")
    add(_wings_line(info))
    if info["took_off"]:
        add(f"  take-off at {info['take_off_time_s']:.4f} s: speed "
            f"{info['take_off_speed_m_s']:.3f} m/s at {info['take_off_angle_deg']:.1f} deg; "
            f"body pitch {info['body_pitch_at_take_off_deg']:.1f} deg, pitch rate "
            f"{info['pitch_rate_at_take_off_deg_s']:.0f} deg/s")
        if info.get("flight_start_time_s") is not None:
            dt_ms = 1e3 * (info["flight_start_time_s"] - info["take_off_time_s"])
            add(f"  free flight from {info['flight_start_time_s']:.4f} s ({dt_ms:.1f} ms later, no "
                f"toe below the surface): {info['flight_speed_m_s']:.3f} m/s at "
                f"{info['flight_angle_deg']:.2f} deg carried back to take-off "
                f"({100 * (info['flight_speed_m_s'] / info['take_off_speed_m_s'] - 1):+.2f} %, "
                f"{info['flight_angle_deg'] - info['take_off_angle_deg']:+.2f} deg)")
    else:
        add("  no take-off before the end of the kinematics")
    add(f"  rear toe off: {_when(info['rear_toe_off_time_s'])}; tipping onto the front toe: "
        f"{_when(info['tipping_time_s'])}")
    stutters = ", ".join(f"{x:.4f}" for x in info["stutter_times_s"])
    add(f"  stutter: {('yes, at ' + stutters + ' s') if info['stutter'] else 'no'}")
    add(f"  peak vertical force {info['peak_vertical_force_over_weight']:.2f} body weights; "
        f"max slip {100 * info['max_slip_over_toe_length']:.2f} % of the toe length"
        + (f" (rear to front toe, {1e3 * info['toe_span_m']:.1f} mm)" if info.get("toe_span_m") else ""))
    if info.get("friction") is not None:
        mu = f", mu {info['mu']:g}" if info.get("mu") is not None else ""
        where = info.get("peak_vertical_force_located")
        slips = info.get("max_slip_per_toe_over_toe_length") or {}
        add(f"  friction {info['friction']}{mu}; peak located at: {where}; peak |F_x| "
            f"{info.get('peak_horizontal_force_over_weight') or float('nan'):.1f} body weights; slip "
            + ", ".join(f"{k} {100 * v:.2f} %" for k, v in slips.items()))
    lines += _warning_lines(info)
    if info["actuation"] != "kinematic":
        add(f"  joints {info['actuation_setting']}: tracking error RMS "
            f"{info['tracking_rms_deg']:.3f} deg, max {info['tracking_max_deg']:.3f} deg")
    if info["foot"] != "rigid":
        add(f"  foot: {info['foot']} (passive hallux and interphalangeal joints, "
            f"{info['foot_options']['stiffness_n_m_per_rad']:g} N m/rad)")
    add(f"  {info['integrator']}: {info['dynamics_evaluations']} dynamics evaluations in "
        f"{info['wall_time_s']:.3f} s")
    lines += _force_plate_line(info)
    return "\n".join(lines)


__all__ = ["format_ground", "format_model_info", "format_perch"]
