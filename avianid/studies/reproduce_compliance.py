"""The report's rows beyond the paper: PD and series-elastic joints and an articulated foot
on the bundled guinea fowl trial (:mod:`avianid.studies.joint_compliance` runs them)."""

from __future__ import annotations

from ..kinematics.trials import DEFAULT_TRIALS
from .report_rows import Reproduction, Row

COMPLIANCE_JOINT_STIFFNESS_OVER_MGL = (1000.0, 100.0, 20.0, 10.0)
"""Series-elastic stiffnesses of the REPORT's joint-compliance rows, / (m g L_max); the bundled sweep
``joint_compliance`` and :func:`avianid.studies.joint_compliance.joint_compliance_experiment` go wider."""
COMPLIANCE_FOOT_STIFFNESS_N_M_PER_RAD = (4000.0, 40.0, 4.0)
COMPLIANCE_PD_GAINS_N_M_PER_RAD = (1e2, 1e3, 3e3, 1e4, 1e5, 1e6)


def compliance_pd(gains_n_m_per_rad=COMPLIANCE_PD_GAINS_N_M_PER_RAD):
    """The PD convergence study of the compliance rows (``gains_n_m_per_rad``: a part of
    the gains, see :func:`compliance_pd_parts`)."""
    from .joint_compliance import pd_convergence_study

    return pd_convergence_study(DEFAULT_TRIALS["ground"], gains_n_m_per_rad=gains_n_m_per_rad,
                                feedforward=(False,))


def compliance_pd_parts(gains_n_m_per_rad=COMPLIANCE_PD_GAINS_N_M_PER_RAD) -> list[tuple[float, ...]]:
    """The PD study cut into one task per gain (:func:`compliance_pd`'s argument each), so
    that a pool can share them out; :func:`merge_compliance_pd` puts them together."""
    return [(k,) for k in sorted(gains_n_m_per_rad)]


def merge_compliance_pd(parts: list[dict]) -> dict:
    """The PD study of :func:`compliance_pd` from its parts (:func:`compliance_pd_parts`,
    in that order): the same reference run in each, the rows in gain order, the
    convergence verdicts taken again over all rows (as the study takes them)."""
    from .joint_compliance import converges_monotonically, within_paper_figures_from

    doc = {**parts[0], "runs": [e for p in parts for e in p["runs"]]}
    rows = doc["runs"]
    doc["monotonic"] = {"pd": converges_monotonically(rows)}
    doc["within_paper_figures_from_n_m_per_rad"] = {"pd": within_paper_figures_from(rows)}
    return doc


def compliance_experiment(part: dict | None = None):
    """The joint-compliance experiment (series-elastic joints, articulated foot) of the
    rows; ``part``: the keywords of one of :func:`compliance_experiment_parts` (None: the
    whole experiment)."""
    from .joint_compliance import joint_compliance_experiment

    kw = dict(joint_stiffness_over_mgl=COMPLIANCE_JOINT_STIFFNESS_OVER_MGL,
              foot_stiffness_n_m_per_rad=COMPLIANCE_FOOT_STIFFNESS_N_M_PER_RAD)
    return joint_compliance_experiment(DEFAULT_TRIALS["ground"], **{**kw, **(part or {})})


def compliance_experiment_parts(joint_stiffness_over_mgl=COMPLIANCE_JOINT_STIFFNESS_OVER_MGL,
                                foot_stiffness_n_m_per_rad=COMPLIANCE_FOOT_STIFFNESS_N_M_PER_RAD
                                ) -> list[dict]:
    """The experiment cut into one task per compliant run (keywords of
    :func:`avianid.studies.joint_compliance.joint_compliance_experiment`; each part
    repeats the rigid reference run, a fraction of a compliant one), in the experiment's
    order: the spring variants, stiff to soft, then the articulated foot, stiff to soft."""
    from .joint_compliance import SPRING_VARIANTS

    joints = [dict(spring_variants=(v,), joint_stiffness_over_mgl=(k,), foot_stiffness_n_m_per_rad=())
              for v in SPRING_VARIANTS for k in sorted(joint_stiffness_over_mgl, reverse=True)]
    feet = [dict(joint_stiffness_over_mgl=(), foot_stiffness_n_m_per_rad=(k,))
            for k in sorted(foot_stiffness_n_m_per_rad, reverse=True)]
    return joints + feet


def merge_compliance_experiment(parts: list[dict]) -> dict:
    """The experiment of :func:`compliance_experiment` from its parts
    (:func:`compliance_experiment_parts`, in that order): the entries in the parts' order,
    the inputs of the whole experiment and its findings taken again over all entries."""
    from .joint_compliance import SPRING_VARIANTS, summarise_findings

    doc = {**parts[0],
           "inputs": {**parts[0]["inputs"], "spring_variants": list(SPRING_VARIANTS)},
           "joint_compliance": [e for p in parts for e in p["joint_compliance"]],
           "articulated_foot": [e for p in parts for e in p["articulated_foot"]]}
    doc["findings"] = summarise_findings(doc)
    return doc


def compliance_rows(rep: Reproduction, pd: dict | None = None, doc: dict | None = None):
    """Beyond the paper: PD and series-elastic joints, articulated foot, on
    the bundled guinea fowl trial, firm ground (adaptive integrator).  ``pd`` / ``doc``:
    :func:`compliance_pd` / :func:`compliance_experiment` if already run (in parallel)."""
    sec = ("beyond the paper: joint actuation and an articulated foot (sec. 3, 4.1, 5), guinea fowl, "
           "firm, adaptive integrator, peaks over the 0.1 ms output samples")
    pd = compliance_pd() if pd is None else pd
    doc = compliance_experiment() if doc is None else doc
    rep.results["pd_convergence"] = pd
    rep.results["compliance"] = doc
    rigid = doc["rigid"]

    def ok(e):
        return "error" not in e and e.get("took_off")

    runs = [e for e in pd["runs"] if ok(e)]
    pd_text = "; ".join(f"K_p {e['gain_n_m_per_rad']:g}: {e['take_off_speed_change_percent']:+.3f} %, "
                        f"{e['take_off_angle_change_deg']:+.3f} deg (tracking max "
                        f"{e['tracking_max_deg']:.3f} deg)" for e in runs)
    first = pd["within_paper_figures_from_n_m_per_rad"].get("pd")
    speeds = [abs(e["take_off_speed_change_percent"]) for e in runs]
    angles = [abs(e["take_off_angle_change_deg"]) for e in runs]
    track = [e["tracking_max_deg"] for e in runs]
    # the smallest gain from which both differences fall at every further step
    mono_from = None
    for i in range(len(runs) - 1, 0, -1):
        if speeds[i] < speeds[i - 1] and angles[i] < angles[i - 1]:
            mono_from = runs[i - 1]["gain_n_m_per_rad"]
        else:
            break
    rep.rows += [
        Row(sec, "tuned PD joint controllers give the motion actuators' jump: take-off "
            "trajectory and speed within < 0.1 deg and < 0.2 %", "< 0.1 deg, < 0.2 %",
            pd_text + (f"; within from K_p = {first:g} N m/rad" if first else "; never within"),
            first is not None, "within at the highest swept gains (no feed-forward)"),
        Row(sec, "... converging as the gains rise (implied)", "monotonic",
            f"|speed change| {', '.join(f'{v:.3g}' for v in speeds)} %; |angle change| "
            f"{', '.join(f'{v:.3g}' for v in angles)} deg; tracking max "
            f"{', '.join(f'{v:.3g}' for v in track)} deg; both falling at every step "
            + (f"from K_p = {mono_from:g} N m/rad" if mono_from is not None else "nowhere"),
            bool(pd["monotonic"].get("pd")),
            "speed and angle differences fall at every gain step of the sweep"),
    ]

    def elastic(variant):
        return [e for e in doc["joint_compliance"] if e["springs"] == variant]

    def flags(entries, key="stiffness_over_mgl", unit="m g L_max"):
        return ", ".join(f"{e[key]:g}: " + ("error" if "error" in e else
                         ("stutter" if e["stutter"] else "none")) for e in entries) + f" ({unit})"

    sag, pre = elastic("sagging"), elastic("preloaded")
    free = [e for e in sag + pre if ok(e) and not e["stutter"]]
    # Pre-tensioned springs were meant as the compliance without the sag of the crouch, but
    # their fixed-foot feed-forward is wrong once the foot rotates: say how far the stiffest
    # of them is from the rigid jump, so that the reader can judge the comparison.
    stiff_pre = max((e for e in pre if ok(e)), key=lambda e: e["stiffness_over_mgl"], default=None)
    caveat = ""
    if free:
        e = max(free, key=lambda e: e["stiffness_over_mgl"])
        at = ", ".join(f"{x['stiffness_over_mgl']:g}" for x in free)
        caveat += (f"; stutter-free only at {at} "
                   f"({'plain' if all(x['springs'] == 'sagging' for x in free) else 'some pre-tensioned'}"
                   f" springs, which also change the jump: angle {e['take_off_angle_change_deg']:+.1f} deg, "
                   f"joints up to {e['tracking_max_deg']:.1f} deg off)")
    if stiff_pre is not None and rigid.get("take_off_time_s") and stiff_pre.get("take_off_time_s"):
        caveat += (f"; the pre-tensioned control is not clean: at {stiff_pre['stiffness_over_mgl']:g} "
                   f"m g L_max it takes off "
                   f"{1e3 * (rigid['take_off_time_s'] - stiff_pre['take_off_time_s']):.1f} ms before "
                   "the rigid model")
    rep.rows.append(Row(
        sec, "joint compliance would reduce the stutter (sec. 4.1, 5; proposed, not simulated)",
        "reduced", f"rigid joints: {'stutter' if rigid['stutter'] else 'none'}; plain springs "
        + flags(sag) + "; pre-tensioned springs " + flags(pre) + caveat,
        bool(rigid["stutter"] and free), "no stutter at some swept joint stiffness (see the caveats)"))
    compliant = [e for e in sag + pre if ok(e)]
    rigid_peak = rigid["peak_vertical_force_over_weight"]

    def peaks(entries):
        return ", ".join(f"{e['stiffness_over_mgl']:g}: {e['peak_vertical_force_over_weight']:.1f}"
                         for e in entries if ok(e))

    rep.rows.append(Row(
        sec, "... and the force peaks (F_y/mg > 20 after the stutter touch-down)", "reduced",
        f"rigid {rigid_peak:.1f}; plain springs {peaks(sag)}; pre-tensioned {peaks(pre)} (m g L_max: "
        "peak F_y/mg)",
        bool(compliant) and all(e["peak_vertical_force_over_weight"] < rigid_peak for e in compliant),
        "every compliant run's peak below the rigid model's"))
    if free:
        e = max(free, key=lambda e: e["stiffness_over_mgl"])
        cost = (f"stiffest stutter-free ({e['springs']}, {e['stiffness_over_mgl']:g} m g L_max = "
                f"{e['stiffness_n_m_per_rad']:.0f} N m/rad): speed "
                f"{e['take_off_speed_change_percent']:+.2f} %, "
                f"angle {e['take_off_angle_change_deg']:+.2f} deg, joints up to "
                f"{e['tracking_max_deg']:.1f} deg off the kinematics")
    else:
        cost = "no swept stiffness removed the stutter"
    rep.rows.append(Row(sec, "cost of the stutter-free compliance in take-off speed and angle",
                        "not given", cost, None, "reported"))
    foot = [e for e in doc["articulated_foot"] if ok(e)]
    rep.rows += [
        Row(sec, "a toe with an additional joint and segment still stutters (sec. 4.1, "
            "preliminary trials)", "still stutters",
            "passive foot joints " + flags(doc["articulated_foot"], "foot_stiffness_n_m_per_rad", "N m/rad"),
            bool(foot) and all(e["stutter"] for e in foot), "stutter at every swept foot stiffness"),
        Row(sec, "more articulated joints and contact points would alleviate the rocking force peaks",
            "alleviated",
            f"rigid foot: peak {rigid['peak_vertical_force_over_weight']:.1f}, "
            f"{rigid['rocking_switches']} toe-to-toe switches; articulated "
            + ", ".join(f"{e['foot_stiffness_n_m_per_rad']:g} N m/rad: peak "
                        f"{e['peak_vertical_force_over_weight']:.1f}, {e['rocking_switches']} switches"
                        for e in foot),
            len(foot) == len(doc["articulated_foot"]) and bool(foot)
            and all(e["peak_vertical_force_over_weight"] < rigid["peak_vertical_force_over_weight"]
                    and e["rocking_switches"] <= rigid["rocking_switches"] for e in foot),
            "lower peak and no more toe-to-toe switches than the rigid foot at every swept foot stiffness"),
    ]
