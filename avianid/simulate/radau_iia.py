"""Radau IIA of order 5: a lean stepper (the method of Hairer & Wanner, *Solving Ordinary
Differential Equations II*, sec. IV.8) for the small stiff systems of the multibody engine.

The three-stage collocation system ``Z = h (A x I) F(y0 + Z)`` is solved by simplified
Newton iterations on the whole ``3 n`` system with one LU factorisation of
``I - h (A x J)``, kept while the step size and the Jacobian ``J`` stay (for states of
a few tens of entries a dense ``3 n`` LU costs less than the Python overhead of the
usual real/complex transformation).  Error estimate: the embedded formula of order 3
filtered by ``(gamma / h I - J)^-1`` (Hairer & Wanner eq. IV.8.19-8.20), refined once
after a rejection; step sizes from the predictive (Gustafsson) controller; Newton's
convergence judged from its contraction rate, two iterations at least (accepting one
from the previous step's rate, as RADAU5 may, let the bundled articulated-foot run take
off 0.4 % too slow: measured).  Error norms are root-mean-square over the state, scaled
by ``atol + rtol |y|`` as in scipy's ``Radau``.

:class:`RadauIIAStageJacobians`, for a cheap exact Jacobian, uses one per stage.

Dense output: the collocation polynomial through ``y0`` and the three stage values.

The stepper knows nothing of contacts: :func:`avianid.simulate.radau.radau` drives it,
locates contact switches on its dense output and restarts it after each.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

SQ6 = math.sqrt(6.0)
C = np.array([(4.0 - SQ6) / 10.0, (4.0 + SQ6) / 10.0, 1.0])
"""Stage abscissae (fractions of the step)."""
A = np.array([
    [(88.0 - 7.0 * SQ6) / 360.0, (296.0 - 169.0 * SQ6) / 1800.0, (-2.0 + 3.0 * SQ6) / 225.0],
    [(296.0 + 169.0 * SQ6) / 1800.0, (88.0 + 7.0 * SQ6) / 360.0, (-2.0 - 3.0 * SQ6) / 225.0],
    [(16.0 - SQ6) / 36.0, (16.0 + SQ6) / 36.0, 1.0 / 9.0],
])
"""The Butcher matrix of Radau IIA, order 5 (its last row is the weights: stiffly accurate)."""
GAMMA = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
"""The real eigenvalue of A^-1."""
E = np.array([-13.0 - 7.0 * SQ6, -13.0 + 7.0 * SQ6, -1.0]) / 3.0
"""Weights of the stage increments in the embedded error estimate (times 1 / gamma)."""
_POWERS = np.vander(C, 4, increasing=True)[:, 1:]  # c_i^k, k = 1..3
DENSE = np.linalg.inv(_POWERS)
"""Stage increments -> coefficients of theta^1..theta^3 of the collocation polynomial."""

_A4 = A[:, None, :, None]  # A_ij broadcast over the (row, column) of the blocks

NEWTON_MAX_ITERATIONS = 6
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
_MAX_REDOS = 8  # redos of one step to end at a located switch
_CROSS_FRACTION = 0.25  # a redo may cross a switch this far (x its step) past its end


def _rms(x: np.ndarray) -> float:
    return math.sqrt(float(np.dot(x.ravel(), x.ravel())) / x.size)


class RadauIIA:
    """One integration from (t0, y0) towards t_bound.

    fun(t, y) -> dy/dt (n,); jac(t, y) -> (n, n) Jacobian of fun with respect to y.
    rtol, atol: error tolerances; max_step, first_step [time units].
    ``locate`` (optional): (t, y, h, Q, u_max) -> the time just past the first non-smooth
    point (a contact switch) on the collocation polynomial ``y + sum_k Q_k theta^k`` of a
    trial step from (t, y) of size h, theta in [0, u_max], or None; a trial step with one
    more than ``event_width`` before its end is redone to end there (``ended_at_switch``),
    before the error test, so that no step straddles the kink (the error control would
    otherwise shrink the step towards it; ``h_met``: the step size that met it); a redo
    whose own polynomial puts the switch just beyond its end (by up to a quarter of
    the step) is accepted with ``cross_to``, the time just past the switch on that
    polynomial: the caller crosses the switch along it.
    ``f0`` (optional): fun(t0, y0) if the caller has it.  ``fun_end`` (optional):
    (t, y) -> (dy/dt, extra), used instead of fun at the end of each accepted step (its
    ``extra``, e.g. the contact entries, kept as ``end_extra``).
    After :meth:`step`: ``t_old``, ``t``, ``y``, ``f`` (fun at the new point),
    ``status`` ("running", "finished" or "failed") and :meth:`dense_output`.
    Counters: ``n_fun`` (evaluations of fun), ``n_jac``, ``n_lu``, ``n_rejected``.
    """

    REUSES_FACTORISATION = True  # keep J and the LU across steps while Newton converges fast
    INITIAL_JACOBIAN = True
    REFRESH_AT_ITERATE = False  # after a failed Newton iteration, Jacobians at its last iterate

    def __init__(self, fun: Callable, jac: Callable, t0: float, y0: np.ndarray, t_bound: float, *,
                 rtol: float, atol: float, max_step: float, first_step: float, f0=None,
                 fun_end: Callable | None = None, locate: Callable | None = None,
                 event_width: float = 0.0):
        from scipy.linalg.lapack import dgetrf, dgetrs  # here: scipy.linalg costs ~0.3 s to import

        self._getrf, self._getrs = dgetrf, dgetrs
        self.fun, self.jac = fun, jac
        self.t = float(t0)
        self.t_old = None
        self.y = np.array(y0, dtype=float)
        self.n = self.y.size
        self.t_bound = float(t_bound)
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_step = float(max_step)
        self.h = min(float(first_step), self.max_step)
        self.n_fun = self.n_jac = self.n_lu = self.n_rejected = 0
        self.f = self._fun(self.t, self.y) if f0 is None else np.asarray(f0, dtype=float)
        self.fun_end = fun_end
        self.end_extra = None
        self.locate = locate
        self.event_width = float(event_width)
        self.ended_at_switch = False
        self.cross_to = None
        self.h_met = None  # the step size that met the last located switch
        self.J = self._jac(self.t, self.y) if self.INITIAL_JACOBIAN else None
        self.current_jac = True
        self.newton_tol = max(10.0 * np.finfo(float).eps / self.rtol, min(0.03, self.rtol ** 0.5))
        self.h_old = None
        self.error_norm_old = None
        self.lu = None
        self.lu_h = None
        self.lu_real = None
        self.rate = 0.0
        self.Q = None  # dense-output coefficients of the last step
        self.status = "running" if self.t < self.t_bound else "finished"
        self.step_size = None

    # -- evaluations ----------------------------------------------------------------------

    def _fun(self, t, y):
        self.n_fun += 1
        return self.fun(t, y)

    def _jac(self, t, y):
        self.n_jac += 1
        return np.asarray(self.jac(t, y), dtype=float)

    def _factor(self, h: float) -> None:
        n = self.n
        J = self.J
        M = np.kron(-h * A, J)
        M[np.diag_indices(3 * n)] += 1.0
        self.lu = self._getrf(M, overwrite_a=1)[:2]
        R = -J
        R[np.diag_indices(n)] += GAMMA / h
        self.lu_real = self._getrf(R, overwrite_a=1)[:2]
        self.n_lu += 1

    def _solve(self, lu, b: np.ndarray) -> np.ndarray:
        return self._getrs(lu[0], lu[1], b)[0]

    def _newton_solve(self, R: np.ndarray) -> np.ndarray:
        """The Newton correction (3, n) for the residual R (3, n)."""
        return self._solve(self.lu, R.ravel()).reshape(3, self.n)

    def _filter(self, b: np.ndarray) -> np.ndarray:
        """(gamma / h I - J)^-1 b: the error estimate's filter."""
        return self._solve(self.lu_real, b)

    # -- one step -------------------------------------------------------------------------

    def _prepare(self, t: float, y: np.ndarray, h: float, Z0: np.ndarray):
        """Factorise the Newton matrix for step h from (t, y) if it is not current; the
        stage derivatives at the guess Z0 if that needed them (else None)."""
        if self.lu is None or self.lu_h != h:
            self._factor(h)
            self.lu_h = h
        return None

    def _newton(self, t: float, y: np.ndarray, h: float, Z: np.ndarray, scale: np.ndarray, F0=None):
        """Simplified Newton on the collocation system from the guess Z (3, n) (F0: the
        stage derivatives there, if known): (converged, iterations, Z, stage
        derivatives F (3, n))."""
        n = self.n
        fun = self._fun
        ts = t + C * h
        hA = h * A
        norm_old = None
        faccon = rate = None
        F = np.empty((3, n))
        for k in range(NEWTON_MAX_ITERATIONS):
            if k == 0 and F0 is not None:
                F[:] = F0
            else:
                for i in range(3):
                    F[i] = fun(ts[i], y + Z[i])
            if not np.isfinite(F).all():
                return False, k + 1, Z, F
            R = hA @ F - Z
            dZ = self._newton_solve(R)
            dnorm = _rms(dZ / scale)
            if norm_old is not None and dnorm >= 0.99 * norm_old and norm_old <= self.newton_tol:
                # a correction that grows after one below the tolerance: the force jumped
                # (a contact the state just touched has left it), no contraction rate yet
                rate = None
            elif norm_old is not None:
                theta = dnorm / norm_old
                rate = theta if rate is None else math.sqrt(theta * rate)
                if rate >= 0.99:
                    return False, k + 1, Z, F
                faccon = rate / (1.0 - rate)
                if rate ** (NEWTON_MAX_ITERATIONS - 1 - k) / (1.0 - rate) * dnorm > self.newton_tol:
                    return False, k + 1, Z, F
            Z = Z + dZ
            if dnorm == 0.0 or (rate is not None and faccon * dnorm <= self.newton_tol):
                self.rate = 0.0 if rate is None else rate
                return True, k + 1, Z, F
            norm_old = dnorm
        return False, NEWTON_MAX_ITERATIONS, Z, F

    def step(self) -> str | None:
        """Advance by one accepted step (or fail); returns a message on failure."""
        t, y = self.t, self.y
        rtol, atol = self.rtol, self.atol
        h = min(self.h, self.max_step)
        rejected = False
        redone = 0
        at_switch = False
        cross = None
        guess = None
        refreshed = False
        h_bracket = h
        while True:
            if h < 10.0 * np.spacing(t):
                self.status = "failed"
                return "the step size fell below the spacing of floating-point times"
            if t + h >= self.t_bound or t + 1.01 * h > self.t_bound:
                h = self.t_bound - t
            t_new = t + h
            if guess is not None:
                Z0, guess = guess, None
            elif self.Q is None or self.t_old is None:
                Z0 = np.zeros((3, self.n))
            else:  # extrapolate the previous collocation polynomial
                theta = (t + C * h - self.t_old) / (t - self.t_old)
                Z0 = self._poly(self.Q, theta, self.y_old) - y
            F0 = self._prepare(t, y, h, Z0)
            scale = atol + np.abs(y) * rtol
            converged, n_iter, Z, F = self._newton(t, y, h, Z0, scale, F0)
            if not converged:
                if not self.current_jac:
                    self.J = self._jac(t, y)
                    self.current_jac = True
                    self.lu = None
                    continue
                if self.REFRESH_AT_ITERATE and not refreshed and np.all(np.isfinite(Z)):
                    # once per step: the Jacobians again, at the last iterate (where a
                    # contact the guess had on the ground has left it, say)
                    refreshed = True
                    guess = Z
                    continue
                h *= 0.5
                self.lu = None
                rejected = True
                at_switch = False
                continue
            y_new = y + Z[-1]
            if self.locate is not None and redone < _MAX_REDOS:
                # the first switch on this trial's polynomial, extrapolated up to the
                # shortest trial that contained one (a redo that ends short of the
                # switch moves its end out to it)
                u_max = min(h_bracket / h, 1.0 + _CROSS_FRACTION) if at_switch else 1.0
                ts = self.locate(t, y, h, DENSE @ Z, u_max)
                cross = None
                if ts is not None and ts > t_new:
                    cross = ts  # a redo ending short of the switch: cross on its polynomial
                elif ts is not None and ts < t_new - self.event_width:
                    if not at_switch:
                        self.h_met = h
                    h_bracket = h
                    h = ts - t
                    at_switch = True
                    redone += 1
                    continue
                at_switch = ts is not None
            ZE = (E @ Z) / h
            err = self._filter(self.f + ZE)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            error_norm = _rms(err / scale)
            safety = 0.9 * (2 * NEWTON_MAX_ITERATIONS + 1) / (2 * NEWTON_MAX_ITERATIONS + n_iter)
            if rejected and error_norm > 1.0:
                err = self._filter(self._fun(t, y + err) + ZE)
                error_norm = _rms(err / scale)
            if error_norm > 1.0:
                h *= max(MIN_FACTOR, safety * error_norm ** -0.25)
                self.lu = None
                self.n_rejected += 1
                rejected = True
                at_switch = False
                continue
            break
        self.ended_at_switch = at_switch
        self.cross_to = cross if self.locate is not None and redone < _MAX_REDOS else None
        # accepted
        if self.error_norm_old is None or self.h_old is None or error_norm == 0.0:
            multiplier = 1.0
        else:
            multiplier = h / self.h_old * (self.error_norm_old / error_norm) ** 0.25
        factor = min(MAX_FACTOR, safety * min(1.0, multiplier) * error_norm ** -0.25
                     if error_norm > 0 else MAX_FACTOR)
        recompute_jac = self.REUSES_FACTORISATION and n_iter > 2 and self.rate > 1e-3
        if self.REUSES_FACTORISATION and not recompute_jac and factor < 1.2:
            factor = 1.0  # keep the step and with it the factorisation
        self.Q = DENSE @ Z
        self.y_old = y
        self.t_old, self.t, self.y = t, t_new, y_new
        self.h_old = h
        self.error_norm_old = error_norm
        self.step_size = h
        self.h = h * factor
        if self.fun_end is None:
            self.f = self._fun(t_new, y_new)
        else:
            self.n_fun += 1
            self.f, self.end_extra = self.fun_end(t_new, y_new)
        if recompute_jac:
            self.J = self._jac(t_new, y_new)
            self.current_jac = True
            self.lu = None
        else:
            self.current_jac = False
        if self.t >= self.t_bound:
            self.status = "finished"
        return None

    @staticmethod
    def _poly(Q: np.ndarray, theta, y0: np.ndarray) -> np.ndarray:
        """y0 + sum_k Q_k theta^k at each theta (array: rows)."""
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        P = th[:, None] ** np.arange(1, 4)  # (m, 3)
        return y0 + P @ Q

    def dense_states(self, times: np.ndarray) -> np.ndarray:
        """The last step's collocation polynomial at ``times`` (m,): the states (m, n)."""
        return self._poly(self.Q, (np.asarray(times, dtype=float) - self.t_old) / (self.t - self.t_old),
                          self.y_old)

    def dense_output(self) -> Callable[[float], np.ndarray]:
        """The last step's collocation polynomial as a function of time."""
        Q, y0, t0, h = self.Q, self.y_old, self.t_old, self.t - self.t_old

        def at(t: float) -> np.ndarray:
            return self._poly(Q, (t - t0) / h, y0)[0]

        return at


class RadauIIAStageJacobians(RadauIIA):
    """Radau IIA whose Newton matrix uses the Jacobian at each stage's starting guess,
    ``I - h [A_ij J_j]``, refactorised every step: for a cheap exact Jacobian.  Where the
    Jacobian changes across a step (stiff contact springs on a light foot whose lever arms
    turn), one Jacobian for all three stages makes the simplified Newton contract slowly
    (rates 0.4-0.7 measured on the bundled PD run) and the step halve; with the stage
    Jacobians it converges in two iterations.

    stage_jac(t, y) -> (fun(t, y), Jacobian there).  The error filter uses the first
    stage's Jacobian.

    ``block`` (optional): the indices K of the states outside which every row and column of
    the Jacobian is zero (states whose derivative depends on no state and which no
    derivative depends on: the engine's prescribed coordinates); stage_jac then returns
    the Jacobian's (K, K) block.  The Newton matrix and the filter are then the identity
    (times 1 and gamma / h) outside K, so the factorisations and solves are on K alone:
    the same corrections and error estimates as on the whole state, from a 3 |K| system.
    """

    REUSES_FACTORISATION = False
    INITIAL_JACOBIAN = False
    REFRESH_AT_ITERATE = True

    def __init__(self, fun, stage_jac, *args, prefetch=None, block=None, **kwargs):
        self.stage_jac = stage_jac
        self.prefetch = prefetch
        self.block = None if block is None else np.asarray(block, dtype=int)
        super().__init__(fun, lambda t, y: stage_jac(t, y)[1], *args, **kwargs)
        self.n_block = self.n if self.block is None else self.block.size
        if self.block is not None:  # K in each stage's row of a (3, n) array, flat
            self._stage_block = (np.arange(3)[:, None] * self.n + self.block).ravel()

    def _prepare(self, t, y, h, Z0):
        n, nb = self.n, self.n_block
        ts = t + C * h
        if self.prefetch is not None:
            self.prefetch(ts)
        F0 = np.empty((3, n))
        Js = np.empty((3, nb, nb))
        for j in range(3):
            self.n_fun += 1
            self.n_jac += 1
            F0[j], Js[j] = self.stage_jac(ts[j], y + Z0[j])
        # block (i, j) of the Newton matrix: -h A_ij J_j
        M = (_A4 * -h * Js.transpose(1, 0, 2)[None]).reshape(3 * nb, 3 * nb)
        M.flat[:: 3 * nb + 1] += 1.0  # the diagonal
        self.lu = self._getrf(M, overwrite_a=1)[:2]
        self.J = Js[0]
        R = -self.J
        R.flat[:: nb + 1] += GAMMA / h
        self.lu_real = self._getrf(R, overwrite_a=1)[:2]
        self.lu_h = h
        self.n_lu += 1
        self.current_jac = True
        return F0

    def _newton_solve(self, R):
        K = self.block
        if K is None:
            return super()._newton_solve(R)
        dZ = R.copy()  # the identity outside K
        dZ.put(self._stage_block, self._solve(self.lu, R.take(self._stage_block)))
        return dZ

    def _filter(self, b):
        K = self.block
        if K is None:
            return super()._filter(b)
        err = b / (GAMMA / self.lu_h)
        err.put(K, self._solve(self.lu_real, b.take(K)))
        return err
