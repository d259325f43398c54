"""Contact-switch location on a step's dense output by root finding (no bisection).

The contact law is smooth within a contact mode (:func:`avianid.simulate.switching.contact_mode`),
and the mode is the sign pattern of two continuous functions per contact point, written
with the penetration delta = -(y + r_y) and its rate delta' = -v_y of the point:

    g_pen  = delta                          > 0 while the point is below the surface
    g_load = min(k delta + c delta', k delta) > 0 while it is loaded (f_n > 0)

(k, c: the normal stiffness and damping of a spring-damper law).  Both follow from the
root state and the contact geometry alone, so the root finder costs no dynamics
evaluation.  :func:`illinois` brackets a sign change of one function (regula falsi with
the Illinois modification: superlinear, and never worse than a bisection step by more
than the width), :func:`first_switch` the earliest among all of them within one step.
"""

from __future__ import annotations

import math
from collections.abc import Callable


def switch_parameters(law) -> tuple[float, float] | None:
    """(k [N/m], c [N s/m]) of a resolved spring-damper contact law, else None (then the
    integrator falls back to bisection on the contact mode)."""
    k = getattr(law, "stiffness_n_per_m", None)
    c = getattr(law, "damping_n_s_per_m", None)
    if k is None or c is None:
        return None
    return float(k), float(c)


def illinois(g: Callable[[float], float], a: float, b: float, ga: float, gb: float,
             width: float, max_iterations: int = 200) -> tuple[float, float]:
    """Bracket (lo, hi) of a sign change of g, hi - lo <= width.

    g: the function (sign: g > 0 or not); a, b: the bracket to start from, with
    (ga > 0) != (gb > 0) for ga = g(a), gb = g(b); width: the bracket width at which to
    stop (units of a and b).  Every trial point keeps at least width / 2 from both ends,
    so a root close to an end is bracketed tightly on the next trial.  Returns (lo, hi)
    with g(lo) on the side of ga and g(hi) on the side of gb.
    """
    pos_a = ga > 0.0
    side = 0
    half = 0.5 * width
    for _ in range(max_iterations):
        if b - a <= width:
            break
        d = gb - ga
        x = b - gb * (b - a) / d if d != 0.0 and math.isfinite(d) else 0.5 * (a + b)
        if not math.isfinite(x):
            x = 0.5 * (a + b)
        x = min(max(x, a + half), b - half)
        gx = g(x)
        if (gx > 0.0) == pos_a:
            a, ga = x, gx
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            b, gb = x, gx
            if side == 1:
                ga *= 0.5
            side = 1
    return a, b


def switch_values(state, geo, law: tuple[float, float]) -> list[float]:
    """[g_pen, g_load] per contact at a root state (x, y, theta, xdot, ydot, thetadot)
    with contact geometry rows (lx, ly, ulx, uly) (the root-frame point and its velocity
    due to the joints), law = (k, c); the same arithmetic as the dynamics' contact entries."""
    _, y, th, vx, vy, w = state
    k, c = law
    C, S = math.cos(th), math.sin(th)
    out = []
    for lx, ly, ulx, uly in geo:
        rx = C * lx - S * ly
        ry = S * lx + C * ly
        pen = -(y + ry)
        vty = vy + w * rx + S * ulx + C * uly
        raw = k * pen + c * -vty
        out.append(pen)
        out.append(min(raw, k * pen))
    return out


def first_switch(s, Q, h: float, geo_a, geo_b, law: tuple[float, float],
                 width_s: float) -> tuple[float, float] | None:
    """Bracket (tau_l, tau_r) [s after the step's start] of the first contact switch in a
    DP5 step, tau_r - tau_l <= width_s, or None when no switch function changes sign
    between the step's ends.

    s: the state at the step's start; Q: dense-output coefficients (6 rows of 4, nested
    lists, as :func:`avianid.simulate.dormand_prince._dense_coefficients`); h: step [s];
    geo_a, geo_b: contact geometry at the step's start and end (linear in between; the
    same object when the contacts are fixed on the root); law: (k, c).
    """
    moving = geo_a is not geo_b
    k, c = law
    # the switch functions need y, theta, ydot and thetadot only; written out on floats
    # (the same arithmetic as switch_values on _dense_state's state)
    _, y0, th0, _, vy0, w0 = s
    (ya, yb, yc, yd), (ta, tb, tc, td), (va, vb, vc, vd), (wa, wb, wc, wd) = Q[1], Q[2], Q[4], Q[5]
    cos, sin = math.cos, math.sin

    def value(u: float, i: int, load: bool) -> float:
        """Switch function i (contact), penetration or (load) the unclamped force, at u."""
        u2 = u * u
        u3 = u2 * u
        u4 = u2 * u2
        y = y0 + h * (ya * u + yb * u2 + yc * u3 + yd * u4)
        th = th0 + h * (ta * u + tb * u2 + tc * u3 + td * u4)
        if moving:
            lx, ly, ulx, uly = (ga + u * (gb - ga) for ga, gb in zip(geo_a[i], geo_b[i], strict=True))
        else:
            lx, ly, ulx, uly = geo_a[i]
        C, S = cos(th), sin(th)
        rx = C * lx - S * ly
        ry = S * lx + C * ly
        pen = -(y + ry)
        if not load:
            return pen
        vy = vy0 + h * (va * u + vb * u2 + vc * u3 + vd * u4)
        w = w0 + h * (wa * u + wb * u2 + wc * u3 + wd * u4)
        vty = vy + w * rx + S * ulx + C * uly
        raw = k * pen + c * -vty
        return min(raw, k * pen)

    n = len(geo_a)
    v0 = [value(0.0, j >> 1, bool(j & 1)) for j in range(2 * n)]
    v1 = [value(1.0, j >> 1, bool(j & 1)) for j in range(2 * n)]
    best = None
    for j, (a, b) in enumerate(zip(v0, v1, strict=True)):
        if (a > 0.0) == (b > 0.0):
            continue
        if best is not None and best[0] <= 0.0:
            break
        i, load = j >> 1, bool(j & 1)
        lo, hi = illinois(lambda u, i=i, load=load: value(u, i, load), 0.0, 1.0, a, b, width_s / h)
        if best is None or hi < best[1]:
            best = (lo, hi)
    if best is None:
        return None
    return best[0] * h, best[1] * h
