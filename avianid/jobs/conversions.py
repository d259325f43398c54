"""Checking and converting kinematics input files (``avianid kinematics``, ``avianid landmarks``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..kinematics import (
    KinematicsFile,
    KinematicsMetadata,
    landmarks_to_angles,
    read_kinematics,
    read_landmarks,
    write_kinematics,
    write_mot,
)


def kinematics_summary(path: str | Path, *, cutoff_hz: float | None = None,
                       to_mot: str | Path | None = None) -> dict:
    """A kinematics file's metadata, span and joint ranges (JSON-ready); optionally written
    as an OpenSim ``.mot`` file.

    path: the kinematics file (CSV with the avianid metadata header).
    cutoff_hz: smoothing cut-off for 'sampling: dense' files [Hz]; None: the default.
    to_mot: where to write the kinematics as ``.mot``; None: not written.
    Joint ranges (``joints``) are in degrees, relative coordinates.
    """
    kf = read_kinematics(path)
    motion = kf.motion(cutoff_hz=cutoff_hz)
    md = kf.metadata
    q = kf.relative()
    info = {
        "file": str(path), "species": md.species, "convention": md.convention,
        "provenance": md.provenance, "source": md.source, "sampling": md.sampling,
        "angle_unit": md.angle_unit, "toe_off_time_s": md.toe_off_time_s,
        "rows": int(kf.t.size), "t_start_s": float(kf.t[0]), "t_end_s": float(kf.t[-1]),
        "joints": {n: {"min_deg": float(np.degrees(q[:, i].min())),
                       "max_deg": float(np.degrees(q[:, i].max()))}
                   for i, n in enumerate(kf.joint_names)},
    }
    if to_mot:
        write_mot(to_mot, motion.sample(kf.t))
        info["wrote_mot"] = str(to_mot)
    return info


def convert_landmarks(path: str | Path, *, fps: float | None = None, facing: str | None = None,
                      y_axis: str | None = None, max_length_variation: float = 0.05,
                      species: str = "unknown", out: str | Path | None = None):
    """Digitised 2D landmarks to relative joint angles, with the segment-length check;
    returns the :func:`avianid.kinematics.trajectory.landmarks_to_angles` result.

    path: the landmarks file (DeepLabCut, DLTdv or the avianid landmark CSV).
    fps: frame rate [1/s] for files counting frames.
    facing: "right" | "left"; None: the file's.
    y_axis: "up" | "down"; None: the file's.
    max_length_variation: warn when a segment length varies more than this fraction [-].
    species: species name written into the output file.
    out: where to write a relative-convention kinematics CSV ('sampling: dense'); None: not
        written.
    """
    lm = read_landmarks(path, fps=fps, facing=facing, y_axis=y_axis)
    ang = landmarks_to_angles(lm, max_length_variation=max_length_variation)
    if out:
        kf = KinematicsFile(
            metadata=KinematicsMetadata(species=species, convention="relative",
                                        provenance="measured", source=f"landmarks {path}",
                                        angle_unit="deg", sampling="dense"),
            t=ang.t, columns=ang.joint_names, values=ang.q, source=str(out))
        write_kinematics(out, kf)
    return ang


__all__ = ["convert_landmarks", "kinematics_summary"]
