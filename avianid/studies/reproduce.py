"""``avianid reproduce``: the paper, end to end, on the bundled data, with a report.

:func:`run_reproduction` computes every study and returns a :class:`Reproduction`: the
result objects (for figures and replays, which the CLI draws through the viz leaf) and
one :class:`Row` per statement of REFERENCE.md's "paper's own statements" -- the paper's
value, the toolkit's value and whether they agree under a stated criterion.

The bundled kinematics are RECONSTRUCTIONS made to show what the paper reports (their
metadata list the targets); agreement on those rows shows the toolkit reproduces the
paper's mechanics with such kinematics, not that the reconstructions are the birds'.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from ..conventions import G
from ..jobs.ground import GroundResult, run_ground
from ..jobs.perch import run_perch
from ..kinematics.trials import DEFAULT_TRIALS, load_trial
from ..model.bird import build_model, load_bird
from ..simulate import SimulationSettings
from .report_rows import Reproduction, Row, verdict_summary
from .reproduce_causes import (
    SENSITIVITY_VARIANTS,
    SLIP_STATEMENT,
    _Runs,
    causes_and_friction,
    friction_markdown,
)
from .reproduce_compliance import (
    COMPLIANCE_FOOT_STIFFNESS_N_M_PER_RAD,
    COMPLIANCE_JOINT_STIFFNESS_OVER_MGL,
    COMPLIANCE_PD_GAINS_N_M_PER_RAD,
    compliance_rows,
)

STIFFNESSES = ("soft", "firm", "hard")
FRAME_GF_S = 0.02
"""Fig. 10 frame interval [s] (guinea fowl); frame k (1-based) is at (k - 1) * 0.02 s."""


class _Progress:
    """A minimal progress bar on stderr (one line, no dependency)."""

    def __init__(self, total: int, stream=None, enabled: bool = True):
        self.total, self.done, self.stream, self.enabled = total, 0, stream or sys.stderr, enabled
        self.t0 = time.perf_counter()

    def step(self, label: str):
        self.done += 1
        if self.enabled:
            n = 30 * self.done // self.total
            self.stream.write(f"\r[{'#' * n}{'.' * (30 - n)}] {self.done}/{self.total} "
                              f"{time.perf_counter() - self.t0:5.1f} s  {label:<40}")
            self.stream.flush()
            if self.done == self.total:
                self.stream.write("\n")


def _fmt(x, nd=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{nd}g}" if isinstance(x, float) else str(x)


def _near(x, target, tol):
    return x is not None and math.isfinite(x) and abs(x - target) <= tol


# ----------------------------------------------------------------------------------- steps
def stability_map_rows(rep: Reproduction):
    from ..stability import stability_map

    z = stability_map(1.0, 0.0, [90.0, 45.0])
    up, down = stability_map(1.0, 0.5, [45.0]), stability_map(1.0, -0.5, [45.0])
    rep.results["stability_maps"] = [stability_map(1.0, r) for r in (-0.5, 0.0, 0.5)]
    sec = "stability map (sec. 2.3, fig. 5), y'_B = 1"
    rep.rows += [
        Row(sec, "vertical acceleration, zero torque: stable CoG range", "[0, 1]",
            f"[{z.x_aft[0]:.3g}, {z.x_fore[0]:.3g}]",
            _near(z.x_aft[0], 0, 1e-9) and _near(z.x_fore[0], 1, 1e-9), "to 1e-9"),
        Row(sec, "45 deg, zero torque: stable CoG range", "[1, 2]",
            f"[{z.x_aft[1]:.3g}, {z.x_fore[1]:.3g}]",
            _near(z.x_aft[1], 1, 1e-9) and _near(z.x_fore[1], 2, 1e-9), "to 1e-9"),
        Row(sec, "nose-up torque shifts the range aft, nose-down forward", "aft / forward",
            f"T' = +0.5: {up.x_aft[0]:.3g}; T' = -0.5: {down.x_aft[0]:.3g} (zero: "
            f"{z.x_aft[1]:.3g})", bool(up.x_aft[0] < z.x_aft[1] < down.x_aft[0]), "ordering"),
    ]


def analytic_rows(rep: Reproduction):
    from ..analytic import (
        fig3_cases,
        fig6_cases,
        massless_leg_jump,
        planar_tipping,
        spring_leg_jump,
        spring_stutter_case,
    )
    from ..model.toy_jumper import ToyJumper, analytic_tipping_time, figure_6_motion, toy_jumper_urdf_string
    from ..simulate import simulate

    cases = fig3_cases()
    jumps = {k: massless_leg_jump(p, 1.0, 0.2) for k, p in cases.items()}
    spring = spring_leg_jump(**spring_stutter_case())
    rep.results["toe_off"] = {"fig. 3a: lock": jumps["a_lock"],
                              "fig. 3b: braking": jumps["b_braking"],
                              "spring leg, stutter": spring}
    jumpers = fig6_cases()
    tips = {k: planar_tipping(j) for k, j in jumpers.items()}
    rep.results["tipping"] = (tips, jumpers)
    sec = "analytical jumpers (sec. 2.3, figs. 3, 6)"
    a, b = jumps["a_lock"], jumps["b_braking"]
    lock_t = cases["a_lock"].lock_times[0]
    b_leg = float(np.interp(b.toe_off_times[0], b.t, b.leg_length))
    rep.rows += [
        Row(sec, "fig. 3a: constant extension then lock: toe-off at the lock", "at lock",
            f"toe-off {a.toe_off_times[0]:.4f} s, lock {lock_t:.4f} s",
            _near(a.toe_off_times[0], lock_t, 1e-9), "to 1e-9 s"),
        Row(sec, "fig. 3b: deceleration past -g: toe-off before full extension",
            "before full extension", f"leg {1000 * b_leg:.1f} mm of "
            f"{1000 * cases['b_braking'].length(np.array([1.0]))[0]:.0f} mm at toe-off",
            bool(b_leg < cases["b_braking"].length(np.array([1.0]))[0] - 1e-6), "leg shorter"),
        Row(sec, "spring leg: toe-off after peak velocity; a profile that stutters",
            "after peak; several toe-offs",
            f"{len(spring.toe_off_times)} toe-offs; speed at first toe-off "
            f"{spring.toe_off_velocities[0]:.3f} < peak {np.max(spring.ydot):.3f} m/s",
            bool(len(spring.toe_off_times) >= 2
                 and spring.toe_off_velocities[0] < np.max(spring.ydot)), ">= 2 toe-offs"),
    ]
    # fig. 6 through the same engine as the birds: the toy jumper
    toy = ToyJumper()
    model = build_model(toy_jumper_urdf_string(toy), "ground")
    st = SimulationSettings(integrator="adaptive")
    out = []
    ok = True
    for case in ("a", "b", "c"):
        m = figure_6_motion(case)
        sim = simulate(model.model, m, 1e6, settings=st)
        t_an = analytic_tipping_time(toy, m)
        t_sim = sim.summary.tipping_time_s or sim.summary.rear_toe_off_time_s
        out.append(f"{case}: eq. 4 {_fmt(t_an, 4)} s, simulated {_fmt(t_sim, 4)} s (toy jumper)")
        ok &= t_an is not None and t_sim is not None and abs(t_an - t_sim) < 2e-3
    rep.results["toy_jumper"] = model
    rep.rows.append(Row(sec, "fig. 6: the jumper tips once its CoP passes the front toe",
                        "tips at CoP = front toe", "; ".join(out), ok,
                        "simulated tipping within 2 ms of the eq.-4 prediction (1 MN/m ground)"))


def dove_rows(rep: Reproduction, sample_step: float = 1e-3):
    from ..dynamics.aero import WingAeroParams

    bird_w = load_bird("diamond_dove", "ground", wings=True)
    bird_n = load_bird("diamond_dove", "ground", wings=False)
    trial = load_trial(DEFAULT_TRIALS["perch"], wings=True, limits=bird_w.joint_limits())
    traj = trial.sample(dt=sample_step)
    T = trial.toe_off_time_s
    rw, rn = run_perch(bird_w, traj, T), run_perch(bird_n, traj, T)
    ra = run_perch(bird_w, traj, T, aero=WingAeroParams())
    rep.results["perch"] = (rw, rn)
    s, sn, sa = rw.summary, rn.summary, ra.summary
    fy = rw.reactions.force_over_weight[:, 1]
    tq = rw.reactions.torque_normalised
    tt = rw.reactions.t_over_T
    sec = "diamond dove perch (sec. 4.1, figs. 8-9) -- reconstructed kinematics"
    wing_fy = s["peak_vertical_force_over_weight"] / sn["peak_vertical_force_over_weight"] - 1
    wing_tq = s["peak_grip_torque_normalised"] / sn["peak_grip_torque_normalised"] - 1
    aero_fy = sa["peak_vertical_force_over_weight"] / s["peak_vertical_force_over_weight"] - 1
    aero_tq = sa["peak_grip_torque_normalised"] / s["peak_grip_torque_normalised"] - 1
    early = tt <= 0.1
    rep.rows += [
        Row(sec, "F_y/mg starts negative (grip pulls the body down)", "< 0",
            f"{fy[0]:.3f}", bool(fy[0] < 0), "sign at t = 0"),
        Row(sec, "F_y reaches 0 at t/T ~ 0.07", "0.07",
            _fmt(s["vertical_force_zero_crossing_over_T"]),
            _near(s["vertical_force_zero_crossing_over_T"], 0.07, 0.03), "+-0.03"),
        Row(sec, "F_y/mg peaks at ~2", "2", _fmt(s["peak_vertical_force_over_weight"]),
            _near(s["peak_vertical_force_over_weight"], 2.0, 0.2), "+-0.2 (t/T <= 0.7)"),
        Row(sec, "F_x positive at first, turning negative at t/T ~ 0.7", "0.7",
            f"F_x(0)/mg {rw.reactions.force_over_weight[0, 0]:.3f}; negative at t/T "
            f"{_fmt(s['horizontal_force_turns_negative_over_T'])}",
            bool(rw.reactions.force_over_weight[0, 0] > 0)
            and _near(s["horizontal_force_turns_negative_over_T"], 0.7, 0.05), "+-0.05"),
        Row(sec, "torque T/(m g L_max) negative at the start of the countermovement", "< 0",
            f"{tq[0]:.3f} (min {tq[early].min():.3f} for t/T <= 0.1)", bool(tq[0] < 0),
            "sign at t = 0"),
        Row(sec, "torque then positive, ~1.5 before the toes disengage", "1.5",
            _fmt(s["peak_grip_torque_normalised"]),
            _near(s["peak_grip_torque_normalised"], 1.5, 0.15), "+-0.15 (t/T <= 0.7)"),
        Row(sec, "wings raise peak F_y by ~15 %", "+15 %", f"{100 * wing_fy:+.1f} %",
            _near(wing_fy, 0.15, 0.04), "+-4 points"),
        Row(sec, "wings raise the torque by ~9 %", "+9 %", f"{100 * wing_tq:+.1f} %",
            _near(wing_tq, 0.09, 0.04), "+-4 points"),
        Row(sec, "aerodynamic forces change the reactions by < 1 %", "< 1 %",
            f"peak F_y {100 * aero_fy:+.2f} %, peak torque {100 * aero_tq:+.2f} % "
            "(blade-element, assumed planform)", abs(aero_fy) < 0.01 and abs(aero_tq) < 0.01,
            "|change| < 1 %"),
        Row(sec, "the grip extends the stable take-off angle by ~45 deg at disengagement",
            "45 deg", f"{s['window_extension_deg_at_disengagement']:.1f} deg at t/T = 0.7",
            _near(s["window_extension_deg_at_disengagement"], 45.0, 7.0), "+-7 deg"),
    ]
    # scaling (sec. 4.1): same joint kinematics on a geometrically larger bird / heavier bird
    morph = bird_w.morphology
    big = run_perch(load_bird(morph.scaled(length=2.0, mass=8.0), "ground"), traj, T)
    heavy = run_perch(load_bird(morph.scaled(mass=8.0), "ground"), traj, T)
    d_mass = max(float(np.max(np.abs(heavy.reactions.force_over_weight
                                      - rw.reactions.force_over_weight))),
                 float(np.max(np.abs(heavy.reactions.torque_normalised
                                     - rw.reactions.torque_normalised))))
    rep.rows += [
        Row(sec, "geometric scale-up (x2) with the same kinematics raises the normalised "
            "reactions", "raises", f"peak F_y/mg {s['peak_vertical_force_over_weight']:.2f} -> "
            f"{big.summary['peak_vertical_force_over_weight']:.2f}; peak torque "
            f"{s['peak_grip_torque_normalised']:.2f} -> {big.summary['peak_grip_torque_normalised']:.2f}",
            bool(big.summary["peak_vertical_force_over_weight"] > s["peak_vertical_force_over_weight"]
                 and big.summary["peak_grip_torque_normalised"] > s["peak_grip_torque_normalised"]),
            "both peaks larger"),
        Row(sec, "raising only the mass (x8) leaves the normalised reactions unchanged",
            "unchanged", f"largest change {d_mass:.1e}", d_mass < 1e-12, "< 1e-12"),
    ]


def _cop_fraction(r: GroundResult, t_max: float):
    """(t, u) over t <= t_max: CoP position along the foot, 0 = rear toe, 1 = front toe."""
    s = r.simulation
    k = s.t <= t_max + 1e-12
    xa, xc = s.contact_position[k, 0, 0], s.contact_position[k, 1, 0]
    return s.t[k], (s.cop_x[k] - xa) / (xc - xa)


def _rocks_front_rear_front(u: np.ndarray, t: np.ndarray) -> tuple[bool, list[float]]:
    """(whether the CoP fraction u at times t [s] goes > 0.7, < 0.3, > 0.7 in turn, the
    times each phase is first reached)."""
    state, when = 0, []
    ok = np.isfinite(u)
    for x, tt in zip(u[ok], t[ok], strict=True):
        if (state in (0, 2) and x > 0.7) or (state == 1 and x < 0.3):
            state += 1
            when.append(float(tt))
        if state == 3:
            break
    return state == 3, when


def guinea_fowl_rows(rep: Reproduction, integrator: str = "rk4"):
    bird = load_bird("guinea_fowl", "ground", wings=False)
    trial = load_trial(DEFAULT_TRIALS["ground"], wings=False, limits=bird.joint_limits())
    T = trial.toe_off_time_s
    st = SimulationSettings(integrator=integrator, dt_s=1e-5)
    runs = {k: run_ground(bird, trial.motion, k, st) for k in STIFFNESSES}
    rep.results["ground"] = (bird, runs, T)
    S = {k: r.simulation.summary for k, r in runs.items()}
    sec = ("guinea fowl ground take-off (sec. 4.1, figs. 10-11) -- reconstructed kinematics, "
           f"RK4 1e-5 s, T = {_fmt(T)} s")
    soft, firm = runs["soft"], runs["firm"]
    t3, u_soft = _cop_fraction(soft, 2 * FRAME_GF_S)
    t_firm, u_firm = _cop_fraction(firm, 2 * FRAME_GF_S + 0.01)
    rocks, rock_times = _rocks_front_rear_front(u_firm, t_firm)

    def cop_at(r, t):
        s = r.simulation
        i = int(np.argmin(np.abs(s.t - t)))
        xa, xc = s.contact_position[i, 0, 0], s.contact_position[i, 1, 0]
        return (s.cop_x[i] - xa) / (xc - xa)

    rto = S["soft"].rear_toe_off_time_s
    u_rto = cop_at(soft, rto + 1e-3) if rto is not None else float("nan")
    frame4 = 3 * FRAME_GF_S
    rep.rows += [
        Row(sec, "soft: CoP near the foot centre in the first 3 frames", "near centre",
            f"CoP at {', '.join(f'{cop_at(soft, k * FRAME_GF_S):.2f}' for k in range(3))} of "
            "the foot (0 rear, 1 front)",
            bool(np.all(np.abs(u_soft - 0.5) < 0.35)), "within 0.15-0.85 of the foot"),
        Row(sec, "soft: rear toe leaves at the 4th frame, CoP just ahead of the front toe",
            f"~{frame4:.2f} s", f"rear toe off {_fmt(rto, 4)} s; CoP then at {u_rto:.2f}",
            rto is not None and abs(rto - frame4) <= FRAME_GF_S / 2 and u_rto >= 0.95,
            "within half a frame; CoP >= 0.95"),
        Row(sec, "soft: no stutter (narrowly)", "no stutter",
            "stutter" if S["soft"].stutter else "no stutter", not S["soft"].stutter, ""),
        Row(sec, "firm: CoP rocks front -> rear -> front toe in the first 3 frames",
            "front, rear, front",
            ("front, rear, front at t = " + ", ".join(f"{x:.4f}" for x in rock_times) + " s"
             if rocks else "no") + "; at the frames themselves CoP at "
            + ", ".join(f"{cop_at(firm, k * FRAME_GF_S):.2f}" for k in range(3)),
            rocks, "CoP > 0.7, < 0.3, > 0.7 in turn, any time t <= 0.05 s (between the frames)"),
    ]
    st_f = S["firm"].stutter_times_s
    ay = firm.simulation.com_acceleration[:, 1]
    tf = firm.simulation.t
    after = [x for x in st_f] if st_f else []
    fy = firm.simulation.grf[:, 1] / (firm.simulation.total_mass_kg * G)
    if after:
        k = tf > after[0]
        i_pk = int(np.argmax(np.where(k, fy, -np.inf)))
        pk, t_pk = float(fy[i_pk]), float(tf[i_pk])
        t_exact = S["firm"].peak_vertical_force_time_s
        if t_exact is not None and t_exact > after[0]:  # the peak at its event or step
            pk, t_pk = S["firm"].peak_vertical_force_over_weight, t_exact
        i_st = int(np.argmin(np.abs(tf - after[0])))
        ay_st = float(ay[i_st] / G)
    else:
        pk = t_pk = ay_st = float("nan")
    rep.rows += [
        Row(sec, "firm: a stutter at t/T ~ 0.5 where vertical acceleration falls to -g",
            "t/T ~ 0.5", f"stutter at t/T {', '.join(f'{x / T:.2f}' for x in st_f) or 'none'};"
            f" a_y/g there {ay_st:.2f}", bool(st_f) and abs(st_f[0] / T - 0.5) <= 0.1,
            "first stutter within 0.1 of t/T = 0.5"),
        Row(sec, "firm: the post-stutter touch-down gives F_y/mg > 20 at t/T ~ 0.6", "> 20",
            f"{_fmt(pk)} at t/T {_fmt(t_pk / T if T else float('nan'))}", bool(pk > 20), "> 20"),
        Row(sec, "firm takes off earlier than soft", "earlier",
            f"firm {_fmt(S['firm'].take_off_time_s, 4)} s, soft {_fmt(S['soft'].take_off_time_s, 4)} s",
            (S["firm"].take_off_time_s or 1e9) < (S["soft"].take_off_time_s or 0), ""),
        Row(sec, "hard: stutters like firm", "stutter",
            (f"{len(S['hard'].stutter_times_s)} stutter(s); firm "
             f"{len(S['firm'].stutter_times_s)}"), bool(S["hard"].stutter), "stutters at all"),
    ]
    take_off = {k: S[k].take_off_time_s for k in STIFFNESSES}
    rep.rows.append(Row(
        sec, "take-off follows the 5th frame (frames 0.02 s apart)", "<= 0.10 s",
        ", ".join(f"{k} {_fmt(v, 4)} s" for k, v in take_off.items()),
        all(v is not None and v <= 0.10 for v in take_off.values()),
        "every stiffness takes off by t = 0.10 s (the 6th frame)"))
    sp = {k: S[k].take_off_speed_m_s for k in STIFFNESSES}
    an = {k: S[k].take_off_angle_deg for k in STIFFNESSES}
    ok_sp = all(v is not None for v in sp.values())
    spread = (max(sp.values()) / min(sp.values()) - 1) if ok_sp else float("nan")
    aspread = (max(an.values()) - min(an.values())) if ok_sp else float("nan")

    def foot_before(k):
        s = runs[k].simulation
        t_to = S[k].take_off_time_s
        return float(np.degrees(np.interp(t_to - 1e-3, s.t, s.foot_pitch))) if t_to else float("nan")

    dfoot = abs(foot_before("soft") - foot_before("firm"))
    tipped = {k: S[k].tipping_time_s is not None and S[k].take_off_time_s is not None
              and S[k].tipping_time_s < S[k].take_off_time_s for k in STIFFNESSES}
    rep.rows += [
        Row(sec, "take-off speed and trajectory insensitive to stiffness", "insensitive",
            "speed " + ", ".join(f"{k} {_fmt(sp[k], 4)}" for k in STIFFNESSES) + " m/s; angle "
            + ", ".join(f"{k} {_fmt(an[k], 3)}" for k in STIFFNESSES) + " deg",
            ok_sp and spread < 0.05 and aspread < 5.0, "speeds within 5 %, angles within 5 deg"),
        Row(sec, "foot orientation just before take-off differs < 2 deg soft vs firm", "< 2 deg",
            f"{dfoot:.2f} deg", dfoot < 2.0, "1 ms before take-off"),
        Row(sec, "all tip onto the front toe before take-off", "tip first",
            ", ".join(f"{k} {'yes' if v else 'no'}" for k, v in tipped.items()),
            all(tipped.values()), ""),
    ]
    # leg keeps extending after take-off: hip-to-TMT distance grows in flight
    s = firm.simulation
    import pinocchio as pin

    def hip_tmt(i):
        pin.forwardKinematics(bird.model, bird.data, s.q[i])
        return float(np.linalg.norm(bird.data.oMi[bird.model.getJointId("hip")].translation
                                    - bird.data.oMi[bird.model.getJointId("tmt")].translation))

    if S["firm"].take_off_time_s is not None:
        i0 = int(np.searchsorted(s.t, S["firm"].take_off_time_s))
        i1 = min(len(s.t) - 1, int(np.searchsorted(s.t, S["firm"].take_off_time_s + 0.02)))
        l0, l1 = hip_tmt(i0), hip_tmt(i1)
    else:
        l0 = l1 = float("nan")
    rep.rows.append(Row(sec, "the leg keeps extending after take-off", "extends",
                        f"hip-TMT distance {1000 * l0:.1f} -> {1000 * l1:.1f} mm over the "
                        "20 ms after take-off (firm)", bool(l1 > l0), "distance grows"))
    slips = {k: S[k].max_slip_over_toe_length for k in STIFFNESSES}
    rep.rows.append(Row(sec, SLIP_STATEMENT, "< 1 %",
                        ", ".join(f"{k} {100 * v:.2f} %" for k, v in slips.items())
                        + " (worst toe, loaded episodes)",
                        all(v < 0.01 for v in slips.values()), "every stiffness"))
    peak_soft = S["soft"].peak_vertical_force_over_weight
    rep.rows.append(Row("guinea fowl, experiments (Henry et al. 2005)",
                        "peak vertical force of the order of 5.3 body weights", "5.3",
                        f"soft {peak_soft:.2f} (firm {S['firm'].peak_vertical_force_over_weight:.1f},"
                        f" hard {S['hard'].peak_vertical_force_over_weight:.1f} with impacts)",
                        _near(peak_soft, 5.3, 1.5), "soft ground, +-1.5"))
    return bird, trial


def numerics_rows(rep: Reproduction, bird, trial, runs: _Runs | None = None):
    """Step halving (sec. 3) and the inertial sensitivity studies (sec. 3).  ``runs``: the
    causes' run table the variants' runs are taken from and left in (the causes ask for the
    same runs; None: a table of its own)."""
    step_halving_rows(rep, bird, trial)
    sensitivity_rows(rep, _Runs(bird, trial) if runs is None else runs)


NUMERICS_SECTION = "numerics and sensitivity (sec. 3), guinea fowl, firm ground"


def step_halving_rows(rep: Reproduction, bird, trial):
    """Sec. 3: the paper's firm run again at half the RK4 step."""
    sec = NUMERICS_SECTION
    base = rep.results["ground"][1]["firm"].simulation
    half = run_ground(bird, trial.motion, "firm", SimulationSettings(dt_s=5e-6)).simulation
    b, h = base.summary, half.summary
    d_speed = abs(h.take_off_speed_m_s / b.take_off_speed_m_s - 1)
    d_rate = abs(h.pitch_rate_at_take_off_deg_s / b.pitch_rate_at_take_off_deg_s - 1)
    d_angle = abs(h.take_off_angle_deg - b.take_off_angle_deg)
    # GRF: compare on the common output grid, relative to the peak
    n = min(len(base.t), len(half.t))
    d_grf = float(np.max(np.abs(base.grf[:n, 1] - half.grf[:n, 1])) / np.max(np.abs(base.grf[:n, 1])))
    d_grf_mean = float(np.mean(np.abs(base.grf[:n, 1] - half.grf[:n, 1])) / np.max(np.abs(base.grf[:n, 1])))
    rep.rows += [
        Row(sec, "halving the RK4 step: < 1 % change in take-off linear and angular velocity",
            "< 1 %", f"speed {100 * d_speed:.3f} %, pitch rate {100 * d_rate:.3f} %, angle "
            f"{d_angle:.4f} deg", d_speed < 0.01 and d_rate < 0.01, "both < 1 %"),
        Row(sec, "halving the step: < 0.5 % change in ground reaction force", "< 0.5 %",
            f"largest {100 * d_grf:.2f} %, mean {100 * d_grf_mean:.3f} % of the peak",
            d_grf < 0.005, "largest pointwise difference / peak"),
    ]


SENSITIVITY_STATEMENTS = (
    ("doubled body inertia (slenderness 3): trajectory +6 deg, speed < 1 %", "+6 deg"),
    ("realistic leg masses vs massless: trajectory -5 deg, speed < 1 %", "-5 deg"),
    ("CoG +10 % of foot length: trajectory change 2 deg, speed < 1 %", "2 deg"),
    ("CoG -10 % of foot length: trajectory change 2 deg, speed < 1 %", "2 deg"),
)
"""The inertial sensitivity rows (statement, the paper's figure); each statement starts
with its :data:`avianid.studies.reproduce_causes.SENSITIVITY_VARIANTS` key."""


def sensitivity_rows(rep: Reproduction, runs: _Runs):
    """Sec. 3: the inertial variants on firm ground (paper's friction, RK4 1e-5 s) against
    the paper's firm run; ``runs``: the causes' run table (see :func:`numerics_rows`)."""
    sec = NUMERICS_SECTION
    b = rep.results["ground"][1]["firm"].simulation.summary
    rep.results["sensitivity"] = {}
    for text, paper in SENSITIVITY_STATEMENTS:
        variant, expected = next(v for p, v in SENSITIVITY_VARIANTS.items() if text.startswith(p))
        try:
            v = runs.get(variant)[1].summary
        except Exception as err:  # noqa: BLE001 -- a failed study is a report row, not a crash
            rep.rows.append(Row(sec, text, paper, f"failed: {err}", False, ""))
            continue
        da = v.take_off_angle_deg - b.take_off_angle_deg
        ds = v.take_off_speed_m_s / b.take_off_speed_m_s - 1
        rep.results["sensitivity"][text] = {"angle_change_deg": da, "speed_change": ds}
        sign_ok = abs(da) <= abs(expected) + 3.0 if "CoG" in text else \
            (np.sign(da) == np.sign(expected) and abs(da - expected) <= 3.0)
        rep.rows.append(Row(sec, text, paper, f"trajectory {da:+.2f} deg, speed {100 * ds:+.2f} %",
                            bool(sign_ok and abs(ds) < 0.01),
                            "speed < 1 %; angle within 3 deg of the paper's"))


def modulation_rows(rep: Reproduction, bird, trial):
    """Sec. 4.2 on the bundled trial (firm ground, adaptive integrator)."""
    from .modulation import modulation_study

    study = modulation_study(trial.motion, bird, "firm")
    rep.results["modulation"] = study
    sec = "kinematic modulation (sec. 4.2), guinea fowl, firm ground"

    def series(key, name, scale=1.0, nd=4):
        return ", ".join(f"x{r['factor']:g}: " + ("error" if "error" in r else
                         _fmt(None if r[name] is None else scale * r[name], nd))
                         for r in study[key])

    tr = study["trends"]
    rep.rows += [
        Row(sec, "faster TMT extension in the final phase delays toe-off", "later",
            "take-off " + series("tmt_rate_scale", "take_off_time_s") + " s",
            tr["toe_off_later_with_rate"], "take-off time increasing with the rate factor"),
        Row(sec, "... because the acceleration reaches -g later", "later",
            "a_y = -g (extension phase) " + series("tmt_rate_scale", "minus_g_time_s") +
            " s; flat-foot prediction " + series("tmt_rate_scale", "predicted_minus_g_time_s")
            + " s", tr["minus_g_later_with_rate"], "increasing with the rate factor"),
        Row(sec, "a deeper early TMT drop moves the CoP back", "back",
            "early-phase CoP " + series("tmt_drop_scale", "early_cop_m", 1000, 3) + " mm",
            tr["cop_back_with_drop"], "decreasing with the drop factor"),
        Row(sec, "... and delays tipping onto the front toe", "later",
            "first tip " + series("tmt_drop_scale", "first_tipping_time_s").replace("n/a", "none")
            + " s (none: the foot does not tip before take-off)",
            tr["tipping_later_with_drop"],
            "first tip never earlier and later at least once as the drop deepens; no tip counts as later"),
    ]


STEPS = (("stability map", stability_map_rows), ("analytical jumpers", analytic_rows),
         ("diamond dove perch", dove_rows))


def run_reproduction(*, progress: bool = True, workers: int | None = None,
                     idle=None) -> Reproduction:
    """Every study of the report.  ``workers``: worker processes for the independent
    simulations (:mod:`avianid.studies.reproduce_parallel`; the same rows); None: one per
    CPU; 0 or 1: everything in this process, in turn.  ``idle``: with workers, called
    whenever this process would wait for them (see
    :func:`avianid.studies.reproduce_parallel.run_parallel`); never called without."""
    import os

    workers = (os.cpu_count() or 1) if workers is None else workers
    bar = _Progress(8, enabled=progress)
    if workers > 1:
        from .reproduce_parallel import run_parallel

        return run_parallel(bar, STEPS, workers, idle)
    rep = Reproduction()

    def timed(label: str, fn, *args, bar_label: str | None = None):
        t0 = time.perf_counter()
        out = fn(rep, *args)
        rep.timings_s[label] = time.perf_counter() - t0
        bar.step(bar_label or label)
        return out

    for label, fn in STEPS:
        timed(label, fn)
    bird, trial = timed("guinea fowl, 3 stiffnesses", guinea_fowl_rows)
    runs = _Runs(bird, trial)  # the variants' runs serve the sensitivity rows and the causes
    timed("numerics and sensitivity", numerics_rows, bird, trial, runs,
          bar_label="step halving and sensitivity")
    timed("kinematic modulation", modulation_rows, bird, trial)
    timed("joint actuation and articulated foot", compliance_rows)
    timed("friction laws and causes", lambda r: causes_and_friction(r, bird, trial, runs=runs))
    return rep


def report_markdown(rep: Reproduction, *, files: list[str] = ()) -> str:
    """REPORT.md: one row per paper statement, with a note on the reconstructed data."""
    lines = [
        "# avianid reproduction of Parslew, Sivalingam & Crowther (2018)",
        "",
        "**The bundled kinematics are reconstructions, not measurements.** No digitised "
        "joint-angle data of the paper's jumps are public; `data/kinematics/*.csv` were built "
        "from the paper's published descriptions to show what it reports (each file lists its "
        "targets and how they were met). Rows on those trials test that the toolkit's "
        "mechanics reproduce the paper's with such kinematics; they do not validate the "
        "reconstructions as the birds' motion. Rows marked *fitted* state what the "
        "reconstructions were built to meet (their files' `target_*` keys): their agreement "
        "shows the fit held under the toolkit's mechanics, not an independent confirmation.",
        "",
        verdict_summary(rep.rows) + ".",
        "",
    ]
    section = None
    for r in rep.rows:
        if r.section != section:
            section = r.section
            lines += ["", f"## {section}", "",
                      "| statement | paper | avianid | agrees | criterion | cause |",
                      "|---|---|---|---|---|---|"]
        mark = {True: "yes", False: "**no**", None: "n/a"}[r.agrees] + (" *fitted*" if r.fitted else "")
        lines.append(f"| {r.statement} | {r.paper} | {r.toolkit} | {mark} | {r.criterion} | {r.cause} |")
    if rep.results.get("friction_laws"):
        lines += friction_markdown(rep.results["friction_laws"])
    lines += ["", "## Timings", ""]
    lines += [f"- {k}: {v:.1f} s" for k, v in rep.timings_s.items()]
    if files:
        lines += ["", "## Files", ""] + [f"- `{f}`" for f in files]
    return "\n".join(lines) + "\n"


__all__ = ["COMPLIANCE_FOOT_STIFFNESS_N_M_PER_RAD", "COMPLIANCE_JOINT_STIFFNESS_OVER_MGL",
           "COMPLIANCE_PD_GAINS_N_M_PER_RAD", "Reproduction", "Row", "STEPS", "compliance_rows",
           "report_markdown", "run_reproduction"]
