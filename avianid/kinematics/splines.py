"""Interpolation and smoothing: the piecewise polynomials behind :class:`JointMotion`.

An interpolating cubic spline through sparse knots (the paper's method) and a quintic
smoothing spline for dense noisy samples (Woltring's GCVSPL with m = 3: it minimises
the squared residuals plus lam times the integral of the squared third
derivative), both held as :class:`_PolyBlock`
(q, v and a from one Horner loop), and closed-form functions as :class:`_FunctionBlock`.
"""

from __future__ import annotations

import bisect
import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ._validate import _check_finite, _check_names, _check_time, check_time_unit

if TYPE_CHECKING:  # scipy loads only where a spline is smoothed (~0.5 s to import)
    import scipy.interpolate as si
    import scipy.sparse as sp

__all__ = [
    "INTERPOLATIONS",
    "MIN_QUINTIC_KNOTS",
    "MIN_SMOOTHING_SAMPLES",
    "MIN_SPLINE_KNOTS",
    "TIME_TOLERANCE_S",
]


MIN_SPLINE_KNOTS = 4
"""A cubic needs four points to be determined; fewer knots give no acceleration information."""

MIN_QUINTIC_KNOTS = 6
"""An interpolating quintic needs six points."""

INTERPOLATIONS = ("cubic", "quintic")
"""Interpolating splines through knots: the paper's not-a-knot cubic, or a not-a-knot quintic
(:func:`_interpolating_quintic`)."""

MIN_SMOOTHING_SAMPLES = 8

TIME_TOLERANCE_S = 1e-9
"""Times this close outside [t_start, t_end] count as inside (grid rounding)."""


class _PolyBlock:
    """Piecewise polynomial of degree k for several joints, evaluated with q, v, a at once.

    ``x``: (m + 1,) breakpoints; ``c``: (m, k + 1, n_joints) coefficients of
    (t - x[i])**(k - j) on interval i (highest power first, as scipy's PPoly).
    """

    def __init__(self, x: np.ndarray, c: np.ndarray):
        m, kp1, nj = c.shape
        k = kp1 - 1
        # q, v and a coefficients in one array so a single gather and one Horner loop give
        # all three (Python-call overhead dominates on these small arrays).
        g = np.zeros((m, 3, kp1, nj))
        g[:, 0] = c
        powers = np.arange(k, 0, -1, dtype=float)  # k, k-1, ..., 1
        g[:, 1, 1:] = c[:, :-1] * powers[:, None]
        if k >= 2:
            g[:, 2, 2:] = c[:, :-2] * (powers[:-1] * (powers[:-1] - 1))[:, None]
        self.x = np.ascontiguousarray(x, dtype=float)
        self._x_list = self.x.tolist()  # bisect on a list beats numpy for one time
        self.g = g
        self.k = k
        self.n_joints = nj
        self.t_start = float(x[0])
        self.t_end = float(x[-1])

    def _evaluate_one(self, t: float):
        tc = min(max(t, self.t_start), self.t_end)
        i = min(max(bisect.bisect_right(self._x_list, tc) - 1, 0), len(self._x_list) - 2)
        dt = tc - self._x_list[i]
        gi = self.g[i]
        r = gi[:, 0].copy()  # r is written to below; never alias the coefficients
        for j in range(1, self.k + 1):
            r = r * dt + gi[:, j]
        if t < self.t_start - TIME_TOLERANCE_S or t > self.t_end + TIME_TOLERANCE_S:
            r[1:] = 0.0
        return r[0:1], r[1:2], r[2:3]

    def evaluate(self, t: np.ndarray):
        if t.size == 1:
            return self._evaluate_one(float(t[0]))
        tc = np.clip(t, self.t_start, self.t_end)
        idx = np.searchsorted(self.x, tc, side="right") - 1
        np.clip(idx, 0, self.x.size - 2, out=idx)
        dt = (tc - self.x[idx])[:, None, None]
        gi = self.g[idx]
        r = gi[:, :, 0]
        for j in range(1, self.k + 1):
            r = r * dt + gi[:, :, j]
        q, v, a = r[:, 0], r[:, 1], r[:, 2]
        outside = (t < self.t_start - TIME_TOLERANCE_S) | (t > self.t_end + TIME_TOLERANCE_S)
        if outside.any():  # holding an end pose: the pose stays, the motion stops
            v[outside] = 0.0
            a[outside] = 0.0
        return q, v, a


class _FunctionBlock:
    """Analytic q(t), v(t), a(t) for several joints on [t_start, t_end]."""

    def __init__(self, func, n_joints: int, t_start: float, t_end: float):
        self.func = func
        self.n_joints = n_joints
        self.t_start = t_start
        self.t_end = t_end

    def evaluate(self, t: np.ndarray):
        lo, hi = self.t_start - TIME_TOLERANCE_S, self.t_end + TIME_TOLERANCE_S
        outside = (t < lo) | (t > hi)
        held = outside.any()
        tc = np.clip(t, self.t_start, self.t_end) if held or t.min() < self.t_start \
            or t.max() > self.t_end else t
        shape = (t.size, self.n_joints)
        q, v, a = (np.asarray(x, dtype=float).reshape(shape) for x in self.func(tc))
        if held:
            v, a = v.copy(), a.copy()  # func's arrays are its own
            v[outside] = 0.0
            a[outside] = 0.0
        return q, v, a


def _check_knots(t, q, joint_names, source, min_n, what):
    """Validate (t, q, names) where the data enter; errors name column and row."""
    names = _check_names(joint_names)
    t = _numbers(t, "t", source)
    q = _numbers(q, "q", source)
    if t.ndim != 1:
        raise InputError(f"time must be 1-D, got shape {t.shape}", source=source, field="t")
    if q.ndim == 1 and len(names) == 1:
        q = q[:, None]
    if q.ndim != 2 or q.shape != (t.size, len(names)):
        raise InputError(f"q has shape {q.shape}, expected (len(t), len(joint_names)) = "
                         f"{(t.size, len(names))}", source=source, field="q")
    if t.size < min_n:
        raise InputError(f"{what} needs at least {min_n} samples, got {t.size}",
                         source=source, field="t")
    _check_finite(((t[:, None], ("t",)), (q, names)), "value is not finite (NaN/inf); "
                  "nothing is dropped, so fix or remove the row", source)
    _check_time(t, source)
    check_time_unit(t, source, "t")
    return t, q, names


def _numbers(x, field: str, source) -> np.ndarray:
    """``x`` as a float array, or an InputError naming ``field`` (strings, objects)."""
    try:
        return np.asarray(x, dtype=float)
    except (TypeError, ValueError) as err:
        raise InputError(f"must be numbers, got {type(x).__name__} ({err})", source=source,
                         field=field) from None


def _bspline_derivative_matrix(knots: np.ndarray, k: int) -> sp.csr_matrix:
    """Maps coefficients of a degree-k spline on ``knots`` to those of its derivative (degree
    k - 1 on ``knots[1:-1]``): c'_i = k (c_{i+1} - c_i) / (t_{i+k+1} - t_{i+1})."""
    nb = knots.size - k - 1
    i = np.arange(nb - 1)
    scale = k / (knots[i + k + 1] - knots[i + 1])
    import scipy.sparse as sp

    return sp.diags([-scale, scale], [0, 1], shape=(nb - 1, nb), format="csr")


def _smoothing_quintic(tau: np.ndarray, y: np.ndarray, lam: float) -> si.BSpline:
    """Quintic spline minimising sum (y - f)^2 + lam * integral (f''')^2 dtau.

    ``tau``: (n,) strictly increasing abscissae, ``y``: (n, nj).  Knots at every sample
    (the minimiser over all functions is such a spline); banded Cholesky solve.
    """
    import scipy.interpolate as si
    import scipy.linalg as sl
    import scipy.sparse as sp

    k = 5
    knots = np.concatenate([np.full(k + 1, tau[0]), tau[1:-1], np.full(k + 1, tau[-1])])
    b = si.BSpline.design_matrix(tau, knots, k).tocsr()
    d3 = (_bspline_derivative_matrix(knots[2:-2], k - 2)
          @ _bspline_derivative_matrix(knots[1:-1], k - 1)
          @ _bspline_derivative_matrix(knots, k))
    # Gram matrix of the quadratic B-splines that carry f''': 3-point Gauss-Legendre is exact
    # for their degree-4 products.
    nodes, weights = np.polynomial.legendre.leggauss(3)
    h = np.diff(tau)
    xq = (0.5 * (tau[:-1] + tau[1:])[:, None] + 0.5 * h[:, None] * nodes).ravel()
    wq = (0.5 * h[:, None] * weights).ravel()
    bq = si.BSpline.design_matrix(xq, knots[3:-3], k - 3).tocsr()
    gram = (bq.T @ sp.diags(wq) @ bq)
    a = (b.T @ b + lam * (d3.T @ gram @ d3)).tocsr()
    bandwidth = k
    ab = np.zeros((bandwidth + 1, a.shape[0]))
    for d in range(bandwidth + 1):
        ab[bandwidth - d, d:] = a.diagonal(d)
    try:
        coef = sl.solveh_banded(ab, b.T @ y)
    except np.linalg.LinAlgError:
        raise InputError(f"smoothing {tau.size} samples is numerically singular: the cut-off "
                         "is too far below the sampling rate; use a higher --cutoff-hz or "
                         "resample the file to fewer samples", field="--cutoff-hz",
                         value=lam) from None
    return si.BSpline(knots, coef, k)


def _interpolating_quintic(t: np.ndarray, q: np.ndarray) -> si.BSpline:
    """The quintic spline through every sample (``t`` (n,), ``q`` (n, nj)), n >= 6.

    scipy's ``make_interp_spline(k=5)`` with its default boundary conditions: "not-a-knot"
    for odd degree, i.e. the knots at the second and third samples from each end are
    removed, so the first three (and last three) intervals share one polynomial and
    nothing is imposed on the end derivatives.  q is C4, the acceleration C2.
    """
    import scipy.interpolate as si

    return si.make_interp_spline(t, q, k=5, axis=0)


def _solve_tridiagonal(dl, d, du, b: np.ndarray) -> np.ndarray:
    """Solve the tridiagonal system (sub-, main and super-diagonal ``dl``, ``d``, ``du``)
    for the right-hand sides ``b`` (n, nrhs): Gaussian elimination with partial pivoting,
    operation for operation as LAPACK's ``dgtsv`` (what scipy's ``CubicSpline`` calls), so
    the result is the same to the last bit."""
    dl, d, du = [float(x) for x in dl], [float(x) for x in d], [float(x) for x in du]
    b = np.array(b, dtype=float)
    n = len(d)
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):  # no row interchange
            if d[i] == 0.0:
                raise np.linalg.LinAlgError("singular tridiagonal system")
            fact = dl[i] / d[i]
            d[i + 1] = d[i + 1] - fact * du[i]
            b[i + 1] = b[i + 1] - fact * b[i]
            if i < n - 2:
                dl[i] = 0.0
        else:  # interchange rows i and i + 1
            fact = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -fact * dl[i]
            du[i] = temp
            row = b[i].copy()
            b[i] = b[i + 1]
            b[i + 1] = row - fact * b[i + 1]
    if d[n - 1] == 0.0:
        raise np.linalg.LinAlgError("singular tridiagonal system")
    b[n - 1] = b[n - 1] / d[n - 1]
    b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2]
    for i in range(n - 3, -1, -1):
        b[i] = (b[i] - du[i] * b[i + 1] - dl[i] * b[i + 2]) / d[i]
    return b


def _not_a_knot_block(x: np.ndarray, y: np.ndarray) -> _PolyBlock:
    """The interpolating cubic spline through (x, y) with not-a-knot ends, x (n,) strictly
    increasing with n >= 4, y (n, nj): scipy's ``CubicSpline(x, y, axis=0)`` computed the
    same way (end slopes from the not-a-knot rows, a tridiagonal solve for the knot slopes,
    then the Hermite coefficients) without importing scipy; equal to the last bit (tested)."""
    n = x.size
    dx = np.diff(x)
    dxr = dx[:, None]
    slope = np.diff(y, axis=0) / dxr
    diag, upper, lower = np.zeros(n), np.zeros(n), np.zeros(n)  # banded rows 1, 0 and 2
    b = np.empty(y.shape)
    diag[1:-1] = 2 * (dx[:-1] + dx[1:])
    upper[2:] = dx[:-1]
    lower[:-2] = dx[1:]
    b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    diag[0] = dx[1]
    upper[1] = d = x[2] - x[0]
    b[0] = ((dxr[0] + 2 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
    diag[-1] = dx[-2]
    lower[-2] = d = x[-1] - x[-3]
    b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
    s = _solve_tridiagonal(lower[:-1], diag, upper[1:], b)
    t = (s[:-1] + s[1:] - 2 * slope) / dxr
    c = np.stack((t / dxr, (slope - s[:-1]) / dxr - t, s[:-1], y[:-1]), axis=1)
    return _PolyBlock(x, c)


def _bspline_to_block(spline: si.BSpline, x: np.ndarray, t0: float, scale: float) -> _PolyBlock:
    """Exact piecewise-polynomial form of ``spline`` (defined on tau = (t - t0) / scale) in
    powers of t - x_i; x: (m + 1,) breakpoints in t."""
    k = spline.k
    tau_left = (x[:-1] - t0) / scale
    c = np.empty((x.size - 1, k + 1, spline.c.shape[1]))
    for p in range(k + 1):
        # BSpline evaluates right-continuously at knots, i.e. on the interval to the right.
        c[:, k - p] = spline(tau_left, nu=p) / (math.factorial(p) * scale**p)
    return _PolyBlock(x, c)
