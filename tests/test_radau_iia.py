"""The Radau IIA stepper (avianid.simulate.radau_iia) against closed forms and an
independent implementation: its order, its accuracy on stiff problems, its dense output
and the location of a kink it is told about."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from avianid.simulate.radau_iia import A, C, RadauIIA, RadauIIAStageJacobians


def _integrate(solver):
    steps = []
    while solver.status == "running":
        assert solver.step() is None
        steps.append((solver.t_old, solver.t))
    return steps


def test_butcher_tableau_is_radau_iia():
    """Collocation conditions of order 3 (sum_j a_ij c_j^(k-1) = c_i^k / k) and the
    weights (last row) integrating polynomials to degree 4 exactly."""
    for k in (1, 2, 3):
        np.testing.assert_allclose(A @ C ** (k - 1), C**k / k, rtol=0, atol=1e-15)
    for k in range(1, 6):
        assert abs(A[-1] @ C ** (k - 1) - 1.0 / k) < 1e-15


def test_order_five_on_a_smooth_problem():
    """Global error at t = 1 of y' = -y + sin t (closed form) with fixed steps (tolerances
    so loose that no step is rejected): halving the step divides it by ~2^5."""
    def f(t, y):
        return -y + math.sin(t)

    def exact(t):
        return 1.5 * math.exp(-t) + 0.5 * (math.sin(t) - math.cos(t))

    errors = []
    for h in (0.1, 0.05, 0.025):
        s = RadauIIA(lambda t, y: np.array([f(t, y[0])]), lambda t, y: np.array([[-1.0]]), 0.0,
                     np.array([1.0]), 1.0, rtol=1e3, atol=1e3, max_step=h, first_step=h)
        steps = _integrate(s)
        assert all(abs((b - a) - h) < 1e-12 for a, b in steps[:-1])
        errors.append(abs(s.y[0] - exact(1.0)))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(4.6 < p < 5.5 for p in orders), (errors, orders)


@pytest.mark.parametrize("kind", ["simplified", "stage"])
def test_stiff_linear_system_matches_the_matrix_exponential(kind):
    """y' = L y with eigenvalues -1 +- 3i and -1e6 (stiffness ratio 3e5): y(2) = expm(2 L)
    y0 within 10 rtol, in far fewer steps than an explicit method's 2e6."""
    rng = np.random.default_rng(0)
    P = rng.normal(size=(3, 3))
    L = P @ np.array([[-1.0, 3.0, 0.0], [-3.0, -1.0, 0.0], [0.0, 0.0, -1e6]]) @ np.linalg.inv(P)
    y0 = np.array([1.0, -0.5, 0.25])
    exact = expm(2.0 * L) @ y0
    rtol = 1e-8
    if kind == "simplified":
        s = RadauIIA(lambda t, y: L @ y, lambda t, y: L, 0.0, y0, 2.0, rtol=rtol, atol=1e-12,
                     max_step=1.0, first_step=1e-6)
    else:
        s = RadauIIAStageJacobians(lambda t, y: L @ y, lambda t, y: (L @ y, L), 0.0, y0, 2.0,
                                   rtol=rtol, atol=1e-12, max_step=1.0, first_step=1e-6)
    steps = _integrate(s)
    assert np.max(np.abs(s.y - exact)) < 10 * rtol * np.max(np.abs(y0))
    assert len(steps) < 2000


def test_van_der_pol_agrees_with_scipy():
    """The stiff van der Pol oscillator (mu = 1000) to t = 3000: within 1e-5 of scipy's
    Radau (an independent implementation) run at 1e-12."""
    mu = 1000.0

    def f(t, y):
        return np.array([y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-2 * mu * y[0] * y[1] - 1, mu * (1 - y[0] ** 2)]])

    ref = solve_ivp(f, (0, 3000), [2.0, 0.0], method="Radau", rtol=1e-12, atol=1e-14, jac=jac).y[:, -1]
    for s in (RadauIIA(f, jac, 0.0, np.array([2.0, 0.0]), 3000.0, rtol=1e-8, atol=1e-10,
                       max_step=np.inf, first_step=1e-6),
              RadauIIAStageJacobians(f, lambda t, y: (f(t, y), jac(t, y)), 0.0, np.array([2.0, 0.0]),
                                     3000.0, rtol=1e-8, atol=1e-10, max_step=np.inf, first_step=1e-6)):
        _integrate(s)
        assert np.max(np.abs(s.y - ref)) < 1e-5


def test_dense_output_is_the_collocation_polynomial():
    """The dense output meets the step's ends and, on y' = cos t, is within 1e-9 of sin t
    in between (the collocation polynomial is of degree 3, error O(h^4))."""
    s = RadauIIA(lambda t, y: np.array([math.cos(t)]), lambda t, y: np.zeros((1, 1)), 0.0,
                 np.array([0.0]), 1.0, rtol=1e3, atol=1e3, max_step=0.05, first_step=0.05)
    s.step()
    s.step()
    d = s.dense_output()
    assert abs(d(s.t_old)[0] - s.y_old[0]) < 1e-15 and abs(d(s.t)[0] - s.y[0]) < 1e-15
    for t in np.linspace(s.t_old, s.t, 7):
        assert abs(d(t)[0] - math.sin(t)) < 1e-9
    # the output samples of a step, all at once: the same polynomial
    times = np.linspace(s.t_old, s.t, 7)
    many = s.dense_states(times)
    assert many.shape == (7, 1)
    np.testing.assert_allclose(many[:, 0], [d(t)[0] for t in times], rtol=0, atol=1e-16)
    np.testing.assert_allclose(many[:, 0], np.sin(times), rtol=0, atol=1e-9)


def _bouncing(locate_on: bool):
    """A mass dropped from 0.1 m onto a stiff undamped floor spring (k/m = 1e6 /s^2): the
    force kinks at y = 0.  Integrate to 0.2 s, restarting at each located kink."""
    g, w2 = 9.81, 1e6

    def f(t, y):
        return np.array([y[1], -g + (w2 * -y[0] if y[0] < 0 else 0.0)])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-w2 if y[0] < 0 else 0.0, 0.0]])

    def locate(t, y, h, Q, u_max=1.0):
        def pos(u):
            return y[0] + (np.array([u, u * u, u ** 3]) @ Q)[0]

        a, b = pos(0.0), pos(1.0)
        if (a > 0) == (b > 0):
            return None
        lo, hi = 0.0, 1.0
        while (hi - lo) * h > 1e-13:
            mid = 0.5 * (lo + hi)
            if (pos(mid) > 0) == (a > 0):
                lo = mid
            else:
                hi = mid
        return t + hi * h

    t, y = 0.0, np.array([0.1, 0.0])
    n_steps = 0
    crossings = []
    while t < 0.2:
        s = RadauIIA(f, jac, t, y, 0.2, rtol=1e-10, atol=1e-12, max_step=0.01, first_step=1e-4,
                     locate=locate if locate_on else None, event_width=1e-12)
        while s.status == "running":
            assert s.step() is None
            n_steps += 1
            if s.ended_at_switch or s.cross_to is not None:
                tb = s.cross_to if s.cross_to is not None else s.t
                crossings.append(tb)
                t, y = tb, s.dense_output()(tb) if s.cross_to is not None else s.y
                break
        else:
            t, y = s.t, s.y
    return crossings, n_steps, y


def test_a_located_kink_is_met_not_straddled():
    """Touch-down at sqrt(2 h / g) and lift-off half a spring period later (closed forms),
    both found to 1e-9 s; and locating the kink costs fewer steps than letting the error
    control shrink towards it."""
    g, w = 9.81, 1e3
    crossings, n_located, _ = _bouncing(True)
    t_td = math.sqrt(2 * 0.1 / g)
    # in the spring, y = -(g / w^2)(1 - cos w s) - (v / w) sin w s: it returns to 0 at the
    # root of that expression, slightly more than half a period (gravity)
    v = g * t_td
    s = math.pi / w
    for _ in range(50):  # Newton on y(s) = 0 near pi / w
        y = -(g / w**2) * (1 - math.cos(w * s)) - (v / w) * math.sin(w * s)
        dy = -(g / w) * math.sin(w * s) - v * math.cos(w * s)
        s -= y / dy
    assert abs(crossings[0] - t_td) < 1e-9
    assert abs(crossings[1] - (t_td + s)) < 1e-9
    _, n_plain, _ = _bouncing(False)
    assert n_located < n_plain


def test_newton_on_a_block_equals_newton_on_the_whole_state():
    """A stiff coupled pair (exact Jacobian) beside two states driven by time alone (zero
    rows and columns of the Jacobian, as the multibody engine's prescribed coordinates):
    the stepper told the block (factorisations and solves on the pair alone, identity
    outside) takes the same steps, evaluations and values as on the whole state, to
    1e-12 (only the order of the floating-point sums differs)."""
    L = np.array([[-2.0, 1.0], [1.0, -1e5]])

    def f(t, y):  # states (u0, p0, u1, p1): u coupled and stiff, p driven by time
        du = L @ y[[0, 2]] + np.array([math.sin(t), 0.0])
        return np.array([du[0], math.cos(3 * t), du[1], math.sin(t)])

    def full(t, y):
        J = np.zeros((4, 4))
        J[np.ix_([0, 2], [0, 2])] = L
        return f(t, y), J

    def block(t, y):
        return f(t, y), L.copy()

    y0 = np.array([1.0, 0.3, -0.5, 2.0])
    runs = []
    for jac, kw in ((full, {}), (block, {"block": [0, 2]})):
        s = RadauIIAStageJacobians(f, jac, 0.0, y0, 2.0, rtol=1e-8, atol=1e-10, max_step=0.5,
                                   first_step=1e-6, **kw)
        runs.append((_integrate(s), s.y.copy(), s.n_fun, s.n_rejected))
    (steps_a, y_a, nf_a, nr_a), (steps_b, y_b, nf_b, nr_b) = runs
    assert (nf_a, nr_a, len(steps_a)) == (nf_b, nr_b, len(steps_b))
    np.testing.assert_allclose(np.array(steps_b), np.array(steps_a), rtol=1e-12, atol=0)
    np.testing.assert_allclose(y_b, y_a, rtol=1e-12, atol=1e-14)
    # and both are right: the time-driven states are the integrals of their forcing
    assert abs(y_b[1] - (0.3 + math.sin(6.0) / 3)) < 1e-7
    assert abs(y_b[3] - (2.0 + 1 - math.cos(2.0))) < 1e-7
