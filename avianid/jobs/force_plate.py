"""A force-plate record against a run's predicted reaction: alignment, resampling, errors.

The record (:mod:`avianid.kinematics.force_plate_file`: force ON the bird, +x forward, +y up,
moments nose-up, CoP on the line y = 0 of the run's world frame) is placed on the run's
clock by a time offset: the measured value at run time t is the record's at t - offset.  The
offset is given, or estimated by the cross-correlation of F_y: the record is resampled
(linearly) on a uniform grid of the run's step, the Pearson correlation between the
predicted F_y and every window of the record that covers the compared span is computed, and
the best whole-sample lag is refined by a parabola through the three correlations around it.
The record must cover the compared span at the offset used (otherwise an error).

Then the record is interpolated linearly at the run's sample times over the compared span
(the perch model's valid region t/T <= 0.7, the ground run's whole span) and compared:

* ``rms_error_fx_over_weight``, ``rms_error_fy_over_weight``: RMS of measured - predicted,
  over m g;
* ``peak_fy_measured_over_weight``, ``peak_fy_predicted_over_weight``;
* ``r2_fy`` (and ``r2_fx``): 1 - sum (measured - predicted)^2 / sum (measured - its mean)^2;
* ``rms_error_cop_x_m``: on the samples where both F_y are at least
  :data:`COP_MIN_FY_OVER_WEIGHT` m g (the CoP is undefined as F_y -> 0); the measured CoP is
  the record's ``cop_x_m`` or, failing that, M_z / F_y;
* ``rms_error_mz_n_m``: when the record gives the moment;
* ``warnings``: what makes the comparison doubtful (a weak correlation under an estimated
  offset, a peak far from the predicted one, |F_x| above |F_y|: swapped columns?).

A record whose F_y is negative over most of it (the force on the plate, not on the bird)
is an error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._checks import work_bound
from ..conventions import G
from ..errors import InputError
from ..kinematics.force_plate_file import ForcePlateRecord, read_force_plate

COP_MIN_FY_OVER_WEIGHT = 0.1
"""CoPs are compared only where measured and predicted F_y are at least this many m g."""

MAX_CORRELATION_WORK = 2e9
"""Most multiply-adds the offset search may take (record samples x run samples)."""

SIGN_CONVENTION = ("force on the bird (the support's reaction), world frame: +x forward, +y up; "
                   "moments about +z, positive nose-up")
COP_FRAME = ("x [m] on the line y = 0 of the run's world frame (perch: through the perch "
             "contact; ground: the ground surface), from the world origin; moments about it")


@dataclass(frozen=True)
class PredictedLoads:
    """A run's predicted support reaction over the span to compare.

    t_s: (n,) [s]; force_n: (n, 2) F_x, F_y on the bird [N]; moment_z_n_m: (n,) about the
    world origin [N m]; weight_n: m g [N]; what: label for messages ("perch t/T <= 0.7", ...).
    """

    t_s: np.ndarray
    force_n: np.ndarray
    moment_z_n_m: np.ndarray
    weight_n: float
    what: str = "run"

    def cop_x_m(self) -> np.ndarray:
        """(n,) predicted CoP on y = 0 [m] (NaN where F_y < :data:`COP_MIN_FY_OVER_WEIGHT` m g)."""
        return _cop(self.moment_z_n_m, self.force_n[:, 1], self.weight_n)


@dataclass(frozen=True)
class ForcePlateComparison:
    """Measured and predicted loads on the run's samples over the compared span.

    t_s: (n,) run times [s]; measured_force_n, predicted_force_n: (n, 2) [N];
    measured_cop_x_m, predicted_cop_x_m: (n,) [m] (NaN where F_y is small; measured None
    without CoP or moment in the record); weight_n [N]; info: the JSON ``force_plate`` object.
    """

    t_s: np.ndarray
    measured_force_n: np.ndarray
    predicted_force_n: np.ndarray
    measured_cop_x_m: np.ndarray | None
    predicted_cop_x_m: np.ndarray
    weight_n: float
    info: dict


def _cop(moment, fy, weight_n):
    out = np.full(np.shape(fy), np.nan)
    ok = fy >= COP_MIN_FY_OVER_WEIGHT * weight_n
    out[ok] = moment[ok] / fy[ok]
    return out


def _uniform(t0: float, t1: float, dt: float) -> np.ndarray:
    return t0 + dt * np.arange(int(math.floor((t1 - t0) / dt + 1e-9)) + 1)


def estimate_time_offset(record: ForcePlateRecord, predicted: PredictedLoads) -> tuple[float, float]:
    """(offset [s], peak Pearson correlation of F_y) placing ``record`` on the run's clock
    (measured(t) = record(t - offset)); method in the module docstring."""
    t = predicted.t_s
    dt = float(np.median(np.diff(t)))
    tu = _uniform(float(t[0]), float(t[-1]), dt)
    p = np.interp(tu, t, predicted.force_n[:, 1])
    p = p - p.mean()
    pn = float(np.linalg.norm(p))
    if pn <= 1e-12 * predicted.weight_n * math.sqrt(p.size):
        raise InputError("the predicted F_y is constant over the compared span, so no time offset "
                         "can be estimated; give --force-plate-offset", source=record.source,
                         field="--force-plate-offset")
    tg = _uniform(float(record.t[0]), float(record.t[-1]), dt)
    n, big_n = p.size, tg.size
    if big_n < n:
        raise InputError(f"the record spans {record.t[-1] - record.t[0]:.6g} s, less than the "
                         f"{predicted.what} ({t[-1] - t[0]:.6g} s): no offset can make it cover "
                         "the run; give a longer record", source=record.source, field="time_s")
    work_bound(float(n) * (big_n - n + 1), MAX_CORRELATION_WORK, "correlation multiply-adds",
               "--force-plate", "give --force-plate-offset or a record trimmed to the take-off")
    m = np.interp(tg, record.t, record.force_n[:, 1])
    m = m - m.mean()
    num = np.correlate(m, p, mode="valid")  # num[L] = sum_k m[L + k] p[k]
    c1 = np.concatenate([[0.0], np.cumsum(m)])
    c2 = np.concatenate([[0.0], np.cumsum(m * m)])
    s1 = c1[n:] - c1[:-n]
    var = np.maximum((c2[n:] - c2[:-n]) - s1 * s1 / n, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(var > 0, num / (pn * np.sqrt(var)), -np.inf)
    lag = int(np.argmax(r))
    if not np.isfinite(r[lag]):
        raise InputError("the record's F_y is constant: no time offset can be estimated; give "
                         "--force-plate-offset", source=record.source, field="fy_n")
    delta = 0.0
    if 0 < lag < r.size - 1 and np.isfinite(r[lag - 1]) and np.isfinite(r[lag + 1]):
        curv = r[lag - 1] - 2 * r[lag] + r[lag + 1]
        if curv < 0:
            delta = float(np.clip(0.5 * (r[lag - 1] - r[lag + 1]) / curv, -0.5, 0.5))
    return float(tu[0] - (tg[0] + (lag + delta) * dt)), float(r[lag])


def compare_force_plate(record: ForcePlateRecord, predicted: PredictedLoads, *,
                        offset_s: float | None = None) -> ForcePlateComparison:
    """Align ``record`` with ``predicted`` (``offset_s`` [s] given, or estimated) and compare
    them on the predicted samples (quantities in the module docstring)."""
    estimated = offset_s is None
    corr = None
    if estimated:
        offset_s, corr = estimate_time_offset(record, predicted)
    elif not math.isfinite(offset_s):
        raise InputError("must be a finite time [s]", field="--force-plate-offset", value=offset_s)
    t = predicted.t_s
    tr = t - offset_s
    slack = 1e-9 + (0.5 * float(np.median(np.diff(t))) if estimated else 0.0)
    if tr[0] < record.t[0] - slack or tr[-1] > record.t[-1] + slack:
        raise InputError(f"the record ({record.t[0]:.6g} to {record.t[-1]:.6g} s) does not cover the "
                         f"{predicted.what} ({t[0]:.6g} to {t[-1]:.6g} s) at a time offset of "
                         f"{offset_s:.6g} s (it needs {tr[0]:.6g} to {tr[-1]:.6g} s of the "
                         "record); give a longer record or another --force-plate-offset",
                         source=record.source, field="time_s")
    w = predicted.weight_n
    meas = np.c_[np.interp(tr, record.t, record.force_n[:, 0]),
                 np.interp(tr, record.t, record.force_n[:, 1])]
    pred = predicted.force_n
    _check_sign(record, meas, pred)
    err = meas - pred

    def r2(j):
        ss = float(np.sum((meas[:, j] - meas[:, j].mean()) ** 2))
        return 1.0 - float(np.sum(err[:, j] ** 2)) / ss if ss > 0 else float("nan")

    meas_moment = (np.interp(tr, record.t, record.moment_z_n_m)
                   if record.moment_z_n_m is not None else None)
    if record.cop_x_m is not None:
        meas_cop = np.interp(tr, record.t, record.cop_x_m)
        meas_cop[meas[:, 1] < COP_MIN_FY_OVER_WEIGHT * w] = np.nan
    elif meas_moment is not None:
        meas_cop = _cop(meas_moment, meas[:, 1], w)
    else:
        meas_cop = None
    pred_cop = predicted.cop_x_m()
    cop_rms, n_cop = None, 0
    if meas_cop is not None:
        both = np.isfinite(meas_cop) & np.isfinite(pred_cop)
        n_cop = int(both.sum())
        if n_cop:
            cop_rms = float(np.sqrt(np.mean((meas_cop[both] - pred_cop[both]) ** 2)))
    info = {
        "source": str(record.source) if record.source is not None else None,
        "format": record.format,
        "sign_convention": SIGN_CONVENTION,
        "cop_frame": COP_FRAME,
        "time_offset_s": float(offset_s),
        "time_offset_estimated": estimated,
        "time_offset_definition": "measured value at run time t = the record's at t - time_offset_s",
        "fy_correlation_at_offset": corr,
        "compared": predicted.what,
        "compared_span_s": [float(t[0]), float(t[-1])],
        "n_samples": int(t.size),
        "resampling": "linear interpolation of the record at the run's sample times",
        "rms_error_fx_over_weight": float(np.sqrt(np.mean(err[:, 0] ** 2))) / w,
        "rms_error_fy_over_weight": float(np.sqrt(np.mean(err[:, 1] ** 2))) / w,
        "peak_fy_measured_over_weight": float(np.max(meas[:, 1])) / w,
        "peak_fy_predicted_over_weight": float(np.max(pred[:, 1])) / w,
        "r2_fy": r2(1),
        "r2_fx": r2(0),
        "rms_error_cop_x_m": cop_rms,
        "cop_compared_samples": n_cop,
        "cop_compared_where": f"measured and predicted F_y >= {COP_MIN_FY_OVER_WEIGHT:g} m g",
        "rms_error_mz_n_m": (float(np.sqrt(np.mean((meas_moment - predicted.moment_z_n_m) ** 2)))
                             if meas_moment is not None else None),
    }
    info["warnings"] = _warnings(meas, pred, info)
    return ForcePlateComparison(t_s=t, measured_force_n=meas, predicted_force_n=pred,
                                measured_cop_x_m=meas_cop, predicted_cop_x_m=pred_cop,
                                weight_n=w, info=info)


MIN_OFFSET_CORRELATION = 0.8
"""Below this peak correlation of F_y an estimated time offset is flagged as unreliable."""
PEAK_RATIO_RANGE = (0.2, 5.0)
"""Measured over predicted peak F_y outside this range is flagged (units?)."""


def _dominant_fy(force: np.ndarray) -> bool:
    fx, fy = np.median(np.abs(force), axis=0)
    return bool(fy >= fx)


def _check_sign(record: ForcePlateRecord, meas: np.ndarray, pred: np.ndarray) -> None:
    """A record of the force on the plate (the bird's weight pressing down) instead of on
    the bird: over the compared span its F_y is mostly negative where the bird's is
    positive (and F_y, not F_x, dominates it: else the columns may be swapped)."""
    measured, predicted = float(np.median(meas[:, 1])), float(np.median(pred[:, 1]))
    if measured < 0.0 < predicted and _dominant_fy(meas):
        raise InputError(f"F_y is negative over most of the compared span (median {measured:.4g} "
                         f"N, the predicted median {predicted:.4g} N): a record of the force on "
                         "the plate? the comparison takes the force on the bird (+y up): negate "
                         "the force columns (and any moment)", source=record.source, field="fy_n")


def _warnings(meas: np.ndarray, pred: np.ndarray, info: dict) -> list[str]:
    """What makes a comparison doubtful without making the record wrong: a weak correlation
    under an estimated offset, a peak far from the predicted one, F_x dominating where the
    prediction's F_y does (over the compared span)."""
    out = []
    corr = info["fy_correlation_at_offset"]
    if corr is not None and corr < MIN_OFFSET_CORRELATION:
        out.append(f"the estimated time offset rests on a weak F_y correlation (r = {corr:.2f}): "
                   "check that the record covers the take-off, or give --force-plate-offset")
    ratio = info["peak_fy_measured_over_weight"] / info["peak_fy_predicted_over_weight"]
    lo, hi = PEAK_RATIO_RANGE
    if not lo <= ratio <= hi:
        out.append(f"the measured peak F_y is {ratio:.3g} times the predicted one: check the "
                   "record's units (newtons expected) and that it is this bird's")
    if _dominant_fy(pred) and not _dominant_fy(meas):
        out.append("|F_x| exceeds |F_y| over most of the compared span: are the x and y force columns "
                   "swapped?")
    return out


def perch_loads(reactions, valid_t_over_T: float) -> PredictedLoads:
    """The perch run's reaction over its valid region t/T <= ``valid_t_over_T``
    (``reactions``: :class:`avianid.dynamics.inverse.Reactions`)."""
    keep = reactions.t_over_T <= valid_t_over_T + 1e-12
    f = reactions.force_world[keep]
    cx, cy = (float(v) for v in reactions.contact_point_world)
    # moment about the origin of the force at the contact plus the grip couple
    moment = reactions.moment_contact[keep] + cx * f[:, 1] - cy * f[:, 0]
    return PredictedLoads(reactions.t[keep], f, moment, reactions.weight_n,
                          what=f"perch run's valid region (t/T <= {valid_t_over_T:g})")


def ground_loads(simulation) -> PredictedLoads:
    """The ground run's net ground force over its whole span
    (``simulation``: :class:`avianid.simulate.result.SimulationResult`)."""
    return PredictedLoads(simulation.t, simulation.grf, simulation.grf_moment_origin,
                          simulation.total_mass_kg * G, what="ground run")


def check_force_plate_options(interpolation: str | None, force_plate, offset_s: float | None) -> None:
    """The job options' checks for ``interpolation``, ``force_plate`` and
    ``force_plate_offset_s`` (perch and ground alike)."""
    from ..errors import UnknownNameError
    from ..kinematics.splines import INTERPOLATIONS

    if interpolation is not None and interpolation not in INTERPOLATIONS:
        raise UnknownNameError("interpolation", str(interpolation), INTERPOLATIONS)
    if offset_s is not None:
        if force_plate is None:
            raise InputError("a time offset needs a force-plate record: add --force-plate FILE",
                             field="--force-plate-offset", value=offset_s)
        if not math.isfinite(offset_s):
            raise InputError("must be a finite time [s]", field="--force-plate-offset",
                             value=offset_s)


def force_plate_comparison(path: str | Path, predicted: PredictedLoads,
                           offset_s: float | None = None) -> ForcePlateComparison:
    """Read the record at ``path`` and compare it with ``predicted`` (the jobs' hook)."""
    return compare_force_plate(read_force_plate(path), predicted, offset_s=offset_s)


__all__ = ["COP_MIN_FY_OVER_WEIGHT", "ForcePlateComparison", "PredictedLoads",
           "check_force_plate_options", "compare_force_plate", "estimate_time_offset", "force_plate_comparison",
           "ground_loads", "perch_loads"]
