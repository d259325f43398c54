"""OpenSim export of a model or a result: ``.osim``, coordinates, external loads, ID setup.

:func:`export_opensim` writes into one output directory, replaced whole and atomically
(:func:`avianid.jobs.files.staged_output`):

* ``NAME.osim``: the model (:mod:`avianid.model.osim`; NAME is the model's, e.g.
  ``diamond_dove_nowings``), always on a planar root;

and, for a result directory (``avianid perch|ground --out DIR``):

* ``NAME_coordinates.mot``: every coordinate of the model (root ``root_pitch``, ``root_x``,
  ``root_y``, the leg joints and, with wings, the twelve wing joints) on a uniform grid of
  step ``step_s`` over the result's time span, rotations in degrees, full double precision;
* for a ground result, ``NAME_external_loads.mot`` (each toe's force on the bird and its
  point, ground frame) and ``NAME_external_loads.xml`` (the ``ExternalLoads`` naming them);
* ``NAME_inverse_dynamics_setup.xml``: an ``InverseDynamicsTool`` setup that runs as is
  (``opensim.InverseDynamicsTool(path).run()``), unfiltered coordinates, writing
  ``NAME_inverse_dynamics.sto`` beside it.  For a perch result its ``root_x_force``,
  ``root_y_force`` and ``root_pitch_moment`` are the perch's reaction (F_x, F_y, M_z about
  the TMT joint), since the root is held at zero; for a ground result they are the residual
  the toe forces leave, which would vanish for exact data.

Where the coordinates come from (``coordinates_source`` in the returned info): for a perch
result the trial's kinematics are read again and evaluated exactly on the new grid when
the file still gives the result's coordinates (checked against ``timeseries.csv`` to
:data:`REEVALUATION_TOLERANCE_RAD`); otherwise, and for ground results (whose root moves
as simulated), the result's coordinates are interpolated by a not-a-knot cubic spline and
its toe forces linearly.  OpenSim's tool differentiates the sampled coordinates (a quintic
spline), so accelerations that step in time (the wing model's, at the start and end of the
upstroke) cannot be carried by any sampled file: the solver-level check with exact speeds
and accelerations agrees with avianid to 1e-9 of m g, the tool from the files only on a
motion without such steps.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import in_range, work_bound
from ..errors import InputError
from ..kinematics.mot import MotTable, write_mot
from ..kinematics.trajectory import Trajectory
from ..model.bird import BirdModel
from ..model.osim import (
    NEGLIGIBLE_MASS_KG,
    ROOT_COORDINATES,
    negligible_mass_links,
    osim_tree,
)
from ..model.urdf import build_robot
from .files import staged_output
from .inputs import ModelOptions, job_bird

DEFAULT_STEP_S = None
"""The default ``step_s``: None, the result's own sampling step (its samples exported as they
are, nothing resampled)."""
LOAD_IMPULSE_WARNING = 0.01
"""Resampled toe loads whose impulse differs from the result's by more than this fraction of
the result's absolute impulse (per direction) make the export warn: a coarser ``--step``
than the result's misses the short force spikes of the contact events."""
MAX_ROWS = 1_000_000
REEVALUATION_TOLERANCE_RAD = 1e-6
"""Largest difference between the re-read kinematics and a result's stored coordinates (12
significant digits) for the exact re-evaluation to be used."""
_OSIM_DOC = "40000"


@dataclass(frozen=True)
class ExportedMotion:
    """What a result gives the export: coordinates on the grid, and toe loads (ground)."""

    coordinates: Trajectory
    source: str
    loads: MotTable | None = None
    load_bodies: dict[str, str] | None = None
    step_s: float | None = None
    """The grid step [s] the coordinates (and loads) are on."""
    load_impulse_change: dict[str, float] | None = None
    """With loads: :func:`load_impulse_change` of them."""


def _grid(t0: float, t1: float, step_s: float) -> np.ndarray:
    work_bound((t1 - t0) / step_s + 1, MAX_ROWS, "rows", "--step",
               f"use a coarser --step (the result spans {t1 - t0:g} s)")
    t = t0 + step_s * np.arange(int(math.floor((t1 - t0) / step_s + 1e-9)) + 1)
    return t[t <= t1 + 1e-12]


def _stored(loaded, bird: BirdModel, source: str):
    """The result's stored times and its (n, 3 + nj) coordinates in .osim order."""
    cols = loaded.columns
    names = ROOT_COORDINATES + bird.joint_names
    missing = [n for n in ("replay_t",) + tuple(f"q_{n}" for n in names) if n not in cols]
    if missing:
        raise InputError(f"missing column(s) {', '.join(missing)}; write the result again with "
                         "this avianid", source=source, field=missing[0])
    t = np.asarray(cols["replay_t"], dtype=float)
    q = np.column_stack([cols[f"q_{n}"] for n in names])
    keep = np.r_[True, np.diff(t) > 0]  # repeated times (an event) carry the same pose
    return t[keep], q[keep], keep, names


def _perch_reevaluated(loaded, bird: BirdModel, t_stored, q_stored, t):
    """The perch trial's motion on ``t`` (root at zero), or None when the kinematics file
    cannot be read again or no longer gives the stored coordinates."""
    from .inputs import job_trial

    info = loaded.info
    try:
        trial = job_trial("perch", info.get("kinematics"), bird,
                          wings=bool(info["model_options"].get("wings", True)),
                          cutoff_hz=info.get("cutoff_hz"),
                          interpolation=(info.get("interpolation")
                                         if info.get("interpolation") in ("cubic", "quintic") else None))
        motion = trial.motion
        qs, _, _ = motion.evaluate(t_stored)
        qt, vt, at = motion.evaluate(t)
    except (InputError, OSError, TypeError, ValueError):
        return None
    cols = bird.columns_of(motion.joint_names, str(trial.path))
    if np.max(np.abs(qs[:, cols] - q_stored[:, 3:])) > REEVALUATION_TOLERANCE_RAD or \
            np.any(q_stored[:, :3] != 0.0):
        return None
    z = np.zeros((t.size, 3))
    return Trajectory(t, np.hstack([z, qt[:, cols]]), np.hstack([z, vt[:, cols]]),
                      np.hstack([z, at[:, cols]]), ROOT_COORDINATES + bird.joint_names,
                      ("rad", "m", "m") + ("rad",) * len(bird.joint_names))


def _spline(t_stored, q_stored, t, names) -> Trajectory:
    from scipy.interpolate import CubicSpline

    if t_stored.size < 4:
        raise InputError(f"{t_stored.size} samples; at least 4 are needed to resample",
                         field="replay_t")
    s = CubicSpline(t_stored, q_stored, axis=0)
    return Trajectory(t, s(t), s(t, 1), s(t, 2), names,
                      ("rad", "m", "m") + ("rad",) * (len(names) - 3))


def _ground_loads(loaded, robot, t, keep, source) -> tuple[MotTable, dict[str, str]]:
    cols = loaded.columns
    names = _toe_names(cols)
    if not names:
        raise InputError("no toe force columns (*_fx_n)", source=source)
    body_of = {j.child: j.parent for j in robot.joints if j.type == "fixed"}
    t_all = np.asarray(cols["t_s"], dtype=float)
    if t_all.shape != keep.shape:
        raise InputError("t_s and replay_t differ in length", source=source, field="t_s")
    tk = t_all[keep]
    labels, values = [], []
    for c in names:
        if c not in body_of:
            raise InputError(f"contact '{c}' is not a frame of the model", source=source,
                             field=f"{c}_fx_n")
        series = {"vx": cols[f"{c}_fx_n"], "vy": cols[f"{c}_fy_n"], "vz": None,
                  "px": cols[f"{c}_x_m"], "py": cols[f"{c}_y_m"], "pz": None}
        for k, col in series.items():
            labels.append(f"{c}_force_{k}")  # OpenSim's naming (as ground_force_vx)
            values.append(np.zeros(t.size) if col is None else
                          np.interp(t, tk, np.asarray(col, dtype=float)[keep]))
        for k in ("x", "y", "z"):
            labels.append(f"{c}_torque_{k}")
            values.append(np.zeros(t.size))
    table = MotTable("avianid toe forces on the bird (ground frame)", t, tuple(labels),
                     np.column_stack(values), False)
    return table, {c: body_of[c] for c in names}


def _toe_names(cols) -> list[str]:
    return [k[:-len("_fx_n")] for k in cols if k.endswith("_fx_n") and k != "grf_x_n"]


def sampling_step(t: np.ndarray) -> float:
    """A result's sampling step [s]: the median step of its distinct sample times t, to 12
    significant digits (the times' own rounding left out)."""
    return float(f"{float(np.median(np.diff(t))):.12g}")


def load_impulse_change(loaded, keep, loads: MotTable) -> dict[str, float]:
    """{"x", "y"}: the change of the summed toe loads' impulse [N s] in the export ``loads``
    against the result's samples, as a fraction of the result's absolute impulse (the
    integral of |F| over time, both by the trapezoidal rule)."""
    cols = loaded.columns
    t = np.asarray(cols["t_s"], dtype=float)[keep]
    toes = _toe_names(cols)
    out = {}
    for k in ("x", "y"):
        stored = sum(np.asarray(cols[f"{c}_f{k}_n"], dtype=float)[keep] for c in toes)
        exported = sum(loads.values[:, i] for i, label in enumerate(loads.labels)
                       if label.endswith(f"_force_v{k}"))
        scale = float(np.trapezoid(np.abs(stored), t))
        change = float(np.trapezoid(exported, loads.t)) - float(np.trapezoid(stored, t))
        out[k] = abs(change) / scale if scale > 0 else 0.0
    return out


def result_motion(loaded, t_step_s: float | None = DEFAULT_STEP_S) -> ExportedMotion:
    """The coordinates (and, for ground, the toe loads) of a loaded result on a uniform grid
    of step ``t_step_s`` [s] (None: the result's own, :func:`sampling_step`)."""
    bird = loaded.bird
    source = str(loaded.path)
    t_st, q_st, keep, names = _stored(loaded, bird, source)
    if t_step_s is None:
        t_step_s = sampling_step(t_st)
    t = _grid(float(t_st[0]), float(t_st[-1]), t_step_s)
    if loaded.job == "perch":
        traj = _perch_reevaluated(loaded, bird, t_st, q_st, t)
        if traj is not None:
            return ExportedMotion(traj, "kinematics file re-evaluated: "
                                  f"{loaded.info.get('kinematics')}", step_s=t_step_s)
    traj = _spline(t_st, q_st, t, names)
    how = "timeseries.csv coordinates, cubic spline"
    if loaded.job != "ground":
        return ExportedMotion(traj, how, step_s=t_step_s)
    loads, bodies = _ground_loads(loaded, build_robot(bird.morphology, bird.variant), t, keep,
                                  source)
    return ExportedMotion(traj, how + "; toe forces linearly interpolated", loads, bodies,
                          step_s=t_step_s,
                          load_impulse_change=load_impulse_change(loaded, keep, loads))


def _doc(child_tag: str, name: str) -> tuple[ET.Element, ET.Element]:
    doc = ET.Element("OpenSimDocument", Version=_OSIM_DOC)
    return doc, ET.SubElement(doc, child_tag, name=name)


def _text(parent, tag, text) -> None:
    ET.SubElement(parent, tag).text = text


def _write_xml(path: Path, doc: ET.Element) -> None:
    ET.indent(doc, space="  ")
    path.write_text(ET.tostring(doc, encoding="unicode", xml_declaration=True) + "\n",
                    encoding="utf-8")


def external_loads_xml(path: Path, datafile: str, bodies: dict[str, str]) -> None:
    """An ``ExternalLoads`` file: one ``ExternalForce`` per toe, force and point in ground."""
    doc, loads = _doc("ExternalLoads", "toe_forces")
    objects = ET.SubElement(loads, "objects")
    for contact, body in bodies.items():
        f = ET.SubElement(objects, "ExternalForce", name=contact)
        _text(f, "applied_to_body", body)
        _text(f, "force_expressed_in_body", "ground")
        _text(f, "point_expressed_in_body", "ground")
        _text(f, "force_identifier", f"{contact}_force_v")
        _text(f, "point_identifier", f"{contact}_force_p")
        _text(f, "torque_identifier", f"{contact}_torque_")
        _text(f, "data_source_name", "toe_forces")
    ET.SubElement(loads, "groups")
    _text(loads, "datafile", datafile)
    _write_xml(path, doc)


def inverse_dynamics_setup(path: Path, final_dir: Path, name: str, model_file: str,
                           coordinates_file: str, t_range: tuple[float, float],
                           loads_file: str | None) -> str:
    """An ``InverseDynamicsTool`` setup written to ``path``, naming its files in
    ``final_dir`` by absolute paths (OpenSim 4.6's tool resolves relative ones against the
    working directory, not the setup's); returns the output file name."""
    out = f"{name}_inverse_dynamics.sto"
    doc, tool = _doc("InverseDynamicsTool", f"{name}_inverse_dynamics")
    _text(tool, "results_directory", str(final_dir))
    _text(tool, "model_file", str(final_dir / model_file))
    _text(tool, "time_range", f"{t_range[0]!r} {t_range[1]!r}")
    _text(tool, "forces_to_exclude", "Muscles")
    _text(tool, "external_loads_file", str(final_dir / loads_file) if loads_file else "")
    _text(tool, "coordinates_file", str(final_dir / coordinates_file))
    _text(tool, "lowpass_cutoff_frequency_for_coordinates", "-1")
    _text(tool, "output_gen_force_file", out)
    _write_xml(path, doc)
    return out


def export_opensim(out: str | Path, *, result_dir: str | Path | None = None,
                   species=None, model: ModelOptions | None = None,
                   step_s: float | None = DEFAULT_STEP_S, force: bool = False,
                   species_dirs=()) -> dict:
    """Write the OpenSim files of a species model (``species``: a name among the bundled
    species, ``species_dirs`` and ``AVIANID_SPECIES_PATH``'s, or a TOML path; with ``model``
    options) or of
    a result directory (``result_dir``; its own model) into ``out``; returns the info
    (files, coordinates, the negligible mass and where the coordinates came from).

    step_s: the grid step [s] of the exported coordinates and loads (None: the result's own
    sampling step, so nothing is resampled).  A ground export reports in
    ``load_impulse_change`` how much the resampled toe loads' impulse differs from the
    result's (fractions, x and y), and warns above :data:`LOAD_IMPULSE_WARNING`."""
    if (result_dir is None) == (species is None):
        raise InputError("give a result directory or --species (one of the two)",
                         field="--species")
    if step_s is not None:
        in_range(step_s, "--step (step_s)", 1e-6, 0.1, unit="s", advice="e.g. 1e-3 s")
    motion, loaded, id_output = None, None, None
    if result_dir is not None:
        from .result_dir import load_result

        if model is not None:
            raise InputError("a result directory carries its own model options; drop the "
                             "model options or export --species instead", field="--no-wings")
        if os.path.realpath(out) == os.path.realpath(result_dir):
            raise InputError("is the result directory itself; the export would replace the "
                             "result: give another --out", source=str(out), field="--out")
        loaded = load_result(result_dir)
        bird = loaded.bird
        motion = result_motion(loaded, step_s)
    else:
        bird = job_bird(species, model or ModelOptions(), species_dirs=tuple(species_dirs))
    robot = build_robot(bird.morphology, bird.variant)
    name = robot.name
    files = {"model": f"{name}.osim"}
    final = Path(os.path.abspath(out))
    with staged_output(out, job="export-opensim", force=force) as stage:
        osim_tree(robot).write(stage / files["model"], encoding="UTF-8", xml_declaration=True)
        if motion is not None:
            files["coordinates"] = f"{name}_coordinates.mot"
            write_mot(stage / files["coordinates"], motion.coordinates,
                      name=f"{name} coordinates ({motion.source})")
            loads_xml = None
            if motion.loads is not None:
                files["external_loads_data"] = f"{name}_external_loads.mot"
                files["external_loads"] = loads_xml = f"{name}_external_loads.xml"
                write_mot(stage / files["external_loads_data"], motion.loads)
                external_loads_xml(stage / loads_xml, str(final / files["external_loads_data"]),
                                   motion.load_bodies)
            t = motion.coordinates.t
            files["inverse_dynamics_setup"] = f"{name}_inverse_dynamics_setup.xml"
            id_output = inverse_dynamics_setup(
                stage / files["inverse_dynamics_setup"], final, name, files["model"],
                files["coordinates"], (float(t[0]), float(t[-1])), loads_xml)
    info = {"job": "export-opensim", "out": str(out), "model": name,
            "source": str(result_dir) if result_dir is not None else str(species),
            "files": files, "mass_kg": bird.total_mass_kg,
            "negligible_mass_kg": NEGLIGIBLE_MASS_KG,
            "negligible_mass_links": list(negligible_mass_links(bird.morphology, bird.variant)),
            "coordinates": list(ROOT_COORDINATES + bird.joint_names)}
    if motion is not None:
        t = motion.coordinates.t
        info.update({"result_job": loaded.job, "step_s": motion.step_s, "rows": int(t.size),
                     "t_start_s": float(t[0]), "t_end_s": float(t[-1]),
                     "coordinates_source": motion.source, "inverse_dynamics_output": id_output})
        warnings = []
        change = motion.load_impulse_change
        if change is not None:
            info["load_impulse_change"] = change
            worst = max(change, key=change.get)
            if change[worst] > LOAD_IMPULSE_WARNING:
                warnings.append(f"the resampled toe loads' {worst} impulse differs from the "
                                f"result's by {100 * change[worst]:.1f} % of its absolute impulse "
                                "(the contact events' force spikes fall between the samples): "
                                "drop --step to export the result's own samples")
        if loaded.info.get("aero"):
            warnings.append("the result's blade-element wing forces are not exported: "
                            "OpenSim's inverse dynamics leaves them out of the reactions "
                            "and the joint torques (avianid's result has them in both)")
        if warnings:
            info["warning"] = "; ".join(warnings)
    return info


__all__ = ["DEFAULT_STEP_S", "ExportedMotion", "LOAD_IMPULSE_WARNING", "load_impulse_change",
           "sampling_step", "export_opensim", "external_loads_xml",
           "inverse_dynamics_setup", "result_motion"]
