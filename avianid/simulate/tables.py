"""Hermite tables of prescribed quantities for the adaptive integrators.

Adaptive steps need the prescribed motion at arbitrary stage times; evaluating the motion
(and Pinocchio) there would cost more than the step itself.  Both tables sample on
uniform nodes once and interpolate with cubic or quintic Hermite polynomials.
"""

from __future__ import annotations

import math

import numpy as np


def _hermite_coefficients(f: np.ndarray, d: np.ndarray, dd: np.ndarray | None) -> np.ndarray:
    """Per-interval polynomial coefficients in u = (t - t_k) / step.

    f, d, dd: (n + 1, k) node values, first and second derivatives already scaled by the
    step (step * f', step^2 * f'').  Returns (n, k, 4) cubic (dd None) or (n, k, 6)
    quintic Hermite coefficients, lowest power first.
    """
    f0, f1, d0, d1 = f[:-1], f[1:], d[:-1], d[1:]
    df = f1 - f0
    if dd is None:
        return np.stack([f0, d0, 3 * df - 2 * d0 - d1, -2 * df + d0 + d1], axis=-1)
    s0, s1 = dd[:-1], dd[1:]
    return np.stack(
        [
            f0,
            d0,
            0.5 * s0,
            10 * df - 6 * d0 - 4 * d1 - 1.5 * s0 + 0.5 * s1,
            -15 * df + 8 * d0 + 7 * d1 + 1.5 * s0 - s1,
            6 * df - 3 * d0 - 3 * d1 - 0.5 * s0 + 0.5 * s1,
        ],
        axis=-1,
    )


def _derivative_coefficients(A: np.ndarray) -> np.ndarray:
    """Coefficients of d/du of the polynomials A (..., deg + 1)."""
    return A[..., 1:] * np.arange(1, A.shape[-1])


class _Table:
    """The prescribed whole-body quantities on uniform nodes, Hermite-interpolated.

    The adaptive integrator needs them at arbitrary stage times; evaluating the motion
    and Pinocchio there would cost more than the step itself.  The CoM position uses
    quintic Hermite interpolation of (c, c', c'') and is differentiated for c' and c'';
    inertia, angular momentum, moving contact points and the body angle use cubic Hermite
    interpolation of (value, rate), differentiated for the rate.  The error is O(step^4)
    between the kinematics' knots (tests compare it against direct evaluation).

    All columns live in one coefficient array (n, q, 6) (powers of u = (t - t_k) / step,
    derivative columns pre-scaled to per-second units), so a lookup is one gather and
    one contraction.  Columns: the 10 of ``_make_dynamics``'s p, then 4 per contact
    (moving contacts only), then body pitch and rate (if a body frame is set).
    """

    def __init__(self, engine, t0: float, t1: float, step: float):
        n = max(2, math.ceil((t1 - t0) / step - 1e-9))
        nodes = np.linspace(t0, t1, n + 1)
        pre = engine.prescribed(nodes, body=True)
        self.t0, self.n = t0, n
        self.dt = D = (t1 - t0) / n
        P = pre.p

        def pad(A):
            return np.concatenate([A, np.zeros(A.shape[:-1] + (6 - A.shape[-1],))], -1)

        cq = _hermite_coefficients(P[:, 0:2], P[:, 2:4] * D, P[:, 4:6] * D * D)
        cq1 = _derivative_coefficients(cq)
        cq2 = _derivative_coefficients(cq1)
        cc = _hermite_coefficients(P[:, [6, 8]], P[:, [7, 9]] * D, None)
        cc1 = _derivative_coefficients(cc)
        cols = [
            cq,
            pad(cq1) / D,
            pad(cq2) / (D * D),
            pad(cc[:, 0:1]),
            pad(cc1[:, 0:1]) / D,
            pad(cc[:, 1:2]),
            pad(cc1[:, 1:2]) / D,
        ]
        self.nc = nc = pre.geo.shape[1]
        self.moving = engine.geo_const is None
        if self.moving:
            g = pre.geo
            cg = _hermite_coefficients(
                g[:, :, 0:2].reshape(n + 1, -1), g[:, :, 2:4].reshape(n + 1, -1) * D, None
            )
            cg1 = _derivative_coefficients(cg)
            for i in range(nc):
                cols += [pad(cg[:, 2 * i : 2 * i + 2]), pad(cg1[:, 2 * i : 2 * i + 2]) / D]
        self.has_body = pre.body is not None
        if self.has_body:
            cb = _hermite_coefficients(pre.body[:, 0:1], pre.body[:, 1:2] * D, None)
            cols += [pad(cb), pad(_derivative_coefficients(cb)) / D]
        self.coefficients = np.ascontiguousarray(np.concatenate(cols, axis=1))
        self._powers = np.arange(6)

    def lookup(self, times: np.ndarray) -> np.ndarray:
        """All columns at ``times`` (m,), shape (m, q)."""
        x = (np.asarray(times, dtype=float) - self.t0) * (1.0 / self.dt)
        k = np.minimum(x.astype(np.intp), self.n - 1)  # times lie in [t0, t1]
        U = (x - k)[:, None] ** self._powers
        return np.einsum("mqd,md->mq", self.coefficients[k], U)

    def __call__(self, times: np.ndarray):
        """p (m, 10) and geo (m, nc, 4) or None (contacts fixed on the root)."""
        V = self.lookup(times)
        if not self.moving:
            return V[:, :10], None
        return V[:, :10], V[:, 10 : 10 + 4 * self.nc].reshape(-1, self.nc, 4)

    def all_at(self, times: np.ndarray):
        """p (m, 10), geo (m, nc, 4) or None and body pitch and rate (m, 2) or None, from
        one lookup (as ``__call__`` and :meth:`body_pitch`)."""
        V = self.lookup(times)
        geo = V[:, 10 : 10 + 4 * self.nc].reshape(-1, self.nc, 4) if self.moving else None
        return V[:, :10], geo, (V[:, -2:] if self.has_body else None)

    def body_pitch(self, times: np.ndarray) -> np.ndarray | None:
        """Body-frame pitch and pitch rate relative to the root, (m, 2), or None."""
        if not self.has_body:
            return None
        return self.lookup(times)[:, -2:]


class _ReferenceTable:
    """q_ref, v_ref, a_ref on uniform nodes: quintic Hermite in (q, v, a), differentiated
    for v and a (the adaptive integrator needs them at arbitrary stage times)."""

    def __init__(self, dyn, t0: float, t1: float, step: float):
        n = max(2, math.ceil((t1 - t0) / step - 1e-9))
        nodes = np.linspace(t0, t1, n + 1)
        q, v, a = dyn.reference(nodes)
        self.t0, self.n = t0, n
        self.dt = D = (t1 - t0) / n
        c = _hermite_coefficients(q, v * D, a * D * D)  # (n, k, 6)
        c1 = _derivative_coefficients(c)
        c2 = _derivative_coefficients(c1)
        k = q.shape[1]
        self.k = k

        def pad(A):
            return np.concatenate([A, np.zeros(A.shape[:-1] + (6 - A.shape[-1],))], -1)

        self.coefficients = np.ascontiguousarray(np.concatenate([c, pad(c1) / D, pad(c2) / (D * D)], axis=1))
        self._powers = np.arange(6)

    def __call__(self, times):
        """List of (q_ref, v_ref, a_ref) rows, one per time."""
        x = (np.asarray(times, dtype=float) - self.t0) * (1.0 / self.dt)
        k = np.minimum(np.maximum(x, 0.0).astype(np.intp), self.n - 1)
        U = (x - k)[:, None] ** self._powers
        V = np.einsum("mqd,md->mq", self.coefficients[k], U)
        n = self.k
        return [(r[:n], r[n : 2 * n], r[2 * n :]) for r in V]

def lerp_geometry(geo_a, geo_b, u: float) -> list:
    """Per-contact geometry rows (lx, ly, ulx, uly) interpolated linearly, fraction u of the
    way from geo_a to geo_b."""
    return [[ga + u * (gb - ga) for ga, gb in zip(ca, cb, strict=True)]
            for ca, cb in zip(geo_a, geo_b, strict=True)]


def fixed_contact_row(table: _Table):
    """row(t) -> the ten whole-body quantities of ``_make_dynamics``'s p at t [s] (a
    tuple), for contacts fixed on the root: Horner's rule on plain floats over each
    column's own degree (CoM quintic, its rates quartic and cubic, inertia and momentum
    cubic, their rates quadratic; the padding zeros skipped, so the values are those of
    :meth:`_Table.lookup` up to its summation order).  For the few stage times of one step
    numpy's call overhead costs more than the arithmetic."""
    c = table.coefficients
    keep = [(0, 6), (1, 6), (2, 5), (3, 5), (4, 4), (5, 4), (6, 4), (7, 3), (8, 4), (9, 3)]
    flat = [tuple(r) for r in np.concatenate([c[:, j, :d] for j, d in keep], axis=1).tolist()]
    t_table, inv_dt, last = table.t0, 1.0 / table.dt, table.n - 1

    def row(t: float) -> tuple:
        x = (t - t_table) * inv_dt
        k = int(x)
        if k > last:
            k = last
        u = x - k
        (a0, a1, a2, a3, a4, a5, b0, b1, b2, b3, b4, b5, c0, c1, c2, c3, c4, d0, d1, d2, d3, d4,
         e0, e1, e2, e3, f0, f1, f2, f3, g0, g1, g2, g3, i0, i1, i2, j0, j1, j2, j3, l0, l1, l2) = flat[k]
        return (a0 + u * (a1 + u * (a2 + u * (a3 + u * (a4 + u * a5)))),
                b0 + u * (b1 + u * (b2 + u * (b3 + u * (b4 + u * b5)))),
                c0 + u * (c1 + u * (c2 + u * (c3 + u * c4))),
                d0 + u * (d1 + u * (d2 + u * (d3 + u * d4))),
                e0 + u * (e1 + u * (e2 + u * e3)),
                f0 + u * (f1 + u * (f2 + u * f3)),
                g0 + u * (g1 + u * (g2 + u * g3)),
                i0 + u * (i1 + u * i2),
                j0 + u * (j1 + u * (j2 + u * j3)),
                l0 + u * (l1 + u * l2))

    return row
