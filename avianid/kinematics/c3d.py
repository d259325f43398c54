"""Motion-capture markers from a C3D file, projected onto the bird's sagittal plane.

:func:`read_c3d_landmarks` reads the 3D marker trajectories with ezc3d (the optional ``c3d``
extra: ``pip install avianid[c3d]``), matches marker labels to landmark names as
:func:`~avianid.kinematics.landmark_files.read_landmarks` does (aliases, ``names``,
``ignore``), converts POINT:UNITS to metres and projects every marker onto a plane:

* ``sagittal_axes="x,z"`` (any two of ``x``, ``y``, ``z``, each optionally ``-``): the first
  lab axis is forward (the way the bird faces), the second up;
* ``sagittal_axes="fit"`` (``"fit:y"`` etc. for a lab vertical other than +z): the
  least-squares plane of all markers over all frames (PCA: the normal is the direction of
  least spread); up is the lab vertical projected into that plane, forward is perpendicular
  to it, signed so that the front toe lies ahead of the rear toe on average.

The out-of-plane RMS (distance of the markers from the plane) is reported in
:class:`SagittalProjection`; a large value means the markers do not move in one plane.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ._tables import _norm
from .landmark_files import checked_name_map, landmark_of
from .landmarks import LANDMARK_NAMES, Landmarks

__all__ = ["SagittalProjection", "read_c3d_landmarks"]

_UNIT_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}
_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class SagittalProjection:
    """How 3D markers were projected onto the sagittal plane.

    Attributes:
        method: "axes" or "fit".
        forward, up: (3,) unit vectors of the plane's x (forward) and y (up) axes in lab
            coordinates.
        normal: (3,) unit normal (forward x up).
        out_of_plane_rms_m: RMS distance of all markers (all frames) from the plane [m]
            (for "axes", the plane through the markers' mean position).
        unit_in_file: POINT:UNITS of the file.
    """

    method: str
    forward: np.ndarray
    up: np.ndarray
    normal: np.ndarray
    out_of_plane_rms_m: float
    unit_in_file: str

    def to_dict(self) -> dict:
        return {"method": self.method, "forward": self.forward.tolist(), "up": self.up.tolist(),
                "normal": self.normal.tolist(), "out_of_plane_rms_m": self.out_of_plane_rms_m,
                "unit_in_file": self.unit_in_file}


def _import_ezc3d():
    try:
        import ezc3d
    except ImportError as err:
        raise InputError("reading C3D files needs ezc3d: pip install 'avianid[c3d]' (or pip "
                         "install ezc3d)", field="ezc3d") from err
    return ezc3d


def _parse_axes(text: str, source: str) -> tuple[str, np.ndarray | None, np.ndarray | None]:
    """("axes", forward, up) or ("fit", lab vertical, None) from a --sagittal-axes value."""
    spec = "".join(str(text).lower().split())

    def axis(s: str) -> np.ndarray:
        s = s.strip()
        sign = -1.0 if s.startswith("-") else 1.0
        name = s.lstrip("+-")
        if name not in _AXES:
            raise InputError("axes are x, y or z, optionally signed (e.g. 'x,z' or '-y,z'; or "
                             "'fit', 'fit:y')", source=source, field="sagittal_axes", value=text)
        v = np.zeros(3)
        v[_AXES[name]] = sign
        return v

    if spec == "fit" or spec.startswith("fit:"):
        return "fit", axis(spec[4:] or "z"), None
    parts = spec.split(",")
    if len(parts) != 2:
        raise InputError("give two lab axes 'forward,up' (e.g. 'x,z') or 'fit'", source=source,
                         field="sagittal_axes", value=text)
    forward, up = axis(parts[0]), axis(parts[1])
    if abs(forward @ up) > 0:
        raise InputError("forward and up must be different axes", source=source,
                         field="sagittal_axes", value=text)
    return "axes", forward, up


def _fit_plane(points: np.ndarray, vertical: np.ndarray, front: np.ndarray, rear: np.ndarray,
               source: str) -> tuple[np.ndarray, np.ndarray]:
    """(forward, up) of the least-squares plane of ``points`` (m, 3)."""
    centred = points - points.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    if sv[1] <= 1e-9 * max(sv[0], 1e-300):
        raise InputError("the markers lie on a line: no plane can be fitted; give the axes "
                         "(--sagittal-axes x,z)", source=source, field="sagittal_axes")
    normal = vt[2]
    up = vertical - (vertical @ normal) * normal
    if np.linalg.norm(up) < 0.1:
        raise InputError("the fitted plane is nearly horizontal (the lab vertical is almost "
                         "normal to it): check the vertical ('fit:y' for y up) or give the axes",
                         source=source, field="sagittal_axes")
    up /= np.linalg.norm(up)
    forward = np.cross(up, normal)
    if np.mean((front - rear) @ forward) < 0:
        forward = -forward
    return forward, up


def read_c3d_landmarks(path: str | Path, *, sagittal_axes: str = "fit",
                       names: Mapping[str, str] | None = None, ignore: Sequence[str] = ()
                       ) -> tuple[Landmarks, SagittalProjection]:
    """Landmarks [m] in the sagittal plane from the markers of a C3D file (module docstring).

    ``names`` maps C3D marker labels to landmark names; labels that are neither landmarks
    (or aliases) nor in ``ignore`` are an error listing them.  Raises :class:`InputError`
    naming the file and the marker for a file ezc3d cannot read, a missing POINT:UNITS or
    POINT:RATE, a marker gap (an invalid or NaN sample) or a landmark given twice.
    """
    source = str(path)
    ezc3d = _import_ezc3d()
    if not Path(path).is_file():
        raise InputError("no such file", source=source)
    try:
        c3d = ezc3d.c3d(source)
    except (OSError, RuntimeError, ValueError) as err:
        raise InputError(f"not a readable C3D file ({err})", source=source) from err
    params = c3d["parameters"].get("POINT", {})
    labels = [str(s).strip() for s in params.get("LABELS", {}).get("value", [])]
    points = np.asarray(c3d["data"]["points"], dtype=float)
    if not labels or points.ndim != 3 or points.shape[1] != len(labels) or points.shape[2] == 0:
        raise InputError(f"no marker data (POINT:LABELS {len(labels)} labels, points "
                         f"{points.shape})", source=source, field="POINT:LABELS")
    units = [str(u).strip().lower() for u in params.get("UNITS", {}).get("value", [])]
    if not units or units[0] not in _UNIT_TO_M:
        raise InputError(f"POINT:UNITS is {units[0] if units else 'missing'}; expected one of "
                         f"{', '.join(_UNIT_TO_M)}", source=source, field="POINT:UNITS")
    rates = list(params.get("RATE", {}).get("value", [])) or [c3d["header"]["points"]["frame_rate"]]
    rate = float(rates[0])
    if not (math.isfinite(rate) and rate > 0):
        raise InputError("POINT:RATE must be a positive frame rate [Hz]", source=source,
                         field="POINT:RATE", value=rate)
    mode, first_axis, second_axis = _parse_axes(sagittal_axes, source)

    rename = checked_name_map(names, labels, "marker", source)
    ignored = {_norm(n) for n in ignore}
    chosen: dict[str, int] = {}
    unknown = []
    for i, label in enumerate(labels):
        canon = landmark_of(label, rename, ignored)
        if canon == "":
            continue
        if canon is None:
            unknown.append(label)
        elif canon in chosen:
            raise InputError(f"markers '{labels[chosen[canon]]}' and '{label}' both give landmark "
                             f"'{canon}'", source=source, field=label)
        else:
            chosen[canon] = i
    if unknown:
        raise InputError(f"marker(s) {', '.join(unknown)} are not landmarks (valid: "
                         f"{', '.join(LANDMARK_NAMES)}); ignore them (--ignore "
                         f"{','.join(unknown)}) or map them (--map MODEL=MARKER, MODEL a landmark name)",
                         source=source, field=unknown[0])
    missing = [n for n in LANDMARK_NAMES if n not in chosen]
    if missing:
        raise InputError(f"no marker for landmark(s) {', '.join(missing)}; markers: "
                         f"{', '.join(labels)}. Map one (--map {missing[0]}=MARKER)",
                         source=source, field=missing[0])
    order = list(LANDMARK_NAMES)
    xyz = np.transpose(points[:3][:, [chosen[n] for n in order], :], (2, 1, 0))  # (n, k, 3)
    xyz = xyz * _UNIT_TO_M[units[0]]
    bad = ~np.isfinite(xyz).all(axis=2)
    if bad.any():
        frame, k = (int(v) for v in np.argwhere(bad)[0])
        raise InputError(f"marker has no valid position in {int(bad[:, k].sum())} frame(s), "
                         f"first frame {frame + 1}; fill the gap in the mocap software or trim "
                         "the trial", source=source, field=labels[chosen[order[k]]], row=frame + 1)
    flat = xyz.reshape(-1, 3)
    if mode == "fit":
        forward, up = _fit_plane(flat, first_axis, xyz[:, order.index("toe_front")],
                                 xyz[:, order.index("toe_rear")], source)
    else:
        forward, up = first_axis, second_axis
    normal = np.cross(forward, up)
    off = (flat - flat.mean(axis=0)) @ normal
    projection = SagittalProjection(mode, forward, up, normal, float(np.sqrt(np.mean(off**2))),
                                    units[0])
    xy = np.stack([xyz @ forward, xyz @ up], axis=-1)
    t = np.arange(xyz.shape[0]) / rate
    return Landmarks(t, tuple(order), xy, unit="m", source=source), projection
