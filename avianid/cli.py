"""The ``avianid`` command: parse, call the library, print.  Thin on purpose.

Every subcommand prints a human summary, or one JSON object with ``--json``.  Any
:class:`avianid.errors.AvianidError` becomes a one-line ``avianid: error: ...`` message on
stderr and exit status 2; nothing is written half-way (outputs go to a temporary
directory that is moved into place only when complete).
"""

from __future__ import annotations

import argparse
import sys

from .errors import AvianidError


def print_json(obj) -> None:
    from .jobs.output import dumps

    print(dumps(obj))


# ---- info / build-urdf ------------------------------------------------------------------
def _cmd_info(args) -> int:
    from .model.bird import load_bird
    from .model.morphology import load_species

    morph = load_species(args.species)
    perch = load_bird(morph, "perch")
    ground = load_bird(morph, "ground")
    perch_nw = load_bird(morph, "perch", wings=False)
    a, b = morph.body_semi_axes_m
    body = perch.model.inertias[perch.model.getJointId("hip")]
    info = {
        "species": morph.name,
        "scientific_name": morph.scientific_name,
        "source_file": morph.path,
        "mass_kg": morph.mass_kg,
        "leg_length_max_m": morph.leg_length_max_m,
        "leg_length_max_definition": "femur + tibiotarsus + tarsometatarsus + front toe (digit III)",
        "segment_lengths_m": {"femur": morph.femur_m, "tibiotarsus": morph.tibiotarsus_m,
                              "tarsometatarsus": morph.tarsometatarsus_m,
                              "front_toe": morph.front_toe_x_m, "rear_toe": -morph.rear_toe_x_m,
                              "foot": morph.foot_length_m},
        "joints": list(perch.joint_names),
        "nq_perch": perch.model.nq,
        "nq_ground": ground.model.nq,
        "nq_perch_no_wings": perch_nw.model.nq,
        "nq_ground_no_wings": perch_nw.model.nq + 3,
        "body_semi_axes_m": [a, b],
        "body_mass_kg": body.mass,
        "body_inertia_about_cog_kg_m2": body.inertia.diagonal().tolist(),
        "wing_mass_kg_each": morph.wing_mass_kg,
        "wing_length_m": morph.wing_length_m,
        "wing_segment_lengths_m": list(morph.wing_segment_lengths_m),
    }
    if args.json:
        print_json(info)
        return 0
    print(f"{morph.name} ({morph.scientific_name}) from {morph.path}")
    print(f"  mass {morph.mass_kg:g} kg; body {body.mass:.4g} kg with wings "
          f"({morph.wing_mass_kg:.4g} kg per wing), spheroid a={a:.4g} m, b={b:.4g} m")
    print("  body inertia about CoG (x, y, z) [kg m^2]: "
          + ", ".join(f"{v:.4g}" for v in body.inertia.diagonal()))
    seg = info["segment_lengths_m"]
    print("  leg segments [m]: " + ", ".join(f"{k} {v:.4g}" for k, v in seg.items()))
    print(f"  L_max = {morph.leg_length_max_m:.4g} m ({info['leg_length_max_definition']})")
    print(f"  joints ({len(perch.joint_names)}): {', '.join(perch.joint_names)}")
    print(f"  nq: perch {perch.model.nq}, ground {ground.model.nq} "
          f"(without wings: perch {perch_nw.model.nq}, ground {perch_nw.model.nq + 3})")
    return 0


def _cmd_build_urdf(args) -> int:
    from .model.morphology import available_species
    from .model.urdf import URDF_DIR, write_urdfs

    names = args.species or available_species()
    for p in write_urdfs(names, args.out or URDF_DIR):
        print(p)
    return 0


# ---- stability-map ---------------------------------------------------------------------
def _float_list(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from err


def _cmd_stability_map(args) -> int:
    from . import stability

    smap = stability.stability_map(args.y_ratio, args.torque_ratio, args.angles)
    if args.out:
        from .jobs.output import staged_output, write_csv, write_json

        with staged_output(args.out) as stage:
            write_csv(stage / "stability_map.csv",
                      {"angle_deg": smap.angles_deg, "x_aft": smap.x_aft, "x_fore": smap.x_fore},
                      header_lines=[f"y_ratio: {smap.y_ratio}",
                                    f"torque_ratio: {smap.torque_ratio}",
                                    "x' = x_B / x_C (rear toe 0, front toe 1); eqs. 7-8"])
            write_json(stage / "stability_map.json", smap.to_dict())
            # fig. 5 draws three torque cases; the requested one is among them
            ratios = sorted({0.0, -0.5, 0.5, smap.torque_ratio})
            maps = [stability.stability_map(args.y_ratio, r) for r in ratios]
            _figures(stage, "stability_map", maps=maps)
    if args.json:
        d = smap.to_dict()
        print_json({k: d[k] for k in ("angles_deg", "x_aft", "x_fore", "y_ratio", "torque_ratio")})
        return 0
    print(f"stable CoG range x'_B (x_B / foot length; rear toe 0, front toe 1) at "
          f"y'_B = {smap.y_ratio:g}, T'_B = {smap.torque_ratio:g}")
    print("  angle [deg]      aft     fore")
    for a, lo, hi in zip(smap.angles_deg, smap.x_aft, smap.x_fore, strict=True):
        print(f"  {a:11.1f} {lo:8.3f} {hi:8.3f}")
    return 0


# ---- kinematics / landmarks ------------------------------------------------------------
def _cmd_kinematics(args) -> int:
    import numpy as np

    from .kinematics.csv_file import read_kinematics
    from .kinematics.mot import write_mot

    kf = read_kinematics(args.file)
    motion = kf.motion(cutoff_hz=args.cutoff_hz)
    md = kf.metadata
    q = kf.relative()
    info = {
        "file": str(args.file), "species": md.species, "convention": md.convention,
        "provenance": md.provenance, "source": md.source, "sampling": md.sampling,
        "angle_unit": md.angle_unit, "toe_off_time_s": md.toe_off_time_s,
        "rows": int(kf.t.size), "t_start_s": float(kf.t[0]), "t_end_s": float(kf.t[-1]),
        "joints": {n: {"min_deg": float(np.degrees(q[:, i].min())),
                       "max_deg": float(np.degrees(q[:, i].max()))}
                   for i, n in enumerate(kf.joint_names)},
    }
    if args.to_mot:
        write_mot(args.to_mot, motion.sample(kf.t))
        info["wrote_mot"] = str(args.to_mot)
    if args.json:
        print_json(info)
        return 0
    print(f"{args.file}: {md.provenance} {md.convention} kinematics of {md.species}, "
          f"{info['rows']} rows over [{kf.t[0]:g}, {kf.t[-1]:g}] s ({md.sampling})")
    print(f"  source: {md.source}")
    for n, r in info["joints"].items():
        print(f"  {n:<26} {r['min_deg']:8.2f} .. {r['max_deg']:8.2f} deg (relative coordinates)")
    if args.to_mot:
        print(f"  wrote {args.to_mot}")
    return 0


def _cmd_landmarks(args) -> int:
    from .kinematics.csv_file import KinematicsFile, KinematicsMetadata, write_kinematics
    from .kinematics.landmark_files import read_landmarks
    from .kinematics.landmarks import landmarks_to_angles

    lm = read_landmarks(args.file, fps=args.fps, facing=args.facing, y_axis=args.y_axis)
    ang = landmarks_to_angles(lm, max_length_variation=args.max_length_variation)
    print(ang.lengths.summary())
    if args.out:
        kf = KinematicsFile(
            metadata=KinematicsMetadata(species=args.species, convention="relative",
                                        provenance="measured", source=f"landmarks {args.file}",
                                        angle_unit="deg", sampling="dense"),
            t=ang.t, columns=ang.joint_names, values=ang.q, source=str(args.out))
        write_kinematics(args.out, kf)
        print(f"wrote {args.out} ({len(ang.t)} frames, relative joint angles, sampling: dense)")
    return 0


# ---- perch / ground --------------------------------------------------------------------
def _model_options(args):
    from .jobs.inputs import ModelOptions

    return ModelOptions(wings=not getattr(args, "no_wings", False),
                        massive_legs=getattr(args, "massive_legs", False),
                        slenderness=getattr(args, "slenderness", None),
                        cog_shift_m=getattr(args, "cog_shift", 0.0) or 0.0,
                        foot=getattr(args, "foot", "rigid"))


def _write_result_dir(out, job: str, info: dict, columns: dict, replay, figures: dict) -> None:
    """All-or-nothing: timeseries.csv (with replay columns), run.json, figures."""
    from .jobs.output import staged_output, write_csv, write_json
    from .viz.replay import replay_columns

    with staged_output(out) as stage:
        cols = dict(columns)
        cols.update(replay_columns(replay))
        write_csv(stage / "timeseries.csv", cols,
                  header_lines=[f"avianid {job} result; units in the column names; angles in deg"
                                " except the replay columns (rad)",
                                "kinematics: " + ("RECONSTRUCTED (not measured)"
                                                  if info.get("reconstructed") else
                                                  "as given by the user")])
        write_json(stage / "run.json", info)
        _figures(stage, job, **figures)


def perch_options(args):
    """The perch job's options from the command line."""
    from .jobs.perch import PerchOptions

    return PerchOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                        cutoff_hz=args.cutoff_hz, toe_off_time_s=args.toe_off_time,
                        sample_step_s=args.sample_step, aero=bool(args.aero))


def run_perch_job(args):
    """The perch job as the CLI runs it: returns (info, PerchResult, PerchResult-without-wings)."""
    from .jobs.perch import perch_job

    job = perch_job(perch_options(args))
    return job.info, job.result, job.without_wings


def _cmd_perch(args) -> int:
    info, result, no_wings = run_perch_job(args)
    if args.out:
        from .jobs.results import perch_columns
        from .viz.replay import replay_from_reactions

        replay = replay_from_reactions(result.bird, result.trajectory, result.reactions,
                                       label=f"{info['species']} perch take-off")
        _write_result_dir(args.out, "perch", info, perch_columns(result), replay,
                          {"result": result, "without_wings": no_wings})
    if args.json:
        print_json(info)
        return 0
    tag = "RECONSTRUCTED kinematics" if info["reconstructed"] else "kinematics"
    print(f"perch take-off of {info['species']} ({tag}: {info['kinematics']})")
    print(f"  toe-off time T = {info['toe_off_time_s']:g} s; figures over t/T <= "
          f"{info['valid_region_t_over_T']} (the perch model ignores toe disengagement)")
    print(f"  vertical force F_y/mg: min {info['min_vertical_force_over_weight']:.3f}, "
          f"zero crossing at t/T = {info['vertical_force_zero_crossing_over_T']:.3f}, "
          f"peak {info['peak_vertical_force_over_weight']:.3f}")
    print(f"  horizontal force F_x turns negative at t/T = "
          f"{info['horizontal_force_turns_negative_over_T']:.3f}")
    print(f"  grip torque T/(m g L_max): min {info['min_grip_torque_normalised']:.3f}, "
          f"peak {info['peak_grip_torque_normalised']:.3f} (positive nose-up)")
    print(f"  window extension by the grip at t/T = 0.7: "
          f"{info['window_extension_deg_at_disengagement']:.1f} deg")
    if "wing_effect_peak_vertical_force" in info:
        print(f"  wings: peak F_y {100 * info['wing_effect_peak_vertical_force']:+.1f} %, "
              f"peak torque {100 * info['wing_effect_peak_grip_torque']:+.1f} %")
    if args.out:
        print(f"  wrote {args.out}/ (timeseries.csv, run.json, figures)")
    return 0


def _stiffness(text: str):
    from .dynamics.contact import STIFFNESS_PRESETS_N_PER_M

    if text in STIFFNESS_PRESETS_N_PER_M:
        return text
    try:
        return float(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(
            f"expected {', '.join(STIFFNESS_PRESETS_N_PER_M)} or a number in N/m, got {text!r}"
        ) from err


def _per_joint_arg(text: str):
    """A number, or joint=value pairs separated by commas (each joint once)."""
    usage = f"expected a number or joint=value pairs (tmt=500,ankle=500,...), got {text!r}"
    try:
        if "=" not in text:
            return float(text)
        out = {}
        for part in text.split(","):
            name, _, value = part.partition("=")
            name = name.strip()
            if not name:
                raise argparse.ArgumentTypeError(f"a value without a joint name; {usage}")
            if name in out:
                raise argparse.ArgumentTypeError(f"joint {name!r} given twice; {usage}")
            out[name] = float(value)
        return out
    except ValueError as err:
        raise argparse.ArgumentTypeError(usage) from err


def ground_options(args, stiffness=None):
    """The ground job's options from the command line."""
    from .jobs.ground import GroundOptions

    return GroundOptions(kinematics=args.kinematics, species=args.species, model=_model_options(args),
                         cutoff_hz=args.cutoff_hz,
                         stiffness=args.stiffness if stiffness is None else stiffness,
                         integrator=args.integrator, dt_s=args.dt, actuation=args.actuation,
                         joint_stiffness=args.joint_stiffness, joint_damping=args.joint_damping,
                         feedforward=bool(args.feedforward), foot_stiffness=args.foot_stiffness,
                         foot_damping=args.foot_damping, aero=bool(args.aero))


def run_ground_job(args, stiffness=None):
    """The ground job as the CLI runs it: returns (info, GroundResult)."""
    from .jobs.ground import ground_job

    job = ground_job(ground_options(args, stiffness))
    return job.info, job.result


def _cmd_ground(args) -> int:
    info, result = run_ground_job(args)
    if args.out:
        from .jobs.results import ground_columns
        from .viz.replay import replay_from_simulation

        replay = replay_from_simulation(result.bird, result.simulation,
                                        label=f"{info['species']} ground take-off")
        _write_result_dir(args.out, "ground", info,
                          ground_columns(result, info["experimental_toe_off_time_s"]), replay,
                          {"results": {str(info["stiffness"]): result.simulation},
                           "bird": result.bird,
                           "toe_off_time_s": info["experimental_toe_off_time_s"]})
    if args.json:
        print_json(info)
        return 0
    tag = "RECONSTRUCTED kinematics" if info["reconstructed"] else "kinematics"
    print(f"ground take-off of {info['species']} on {info['stiffness']} ground "
          f"({info['stiffness_n_per_m']:g} N/m; {tag}: {info['kinematics']})")
    if info["took_off"]:
        print(f"  take-off at {info['take_off_time_s']:.4f} s: speed "
              f"{info['take_off_speed_m_s']:.3f} m/s at {info['take_off_angle_deg']:.1f} deg; "
              f"body pitch {info['body_pitch_at_take_off_deg']:.1f} deg, pitch rate "
              f"{info['pitch_rate_at_take_off_deg_s']:.0f} deg/s")
    else:
        print("  no take-off before the end of the kinematics")

    def when(x):
        return "none" if x is None else f"{x:.4f} s"

    print(f"  rear toe off: {when(info['rear_toe_off_time_s'])}; tipping onto the front toe: "
          f"{when(info['tipping_time_s'])}")
    stutters = ", ".join(f"{x:.4f}" for x in info["stutter_times_s"])
    print(f"  stutter: {('yes, at ' + stutters + ' s') if info['stutter'] else 'no'}")
    print(f"  peak vertical force {info['peak_vertical_force_over_weight']:.2f} body weights; "
          f"max slip {100 * info['max_slip_over_toe_length']:.2f} % of the toe length")
    if info["actuation"] != "kinematic":
        print(f"  joints {info['actuation_setting']}: tracking error RMS "
              f"{info['tracking_rms_deg']:.3f} deg, max {info['tracking_max_deg']:.3f} deg")
    if info["foot"] != "rigid":
        print(f"  foot: {info['foot']} (passive hallux and interphalangeal joints, "
              f"{info['foot_options']['stiffness_n_m_per_rad']:g} N m/rad)")
    print(f"  {info['integrator']}: {info['dynamics_evaluations']} dynamics evaluations in "
          f"{info['wall_time_s']:.3f} s")
    if args.out:
        print(f"  wrote {args.out}/ (timeseries.csv, run.json, figures)")
    return 0


# ---- replay ------------------------------------------------------------------------------
def _cmd_replay(args) -> int:
    import json
    from pathlib import Path

    from .errors import InputError
    from .jobs.output import read_csv_columns
    from .model.bird import load_bird

    d = Path(args.result_dir)
    run, ts = d / "run.json", d / "timeseries.csv"
    for p in (run, ts):
        if not p.exists():
            raise InputError("not an avianid result directory (write one with "
                             "`avianid perch --out DIR` or `avianid ground --out DIR`)",
                             source=str(p))
    info = json.loads(run.read_text())
    bird = load_bird(info["species"], "ground", **info["model_options"])
    from .viz import ReplayStyle, replay_from_columns, write_static_html

    replay = replay_from_columns(bird, read_csv_columns(ts), label=f"{info['species']} "
                                 f"{info['job']} take-off", source=str(ts))
    style = ReplayStyle(fps=args.fps, max_frames=args.max_frames)
    if args.html:
        write_static_html(replay, args.html, style)
        print(f"wrote {args.html}")
    if args.open:
        import time

        from .viz import LiveViewer

        with LiveViewer() as viewer:
            viewer.show(replay, style)
            print(f"meshcat replay at {viewer.url} (127.0.0.1 only); Ctrl-C to stop")
            try:
                while True:
                    time.sleep(1.0)
            except KeyboardInterrupt:
                pass
    if not (args.html or args.open):
        raise InputError("say what to do: --html FILE and/or --open", field="replay")
    return 0


def _cmd_bench(args) -> int:
    from .studies.bench import run_bench

    r = run_bench(sweep=not args.no_sweep, repeats=args.repeats, dynamic=not args.no_dynamic)
    if args.json:
        print_json(r)
        return 0
    g, inv = r["ground"], r["inverse"]
    print(f"ground take-off, guinea fowl, firm ground ({g['trial']}); reference RK4 at 2.5e-6 s: "
          f"{g['reference']['take_off_speed_m_s']:.4f} m/s at "
          f"{g['reference']['take_off_angle_deg']:.3f} deg")
    print(f"  RK4 1e-5 s : {g['rk4_wall_s']:.3f} s, {g['rk4_dynamics_evaluations']} evaluations, "
          f"{g['rk4_us_per_evaluation']:.2f} us/evaluation; speed error "
          f"{100 * g['rk4_take_off_speed_rel_error']:.4f} %, angle error "
          f"{g['rk4_take_off_angle_error_deg']:.4f} deg")
    print(f"  adaptive   : {g['fast_wall_s']:.3f} s, {g['fast_dynamics_evaluations']} evaluations, "
          f"{g['fast_speedup_vs_rk4']:.1f}x faster than RK4; speed error "
          f"{100 * g['fast_take_off_speed_rel_error']:.4f} %, angle error "
          f"{g['fast_take_off_angle_error_deg']:.4f} deg")
    print(f"inverse dynamics (dove perch trial, nv = {inv['nv']}): "
          f"{inv['inverse_dynamics_samples_per_s']:,.0f} samples/s")
    if "sweep" in r:
        for run in r["sweep"]["runs"]:
            print(f"sweep (16 ground cases): {run['workers']} worker(s) "
                  f"{run['cases_per_s']:.2f} cases/s")
    for name, d in r.get("dynamic", {}).items():
        print(f"dynamic run {name:17s}: {d['wall_s']:.2f} s, {d['dynamics_evaluations']} "
              f"evaluations (Radau); take-off {100 * d['take_off_speed_change']:+.3f} %, "
              f"{d['take_off_angle_change_deg']:+.3f} deg vs kinematic")
    print(r["note"])
    return 0


def _cmd_reproduce(args) -> int:
    import time

    from .jobs.output import staged_output, write_csv, write_json
    from .jobs.results import ground_columns, perch_columns
    from .studies.reproduce import report_markdown, run_reproduction
    from .viz import ReplayStyle, replay_from_reactions, replay_from_simulation, write_static_html
    from .viz.plots import figures_for_job

    t0 = time.perf_counter()
    rep = run_reproduction(progress=not args.quiet)
    files = []
    with staged_output(args.out) as stage:
        def rel(paths):
            files.extend(str(p.relative_to(stage)) for p in paths)

        fig = stage / "figures"
        fig.mkdir()
        rel(figures_for_job("stability_map", fig, maps=rep.results["stability_maps"]))
        rel(figures_for_job("toe_off", fig, results=rep.results["toe_off"]))
        tips, jumpers = rep.results["tipping"]
        rel(figures_for_job("tipping", fig, results=tips, jumpers=jumpers))
        rw, rn = rep.results["perch"]
        rel(figures_for_job("perch", fig, result=rw, without_wings=rn))
        bird, runs, T = rep.results["ground"]
        rel(figures_for_job("ground", fig, results={k: r.simulation for k, r in runs.items()},
                            bird=bird, toe_off_time_s=T))
        from .viz.compliance import plot_joint_compliance

        plot_joint_compliance(rep.results["compliance"], path=fig / "joint_compliance.png")
        rel([fig / "joint_compliance.png"])
        csv = stage / "csv"
        csv.mkdir()
        rel([write_csv(csv / "perch_diamond_dove_wings.csv", perch_columns(rw)),
             write_csv(csv / "perch_diamond_dove_no_wings.csv", perch_columns(rn))])
        rel([write_csv(csv / f"ground_guinea_fowl_{k}.csv", ground_columns(r, T))
             for k, r in runs.items()])
        html = stage / "replays"
        html.mkdir()
        style = ReplayStyle(max_frames=args.max_frames)
        rel([write_static_html(replay_from_reactions(rw.bird, rw.trajectory, rw.reactions,
                                                     label="diamond dove perch take-off"),
                               html / "perch_diamond_dove.html", style)])
        for k in ("soft", "firm"):
            rel([write_static_html(replay_from_simulation(runs[k].bird, runs[k].simulation,
                                                          label=f"guinea fowl, {k} ground"),
                                   html / f"ground_guinea_fowl_{k}.html", style)])
        rep.timings_s["figures, tables and replays"] = time.perf_counter() - t0 - sum(
            rep.timings_s.values())
        rows = [dict(r.__dict__) for r in rep.rows]
        rel([write_json(stage / "report.json", {"rows": rows, "timings_s": rep.timings_s}),
             write_json(stage / "joint_compliance.json",
                        {"experiment": rep.results["compliance"],
                         "pd_convergence": rep.results["pd_convergence"]})])
        (stage / "REPORT.md").write_text(report_markdown(rep, files=files), encoding="utf-8")
    n_ok = sum(r.agrees is True for r in rep.rows)
    n_no = sum(r.agrees is False for r in rep.rows)
    print(f"avianid reproduce: {n_ok} of {len(rep.rows)} paper statements agree, {n_no} do not "
          f"(kinematics are reconstructions); {time.perf_counter() - t0:.1f} s")
    print(f"  wrote {args.out}/REPORT.md, figures/, csv/, replays/")
    return 0


def _figures(stage, job: str, **results) -> list:
    """Write a job's figures into ``stage`` (matplotlib, via the leaf viz package)."""
    from .viz.jobs import figures_for_job

    return figures_for_job(job, stage, **results)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="avianid", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("info", help="print a species' model: joints, DOFs, masses, lengths")
    s.add_argument("--species", default="guinea_fowl", help="bundled name or path to a TOML")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_info)

    s = sub.add_parser("build-urdf", help="regenerate urdf/*.urdf from data/species/*.toml")
    s.add_argument("species", nargs="*", help="species names (default: all bundled)")
    s.add_argument("--out", help="output directory (default: the package's urdf/)")
    s.set_defaults(func=_cmd_build_urdf)

    s = sub.add_parser("stability-map", help="figure 5: stable CoG range vs acceleration angle")
    s.add_argument("--y-ratio", type=float, default=1.0, help="y'_B = CoG height / foot length")
    s.add_argument("--torque-ratio", type=float, default=0.0,
                   help="T'_B = T_B / (|R| x_C); > 0 nose-up, < 0 nose-down")
    s.add_argument("--angles", type=_float_list, default=None,
                   help="acceleration angles [deg], comma-separated (default 1..90)")
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", help="directory for CSV, JSON and the figure")
    s.set_defaults(func=_cmd_stability_map)

    s = sub.add_parser("kinematics", help="check a kinematics file (and convert it to .mot)")
    s.add_argument("file")
    s.add_argument("--cutoff-hz", type=float, default=None,
                   help="smoothing cut-off for 'sampling: dense' files")
    s.add_argument("--to-mot", help="write the kinematics as an OpenSim .mot file")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_cmd_kinematics)

    s = sub.add_parser("landmarks", help="digitised 2D landmarks -> joint angles, with a "
                       "segment-length (digitising error) check")
    s.add_argument("file")
    s.add_argument("--fps", type=float, default=None, help="frame rate (DeepLabCut/DLTdv)")
    s.add_argument("--facing", choices=("right", "left"), default=None)
    s.add_argument("--y-axis", choices=("up", "down"), default=None)
    s.add_argument("--max-length-variation", type=float, default=0.05,
                   help="warn when a segment length varies more than this fraction")
    s.add_argument("--species", default="unknown", help="species name for the output file")
    s.add_argument("--out", help="write a relative-convention kinematics CSV")
    s.set_defaults(func=_cmd_landmarks)

    def add_trial_args(s, job):
        from .kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS

        s.add_argument("kinematics", nargs="?", default=None,
                       help=f"kinematics file (default: the bundled {DEFAULT_TRIALS[job]} "
                       "trial, a reconstruction)")
        s.add_argument("--species", default=DEFAULT_SPECIES[job],
                       help="bundled species name or path to a species TOML")
        s.add_argument("--cutoff-hz", type=float, default=None,
                       help="smoothing cut-off for 'sampling: dense' kinematics")
        s.add_argument("--massive-legs", action="store_true",
                       help="leg segments carry mass (default: massless legs, as the paper)")
        s.add_argument("--slenderness", type=float, default=None,
                       help="body spheroid length/width (default: the species value)")
        s.add_argument("--cog-shift", type=float, default=0.0,
                       help="shift the body CoG forward along the body axis [m]")
        s.add_argument("--json", action="store_true")
        s.add_argument("--out", help="directory for timeseries.csv, run.json and figures")

    s = sub.add_parser("perch", help="perch take-off: gripping force and torque by inverse "
                       "dynamics, CoP, stability windows")
    add_trial_args(s, "perch")
    s.add_argument("--no-wings", action="store_true", help="model without wings")
    s.add_argument("--aero", action="store_true",
                   help="add quasi-steady blade-element wing aerodynamics (still air)")
    s.add_argument("--toe-off-time", type=float, default=None,
                   help="toe-off time T [s] (default: the file's toe_off_time_s)")
    s.add_argument("--sample-step", type=float, default=1e-3,
                   help="time step for the inverse dynamics [s]")
    s.set_defaults(func=_cmd_perch)

    s = sub.add_parser("ground", help="ground take-off: forward simulation on compliant toe "
                       "springs (rocking, stutter, tipping, take-off)")
    add_trial_args(s, "ground")
    s.add_argument("--stiffness", type=_stiffness, default="firm",
                   help="soft (2 kN/m), firm (40 kN/m), hard (80 kN/m) or a value in N/m")
    s.add_argument("--integrator", choices=("rk4", "adaptive"), default=None,
                   help="default: rk4 for the paper's model, adaptive (implicit Radau) when "
                   "joints are pd/elastic or the foot is articulated (those runs are stiff)")
    s.add_argument("--dt", type=float, default=1e-5, help="RK4 step [s] (paper: 1e-5)")
    s.add_argument("--actuation", choices=("kinematic", "pd", "elastic"), default="kinematic",
                   help="leg joints follow the kinematics exactly (the paper's), by PD "
                   "tracking, or through series-elastic springs")
    s.add_argument("--joint-stiffness", type=_per_joint_arg, default=None,
                   help="pd K_p or elastic spring stiffness [N m/rad]: one number, or "
                   "joint=value pairs, e.g. tmt=500,ankle=500,knee=300,hip=300")
    s.add_argument("--joint-damping", type=_per_joint_arg, default=None,
                   help="pd K_d or elastic damper [N m s/rad] (default: critically damped "
                   "on each joint's locked inertia)")
    s.add_argument("--feedforward", action="store_true",
                   help="pd/elastic: add the fixed-foot inverse-dynamics torque")
    s.add_argument("--foot", choices=("rigid", "articulated"), default="rigid",
                   help="one rigid foot segment (the paper's) or hallux + two digit-III "
                   "segments on passive springs with three contacts")
    s.add_argument("--foot-stiffness", type=float, default=None,
                   help="articulated foot joints' stiffness [N m/rad] (default 4, assumed)")
    s.add_argument("--foot-damping", type=float, default=None,
                   help="articulated foot joints' damping [N m s/rad] (default 0.02, assumed)")
    s.add_argument("--wings", dest="no_wings", action="store_false", default=True,
                   help="include the wings (default: none, as the paper's guinea fowl)")
    s.add_argument("--aero", action="store_true",
                   help="with --wings: blade-element wing aerodynamics (still air) as external "
                   "forces (the trial needs wing motion: wing columns or x_wing_* metadata)")
    s.set_defaults(func=_cmd_ground)

    s = sub.add_parser("replay", help="meshcat replay of a perch or ground result directory")
    s.add_argument("result_dir")
    s.add_argument("--html", help="write a self-contained static HTML replay (opens offline)")
    s.add_argument("--open", action="store_true",
                   help="serve a live meshcat viewer on 127.0.0.1 and wait")
    s.add_argument("--fps", type=float, default=30.0)
    s.add_argument("--max-frames", type=int, default=200)
    s.set_defaults(func=_cmd_replay)

    s = sub.add_parser("reproduce", help="the whole paper on the bundled data: figures, CSV, "
                       "HTML replays and REPORT.md (the main job)")
    s.add_argument("--out", default="avianid-results", help="output directory")
    s.add_argument("--max-frames", type=int, default=120, help="frames per HTML replay")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_reproduce)

    s = sub.add_parser("bench", help="measure the speed of the ground and perch jobs")
    s.add_argument("--json", action="store_true")
    s.add_argument("--repeats", type=int, default=3)
    s.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput figure")
    s.add_argument("--no-dynamic", action="store_true",
                   help="skip the PD / series-elastic / articulated-foot runs")
    s.set_defaults(func=_cmd_bench)

    from .studies import sweep

    s = sub.add_parser("sweep", help="run a parameter sweep locally or on a Dask cluster",
                       epilog=sweep.parameters_text(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    sweep.add_arguments(s)
    s.set_defaults(func=sweep.run_from_args)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except AvianidError as err:
        print(f"avianid: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
