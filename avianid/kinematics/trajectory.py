"""Joint kinematics in time: sampled :class:`Trajectory` and time-continuous :class:`JointMotion`.

Everything here works in SI units (s, rad, m) on numpy arrays; files are read and written by
:mod:`avianid.kinematics.csv_file`, :mod:`avianid.kinematics.mot` and
:mod:`avianid.kinematics.landmark_files`.

* :class:`Trajectory` - samples ``t, q, v, a`` of named joints (the result every dynamics
  layer consumes).
* :class:`JointMotion` - time-continuous joint kinematics: an interpolating cubic spline
  through sparse knots (the paper's method), a smoothing spline for dense noisy samples, or
  analytic functions (the wing model), stacked into one motion.  The spline arithmetic lives
  in :mod:`avianid.kinematics.splines`.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import finite
from ..errors import InputError, UnknownNameError
from ._validate import _check_names, _check_time, _check_units, _frozen_array
from .splines import (
    MIN_QUINTIC_KNOTS,
    MIN_SMOOTHING_SAMPLES,
    MIN_SPLINE_KNOTS,
    TIME_TOLERANCE_S,
    _bspline_to_block,
    _check_knots,
    _FunctionBlock,
    _interpolating_quintic,
    _not_a_knot_block,
    _PolyBlock,
    _smoothing_quintic,
)

__all__ = [
    "JointMotion",
    "Trajectory",
]


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint kinematics.

    Attributes:
        t: (n,) sample times [s], strictly increasing.
        q: (n, n_joints) joint coordinates [``units``; rad for every joint angle].
        v: (n, n_joints) their time derivatives [unit/s].
        a: (n, n_joints) second derivatives [unit/s^2].
        joint_names: (n_joints,) names, in column order.
        units: (n_joints,) unit of each q column, "rad" or "m"; empty means all "rad".
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    joint_names: tuple[str, ...]
    units: tuple[str, ...] = ()

    def __post_init__(self):
        t = _frozen_array(self.t, "t", 1)
        if t.size == 0:
            raise InputError("needs at least one sample", field="t")
        _check_time(t)
        names = _check_names(self.joint_names)
        arrays = {}
        for key in ("q", "v", "a"):
            arr = _frozen_array(getattr(self, key), key, 2)
            if arr.shape != (t.size, len(names)):
                raise InputError(f"shape {arr.shape} != (len(t), len(joint_names)) = "
                                 f"{(t.size, len(names))}", field=key)
            arrays[key] = arr
        units = _check_units(self.units or None, len(names))
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "units", units)
        for key, arr in arrays.items():
            object.__setattr__(self, key, arr)

    @property
    def n_samples(self) -> int:
        return self.t.size

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def index(self, name: str) -> int:
        """Column of joint ``name``."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise UnknownNameError("joint", name, self.joint_names) from None

    def joint(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, v, a) columns of one joint, each (n,)."""
        j = self.index(name)
        return self.q[:, j], self.v[:, j], self.a[:, j]

    def select(self, names: Sequence[str]) -> Trajectory:
        """A trajectory with only ``names``, in that order."""
        cols = [self.index(n) for n in names]
        return Trajectory(self.t, self.q[:, cols], self.v[:, cols], self.a[:, cols],
                          tuple(names), tuple(self.units[c] for c in cols))

    def merge(self, other: Trajectory) -> Trajectory:
        """Columns of ``self`` then ``other``; both must have identical sample times."""
        if self.t.shape != other.t.shape or not np.array_equal(self.t, other.t):
            raise InputError("cannot merge trajectories sampled at different times; sample "
                             "both motions on the same grid", field="t")
        clash = set(self.joint_names) & set(other.joint_names)
        if clash:
            raise InputError(f"both trajectories contain {sorted(clash)}", field="joint_names")
        return Trajectory(self.t, np.hstack([self.q, other.q]), np.hstack([self.v, other.v]),
                          np.hstack([self.a, other.a]), self.joint_names + other.joint_names,
                          self.units + other.units)


class JointMotion:
    """Time-continuous kinematics of named joints on [t_start, t_end].

    Build one with :meth:`cubic_spline` (sparse digitised knots, the paper's method),
    :meth:`smoothing` (dense, noisy samples), :meth:`analytic` (closed-form functions, e.g.
    the wing model) and combine motions with :meth:`stack`; the constructor itself is
    internal.

    ``evaluate(t)`` raises :class:`InputError` for times outside [t_start, t_end] (more than
    :data:`TIME_TOLERANCE_S`): extrapolating a spline would invent data.  A motion made with
    ``hold_ends=True`` (or :meth:`with_hold_ends`) instead holds the first/last pose with
    zero velocity and acceleration outside its range; note that this makes v and a jump
    there unless the motion ends at rest.
    """

    def __init__(self, blocks: Sequence[_PolyBlock | _FunctionBlock],
                 joint_names: Sequence[str], units: Sequence[str] | None = None, *,
                 hold_ends: bool = False):
        names = _check_names(joint_names)
        if sum(b.n_joints for b in blocks) != len(names):
            raise InputError("blocks and joint_names disagree in number", field="joint_names")
        self._blocks = tuple(blocks)
        self.joint_names: tuple[str, ...] = names
        self.units: tuple[str, ...] = _check_units(units, len(names))
        self.t_start = max(b.t_start for b in self._blocks)
        self.t_end = min(b.t_end for b in self._blocks)
        if not self.t_start < self.t_end:
            raise InputError(f"the motions' time ranges do not overlap (latest start "
                             f"{self.t_start} s, earliest end {self.t_end} s)", field="t")
        self.hold_ends = bool(hold_ends)
        splits = np.cumsum([b.n_joints for b in self._blocks])[:-1]
        self._slices = [slice(a, b) for a, b in
                        zip(np.r_[0, splits], np.r_[splits, len(names)], strict=True)]

    def __repr__(self) -> str:
        return (f"JointMotion({len(self.joint_names)} joints, t = [{self.t_start:g}, "
                f"{self.t_end:g}] s, hold_ends={self.hold_ends})")

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def content_key(self) -> bytes | None:
        """A digest of everything :meth:`evaluate` computes from (names, units, span, end
        holding and every piecewise polynomial's breakpoints and coefficients, bit for bit),
        for caches of work done on a motion; None when a part is an analytic function,
        whose values a digest cannot see."""
        h = hashlib.blake2b(digest_size=20)
        h.update(repr((self.joint_names, self.units, self.t_start, self.t_end, self.hold_ends,
                       [s.indices(self.n_joints) for s in self._slices])).encode())
        for block in self._blocks:
            if type(block) is not _PolyBlock:  # a subclass may evaluate otherwise
                return None
            h.update(repr((block.k, block.n_joints, block.x.shape, block.g.shape)).encode())
            h.update(np.ascontiguousarray(block.x).tobytes())
            h.update(np.ascontiguousarray(block.g).tobytes())
        return h.digest()

    # -- constructors --------------------------------------------------------------------

    @classmethod
    def cubic_spline(cls, t_knots: np.ndarray, q_knots: np.ndarray,
                     joint_names: Sequence[str], *, bc_type="not-a-knot",
                     units: Sequence[str] | None = None, source: str | None = None,
                     hold_ends: bool = False) -> JointMotion:
        """Interpolating cubic spline through knots (the paper's method, section 3).

        ``t_knots``: (n,) [s], strictly increasing, n >= :data:`MIN_SPLINE_KNOTS`;
        ``q_knots``: (n, n_joints).  The spline passes through every knot; q is C2, the
        acceleration is continuous and piecewise linear.

        ``bc_type`` (scipy ``CubicSpline``): the default ``"not-a-knot"`` (also MATLAB's
        ``spline``, the paper's likely tool) makes the third derivative continuous across
        the second and second-to-last knots and imposes nothing on the end velocity or
        acceleration.  ``"natural"`` would force zero acceleration at both ends, which is
        wrong at the crouch, where the leg accelerates hardest; ``"clamped"`` forces zero
        velocity, right only for a bird starting and ending at rest.
        """
        t, q, names = _check_knots(t_knots, q_knots, joint_names, source, MIN_SPLINE_KNOTS,
                                   "a cubic spline")
        if isinstance(bc_type, str) and bc_type == "not-a-knot":  # the files' case: no scipy
            return cls([_not_a_knot_block(t, q)], names, units, hold_ends=hold_ends)
        import scipy.interpolate as si

        try:
            spline = si.CubicSpline(t, q, axis=0, bc_type=bc_type)
        except ValueError as err:
            raise InputError(f"bad spline boundary condition: {err}", source=source,
                             field="bc_type", value=bc_type) from err
        block = _PolyBlock(spline.x, np.transpose(spline.c, (1, 0, 2)))
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def quintic_spline(cls, t_knots: np.ndarray, q_knots: np.ndarray,
                       joint_names: Sequence[str], *, units: Sequence[str] | None = None,
                       source: str | None = None, hold_ends: bool = False) -> JointMotion:
        """Interpolating quintic spline through knots (not-a-knot ends, scipy's
        ``make_interp_spline(k=5)``).

        ``t_knots``: (n,) [s], strictly increasing, n >= 6; ``q_knots``: (n, n_joints).  The
        spline passes through every knot; q is C4, the acceleration C2.  On densely and
        exactly sampled smooth motion (e.g. 1 kHz analytic angles) its accelerations are
        orders of magnitude more accurate than the cubic's (error ~h^4 against ~h^2); on
        sparse digitised knots it may overshoot more than the cubic between them.
        """
        t, q, names = _check_knots(t_knots, q_knots, joint_names, source, MIN_QUINTIC_KNOTS,
                                   "a quintic spline")
        block = _bspline_to_block(_interpolating_quintic(t, q), t, 0.0, 1.0)
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def smoothing(cls, t: np.ndarray, q: np.ndarray, joint_names: Sequence[str], *,
                  cutoff_hz: float | None = None, smoothing: float | None = None,
                  units: Sequence[str] | None = None, source: str | None = None,
                  hold_ends: bool = False) -> JointMotion:
        """Smoothing spline for dense, noisy samples (e.g. 500 Hz video).

        Fits, per joint, the quintic spline f minimising
        ``sum_i (q_i - f(t_i))^2 + lam * integral f'''(t)^2 dt`` (Woltring's GCVSPL with
        m = 3, the usual choice in biomechanics when accelerations are needed).  Penalising
        the third rather than the second derivative leaves the acceleration free at the ends,
        where a cubic smoothing spline would pull it to zero.

        Near the ends a smoother has only one-sided data: errors in v and a concentrate
        within about half a cut-off period (0.5 / f_c) of each end (on a sum of sines the end
        acceleration error was 2-4 times smaller than a cubic smoothing spline's, but tens of
        percent), so record a margin before and after the event of interest.

        Give exactly one of:

        * ``cutoff_hz`` f_c: sets ``lam = 1 / (dt (2 pi f_c)^6)`` with dt the mean sample
          interval.  Away from the ends and for uniform sampling the smoother then acts as
          the zero-phase low-pass filter ``H(f) = 1 / (1 + (f / f_c)^6)``: gain 1/2 (-6 dB)
          at f_c, a 6th-order roll-off above.  Must be below the Nyquist frequency.
        * ``smoothing``: lam itself [s^5].
        """
        t, q, names = _check_knots(t, q, joint_names, source, MIN_SMOOTHING_SAMPLES,
                                   "a smoothing spline")
        if (cutoff_hz is None) == (smoothing is None):
            raise InputError("give exactly one of cutoff_hz or smoothing", source=source,
                             field="cutoff_hz")
        dt = (t[-1] - t[0]) / (t.size - 1)
        if cutoff_hz is not None:
            nyquist = 0.5 / dt
            cutoff_hz = finite(cutoff_hz, "cutoff_hz")
            if not 0 < cutoff_hz < nyquist:
                raise InputError(f"must be in (0, {nyquist:.4g}) Hz (the Nyquist frequency of "
                                 f"samples {dt:.4g} s apart)", source=source,
                                 field="cutoff_hz", value=cutoff_hz)
            lam_tau = (2 * math.pi * cutoff_hz * dt) ** -6
        else:
            smoothing = finite(smoothing, "smoothing")
            if not smoothing > 0:
                raise InputError("must be a positive number [s^5]", source=source,
                                 field="smoothing", value=smoothing)
            lam_tau = smoothing / dt**5
        # Work in tau = (t - t0) / dt so the system is well scaled whatever the sample rate;
        # integral f'''(t)^2 dt = dt^-5 integral f_tau'''^2 dtau.
        tau = (t - t[0]) / dt
        spline = _smoothing_quintic(tau, q, lam_tau)
        block = _bspline_to_block(spline, t, t[0], dt)
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def analytic(cls, func: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]],
                 joint_names: Sequence[str], t_start: float, t_end: float, *,
                 units: Sequence[str] | None = None, hold_ends: bool = False) -> JointMotion:
        """Motion from closed-form functions: ``func(t)`` with t (n,) returns (q, v, a), each
        (n, n_joints), v and a being the exact derivatives of q."""
        names = _check_names(joint_names)
        if not (math.isfinite(t_start) and math.isfinite(t_end) and t_start < t_end):
            raise InputError(f"need finite t_start < t_end, got [{t_start}, {t_end}]",
                             field="t_end", value=t_end)
        block = _FunctionBlock(func, len(names), float(t_start), float(t_end))
        return cls([block], names, units, hold_ends=hold_ends)

    @classmethod
    def stack(cls, motions: Sequence[JointMotion]) -> JointMotion:
        """One motion with the joints of all ``motions`` (in order) on the intersection of
        their time ranges.  It holds its ends only if every part does; each part then holds
        its own end pose outside its own range."""
        motions = list(motions)
        if not motions:
            raise InputError("stack needs at least one motion", field="motions")
        blocks, names, units = [], [], []
        for m in motions:
            blocks.extend(m._blocks)
            names.extend(m.joint_names)
            units.extend(m.units)
        return cls(blocks, names, units, hold_ends=all(m.hold_ends for m in motions))

    def with_hold_ends(self, hold_ends: bool = True) -> JointMotion:
        """The same motion, holding (or not) its end poses outside [t_start, t_end]."""
        return JointMotion(self._blocks, self.joint_names, self.units, hold_ends=hold_ends)

    # -- evaluation ----------------------------------------------------------------------

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a at times ``t`` [s]: each (len(t), n_joints) (a scalar t counts as
        length 1) in [unit, unit/s, unit/s^2]."""
        if isinstance(t, (float, int)):  # the per-step call of an integrator: keep it lean
            lo = hi = float(t)
            t = np.array([lo])
        else:
            try:
                t = np.asarray(t, dtype=float)
            except (TypeError, ValueError) as err:
                raise InputError(f"must be times [s], got {err}", field="t") from None
            if t.ndim == 0:
                t = t.reshape(1)
            elif t.ndim != 1:
                raise InputError(f"t must be a scalar or 1-D, got shape {t.shape}", field="t")
            if t.size == 0:
                z = np.empty((0, self.n_joints))
                return z, z.copy(), z.copy()
            lo, hi = float(t.min()), float(t.max())
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError("t contains NaN or inf", field="t")
        if not self.hold_ends and (lo < self.t_start - TIME_TOLERANCE_S
                                   or hi > self.t_end + TIME_TOLERANCE_S):
            raise InputError(
                f"t spans [{lo:.6g}, {hi:.6g}] s but the motion is defined on "
                f"[{self.t_start:.6g}, {self.t_end:.6g}] s; extrapolation would invent data. "
                "Use motion.with_hold_ends() to hold the end poses", field="t",
                value=float(lo if lo < self.t_start else hi))
        if len(self._blocks) == 1:
            return self._blocks[0].evaluate(t)
        out = [np.empty((t.size, self.n_joints)) for _ in range(3)]
        for block, cols in zip(self._blocks, self._slices, strict=True):
            for dst, src in zip(out, block.evaluate(t), strict=True):
                dst[:, cols] = src
        return out[0], out[1], out[2]

    def sample(self, t: np.ndarray) -> Trajectory:
        """A :class:`Trajectory` on the time grid ``t`` (1-D, strictly increasing)."""
        q, v, a = self.evaluate(t)
        t = np.asarray(t, dtype=float)
        return Trajectory(t, q, v, a, self.joint_names, self.units)
