"""Checking and converting kinematics input files (``avianid kinematics``, ``avianid landmarks``)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import replaced_file
from ..errors import InputError
from ..kinematics import (
    KinematicsFile,
    KinematicsMetadata,
    landmarks_to_angles,
    read_kinematics,
    read_landmarks,
    write_kinematics,
    write_mot,
)
from ..kinematics.c3d import SagittalProjection, read_c3d_landmarks
from ..kinematics.csv_file import MEASURED_ANGLE_COLUMNS
from ..kinematics.landmark_files import MAX_GAP_FRAMES
from ..kinematics.landmarks import LandmarkAngles, Landmarks, ToeOff, detect_toe_off
from ..kinematics.residual_analysis import ResidualAnalysis, residual_analysis


def kinematics_summary(path: str | Path, *, cutoff_hz: float | None = None,
                       to_mot: str | Path | None = None) -> dict:
    """A kinematics file's metadata, span and joint ranges (JSON-ready); optionally written
    as an OpenSim ``.mot`` file.

    path: the kinematics file (CSV with the avianid metadata header).
    cutoff_hz: smoothing cut-off for 'sampling: dense' files [Hz]; None: the file's
        ``cutoff_hz``.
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
        "cutoff_hz": cutoff_hz if cutoff_hz is not None else md.cutoff_hz,
        "rows": int(kf.t.size), "t_start_s": float(kf.t[0]), "t_end_s": float(kf.t[-1]),
        "joints": {n: {"min_deg": float(np.degrees(q[:, i].min())),
                       "max_deg": float(np.degrees(q[:, i].max()))}
                   for i, n in enumerate(kf.joint_names)},
    }
    if to_mot:
        write_mot(to_mot, motion.sample(kf.t))
        info["wrote_mot"] = str(to_mot)
    return info


@dataclass(frozen=True)
class LandmarkConversion:
    """What ``avianid landmarks`` made of a landmark file.

    Attributes:
        landmarks: the landmarks as read (x forward, y up; C3D: projected, metres).
        angles: absolute segment angles and relative joint coordinates, per frame.
        cutoff_hz: the smoothing cut-off written into the output [Hz] (None: residual
            analysis found none and no output was asked for; ``cutoff_error`` says why).
        residual: the residual analysis that chose it (None when the cut-off was given).
        toe_off_time_s: the toe-off time written into the output [s] (None: not found and
            no output asked for; ``toe_off_error`` says why).
        toe_off: the detection (None when the time was given).
        projection: the sagittal-plane projection of C3D markers (None for 2D files).
        metadata: the output file's metadata.
        out: the file written (None: none).
    """

    landmarks: Landmarks
    angles: LandmarkAngles
    cutoff_hz: float
    residual: ResidualAnalysis | None
    toe_off_time_s: float | None
    toe_off: ToeOff | None
    projection: SagittalProjection | None
    metadata: KinematicsMetadata
    out: str | None = None
    toe_off_error: str | None = None
    cutoff_error: str | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        lm, ang = self.landmarks, self.angles
        return {
            "file": lm.source, "frames": int(lm.t.size), "frame_rate_hz": _rate(lm.t),
            "unit": lm.unit, "filled_frames": dict(lm.filled),
            "cutoff_hz": self.cutoff_hz,
            "cutoff_method": ("residual analysis (Winter)" if self.residual else
                              "given" if self.cutoff_hz is not None else "not found"),
            "cutoff_error": self.cutoff_error,
            "residual_analysis": self.residual.to_dict() if self.residual else None,
            "toe_off_time_s": self.toe_off_time_s,
            "toe_off_method": ("detected" if self.toe_off else
                               "given" if self.toe_off_time_s is not None else "not found"),
            "toe_off_rule": self.toe_off.rule if self.toe_off else None,
            "toe_off_error": self.toe_off_error,
            "sagittal_projection": self.projection.to_dict() if self.projection else None,
            "segment_lengths": {s: {"mean": float(ang.lengths.mean[i]),
                                    "max_relative_deviation":
                                        float(ang.lengths.max_relative_deviation[i])}
                                for i, s in enumerate(ang.lengths.segments)},
            "species": self.metadata.species, "out": self.out,
        }


def _rate(t: np.ndarray) -> float:
    return float((t.size - 1) / (t[-1] - t[0]))


def _read(path, *, fps, facing, y_axis, names, ignore, min_likelihood, max_gap_frames,
          sagittal_axes):
    if str(path).lower().endswith(".c3d"):
        for option, value in (("--fps", fps), ("--facing", facing), ("--y-axis", y_axis),
                              ("--min-likelihood", min_likelihood)):
            if value is not None:
                raise InputError(f"{option} does not apply to C3D files (the frame rate and "
                                 "axes come from the file and --sagittal-axes)", source=str(path),
                                 field=option, value=value)
        return read_c3d_landmarks(path, sagittal_axes=sagittal_axes or "fit", names=names,
                                  ignore=ignore)
    if sagittal_axes is not None:
        raise InputError("--sagittal-axes applies to C3D files only", source=str(path),
                         field="--sagittal-axes", value=sagittal_axes)
    return read_landmarks(path, fps=fps, facing=facing, y_axis=y_axis, names=names,
                          ignore=ignore, min_likelihood=min_likelihood,
                          max_gap_frames=max_gap_frames), None


def convert_landmarks(path: str | Path, *, fps: float | None = None, facing: str | None = None,
                      y_axis: str | None = None, max_length_variation: float = 0.05,
                      species: str = "unknown", out: str | Path | None = None,
                      names: Mapping[str, str] | None = None, ignore: Sequence[str] = (),
                      min_likelihood: float | None = None,
                      max_gap_frames: int = MAX_GAP_FRAMES,
                      cutoff_hz: float | str = "auto", toe_off_time_s: float | None = None,
                      sagittal_axes: str | None = None) -> LandmarkConversion:
    """Digitised landmarks (2D file or C3D markers) to a kinematics file ready for ``perch`` /
    ``ground``: relative joint angles, the video's absolute foot and body angles
    (``foot_absolute_angle``, ``body_absolute_angle``, degrees), the smoothing cut-off and
    the toe-off time in the metadata.

    path: DeepLabCut, DLTdv or avianid landmark CSV, or a ``.c3d`` motion-capture file.
    fps, facing, y_axis: as :func:`avianid.kinematics.read_landmarks` (2D files only).
    max_length_variation: warn when a segment length varies more than this fraction [-].
    species: species name written into the output file.
    out: where to write the kinematics CSV (``sampling: dense``; written whole or not at
        all); None: not written.
    names: file body part / marker -> landmark name; ignore: body parts to leave out.
    min_likelihood, max_gap_frames: DeepLabCut likelihood filter; dropped points are
        interpolated over interior gaps of at most ``max_gap_frames`` frames, longer gaps are
        an error (:func:`read_landmarks`).
    cutoff_hz: the cut-off [Hz], or "auto": Winter's residual analysis on the four joint
        angles (:func:`avianid.kinematics.residual_analysis.residual_analysis`; the highest
        joint's cut-off is taken).
    toe_off_time_s: the toe-off time [s]; None: detected from the toe landmarks
        (:data:`avianid.kinematics.landmarks.TOE_OFF_RULE`); failure is an error when
        ``out`` is given (as is a residual analysis that finds no cut-off).
    sagittal_axes: C3D only: "forward,up" lab axes (e.g. "x,z") or "fit" (the default).
    """
    lm, projection = _read(path, fps=fps, facing=facing, y_axis=y_axis, names=names,
                           ignore=ignore, min_likelihood=min_likelihood,
                           max_gap_frames=max_gap_frames, sagittal_axes=sagittal_axes)
    ang = landmarks_to_angles(lm, max_length_variation=max_length_variation)
    residual, cutoff_error = None, None
    if isinstance(cutoff_hz, str):
        if cutoff_hz.strip().lower() != "auto":
            raise InputError("must be 'auto' or a frequency [Hz]", field="--cutoff-hz",
                             value=cutoff_hz)
        try:
            residual = residual_analysis(ang.t, ang.q, ang.joint_names, source=str(path))
            cutoff = residual.cutoff_hz
        except InputError as err:
            if out:
                raise
            cutoff, cutoff_error = None, str(err)
    else:
        cutoff = float(cutoff_hz)
        nyquist = 0.5 * _rate(lm.t)
        if not (math.isfinite(cutoff) and 0 < cutoff < nyquist):
            raise InputError(f"must be in (0, {nyquist:.4g}) Hz, below the Nyquist frequency",
                             source=str(path), field="--cutoff-hz", value=cutoff)
    toe_off, toe_error = None, None
    if toe_off_time_s is None:
        try:
            toe_off = detect_toe_off(lm)
            toe_off_time_s = toe_off.time_s
        except InputError as err:
            if out:
                raise
            toe_error = str(err)
    elif not (lm.t[0] <= toe_off_time_s <= lm.t[-1]):
        raise InputError(f"{toe_off_time_s} s is outside the record [{lm.t[0]:.6g}, "
                         f"{lm.t[-1]:.6g}] s", source=str(path), field="--toe-off-time",
                         value=toe_off_time_s)
    md = _metadata(path, lm, species, cutoff, residual, toe_off_time_s, toe_off, projection)
    if out:
        kf = KinematicsFile(
            metadata=md, t=ang.t,
            columns=ang.joint_names + MEASURED_ANGLE_COLUMNS,
            values=np.column_stack([ang.q, ang.phi[:, ang.segments.index("foot")],
                                    ang.phi[:, ang.segments.index("body")]]),
            source=str(out))
        _write_whole(out, kf)
    return LandmarkConversion(lm, ang, cutoff, residual, toe_off_time_s, toe_off, projection, md,
                              str(out) if out else None, toe_error, cutoff_error)


def _metadata(path, lm, species, cutoff, residual, toe_off_time_s, toe_off, projection):
    extra = [("x_frame_rate_hz", f"{_rate(lm.t):.6g}")]
    if residual:
        per_joint = ", ".join(f"{c} {residual.channel_cutoff_hz[i]:.3g} Hz"
                              for i, c in enumerate(residual.channels))
        extra.append(("x_cutoff_method", f"residual analysis (Winter): noise line fitted over "
                      f"{residual.fit_band_hz[0]:.4g}-{residual.fit_band_hz[1]:.4g} Hz; per "
                      f"joint {per_joint}; the highest is used"))
    else:
        extra.append(("x_cutoff_method", "given (--cutoff-hz)" if cutoff is not None else
                      "not found"))
    if toe_off:
        extra.append(("x_toe_off_method", f"detected at row {toe_off.row}: {toe_off.rule}"))
    elif toe_off_time_s is not None:
        extra.append(("x_toe_off_method", "given (--toe-off-time)"))
    if lm.filled:
        extra.append(("x_likelihood_filled_frames",
                      ", ".join(f"{n} {k}" for n, k in lm.filled)))
    source = f"landmarks {path}"
    if projection:
        source = f"C3D markers {path}"
        extra.append(("x_sagittal_plane", f"{projection.method}: forward "
                      f"{np.round(projection.forward, 6).tolist()}, up "
                      f"{np.round(projection.up, 6).tolist()} (lab axes)"))
        extra.append(("x_out_of_plane_rms_m", f"{projection.out_of_plane_rms_m:.6g}"))
    notes = ("joint angles from digitised landmarks; foot_absolute_angle and "
             "body_absolute_angle are the foot (rear toe -> front toe) and back-line "
             "directions measured on the video, anticlockwise from the horizontal, in degrees; "
             "they are kept for reference and not used by the model")
    return KinematicsMetadata(species=species, convention="relative", provenance="measured",
                              source=source, angle_unit="deg", sampling="dense",
                              toe_off_time_s=toe_off_time_s, cutoff_hz=cutoff, notes=notes,
                              extra=tuple(extra))


def _write_whole(out: str | Path, kf: KinematicsFile) -> None:
    """Write ``kf`` to ``out`` through a temporary file beside it: all or nothing."""
    with replaced_file(out) as tmp:
        write_kinematics(tmp, kf)


__all__ = ["LandmarkConversion", "convert_landmarks", "kinematics_summary"]
