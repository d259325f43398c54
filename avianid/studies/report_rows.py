"""The rows of ``avianid reproduce``'s report: one paper statement each, and the run that
collects them (:class:`Reproduction`)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Row:
    """One statement: ``paper`` and ``toolkit`` as text, ``agrees`` True/False/None
    (None: not checkable here), ``criterion`` how agreement was judged; ``cause``, for a
    row that does not agree, the measured explanation (or "unexplained: ...")."""

    section: str
    statement: str
    paper: str
    toolkit: str
    agrees: bool | None
    criterion: str = ""
    cause: str = ""
    fitted: bool = field(default=False, init=False)
    """The statement is one the bundled reconstructed kinematics were built to meet (a
    ``target_*`` key of the trial file, :data:`RECONSTRUCTION_TARGETS`): its agreement shows
    the fit held, not an independent confirmation.  Derived from the statement."""

    def __post_init__(self) -> None:
        # a verdict computed with numpy is a numpy bool, which `is True` does not match:
        # store a plain bool so that every count of the report sees it
        if self.agrees is not None:
            object.__setattr__(self, "agrees", bool(self.agrees))
        object.__setattr__(self, "fitted", self.statement in RECONSTRUCTION_TARGETS)


@dataclass
class Reproduction:
    """What one reproduction collects.

    rows: the report's statements, in report order.
    results: the result objects the figures, tables and replays are drawn from.
    timings_s: wall time of each step [s].
    """

    rows: list[Row] = field(default_factory=list)
    results: dict = field(default_factory=dict)
    timings_s: dict = field(default_factory=dict)


RECONSTRUCTION_TARGETS: dict[str, tuple[str, ...]] = {
    # the dove perch trial (data/kinematics/diamond_dove_perch.csv)
    "F_y/mg starts negative (grip pulls the body down)": ("target_fy_zero_crossing",),
    "F_y reaches 0 at t/T ~ 0.07": ("target_fy_zero_crossing",),
    "F_y/mg peaks at ~2": ("target_peak_fy_over_mg",),
    "F_x positive at first, turning negative at t/T ~ 0.7": ("target_fx_sign_change",),
    "torque T/(m g L_max) negative at the start of the countermovement":
        ("target_peak_torque_normalised",),
    "torque then positive, ~1.5 before the toes disengage": ("target_peak_torque_normalised",),
    "wings raise peak F_y by ~15 %": ("target_wing_effect_peak_fy",),
    "wings raise the torque by ~9 %": ("target_wing_effect_peak_torque",),
    "the grip extends the stable take-off angle by ~45 deg at disengagement":
        ("target_window_extension_deg",),
    # the guinea fowl ground trial (data/kinematics/guinea_fowl_ground.csv)
    "soft: CoP near the foot centre in the first 3 frames":
        ("target_soft_cop_offset_frames_1_3_over_foot",),
    "soft: rear toe leaves at the 4th frame, CoP just ahead of the front toe":
        ("target_soft_rear_toe_off_time_s", "target_soft_tipping_time_s",
         "target_soft_cop_ahead_of_front_toe_at_rear_toe_off_over_foot"),
    "soft: no stutter (narrowly)": ("target_soft_stutters", "target_soft_min_fy_over_mg_mid_push"),
    "firm: CoP rocks front -> rear -> front toe in the first 3 frames": ("target_firm_rocking_phases",),
    "firm: a stutter at t/T ~ 0.5 where vertical acceleration falls to -g":
        ("target_firm_first_stutter_over_toe_off", "target_firm_stutters"),
    "firm: the post-stutter touch-down gives F_y/mg > 20 at t/T ~ 0.6":
        ("target_firm_touchdown_peak_fy_over_mg", "target_firm_touchdown_peak_time_over_toe_off"),
    "firm takes off earlier than soft": ("target_firm_take_off_before_soft_s",),
    "hard: stutters like firm": ("target_hard_first_stutter_over_toe_off", "target_hard_stutters"),
    "take-off follows the 5th frame (frames 0.02 s apart)":
        ("target_take_off_time_min_s", "target_take_off_time_max_s"),
    "take-off speed and trajectory insensitive to stiffness":
        ("target_take_off_speed_spread", "target_take_off_angle_spread_deg"),
    "foot orientation just before take-off differs < 2 deg soft vs firm":
        ("target_foot_pitch_difference_soft_firm_deg",),
    "all tip onto the front toe before take-off": ("target_tipping_before_take_off",),
    "the leg keeps extending after take-off": ("target_leg_extension_rate_at_take_off_m_s",),
    "peak vertical force of the order of 5.3 body weights": ("target_soft_peak_fy_over_mg",),
}
"""Report statements the reconstructed kinematics were built to meet -> the trial files'
``target_*`` keys that encode them (every key of the bundled files is claimed here)."""


def verdict_counts(rows) -> dict[str, int]:
    """{"agree", "fitted" (of those agreeing), "disagree", "not_checkable", "rows"}."""
    return {"agree": sum(r.agrees is True for r in rows),
            "fitted": sum(r.agrees is True and bool(getattr(r, "fitted", False)) for r in rows),
            "disagree": sum(r.agrees is False for r in rows),
            "not_checkable": sum(r.agrees is None for r in rows), "rows": len(rows)}


FITTED_NOTE = "of them targets the reconstructed kinematics were built to meet"


def verdict_summary(rows) -> str:
    """'39 statements agree (22 of them targets ...), 11 do not, 1 not checkable here (of
    51)': the counts every form of the report gives (:func:`verdict_counts`)."""
    n = verdict_counts(rows)
    return (f"{n['agree']} statements agree ({n['fitted']} {FITTED_NOTE}), {n['disagree']} do "
            f"not, {n['not_checkable']} not checkable here (of {n['rows']})")
