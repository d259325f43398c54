"""Tests of avianid.studies.modulation: the TMT rate and drop modifications (paper section 4.2).

Kinematics: exact derivatives (finite differences), C2 joins, factor 1, the defining
identities of each modification, phases, joint limits and errors.  Physics: changing
q_tmt by Delta(t) rotates everything above the TMT joint rigidly about it, so the CoM of
the modified motion is R(Delta) G (an identity checked to rounding); from it follow the
two mechanisms tested on constructed motions whose outcome is certain by that analysis:

* rate: a TMT that starts to rotate, from rest, just before the original -g instant and
  in the sense that lifts the CoM (anticlockwise with G ahead of the joint) adds x_G
  Delta'' > 0 to a_y while its centripetal term y_G Delta'^2 is still negligible, so the
  -g instant and the toe-off move later; the synthetic trial (a TMT rotating clockwise
  with G ahead) is the opposite case and must move earlier;
* drop: over the drop's descent [t_a, t0] (which the modification leaves with zero rate
  at both ends) the moment impulse gains exactly m g int(dx_G) dt and the vertical
  impulse m times the rotated CoM velocity's change at t0, so the CoP of the ground
  impulse moves with the CoM's static shift: back for an anticlockwise countermovement,
  forward for a clockwise one.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import trapezoid

from avianid.conventions import LEG_JOINTS, G
from avianid.errors import InputError, UnknownNameError
from avianid.kinematics import JointMotion
from avianid.model import load_bird
from avianid.simulate import SimulationSettings
from avianid.studies import modulation as mod
from avianid.studies.sweep import synthetic_motion

# ---------------------------------------------------------------------------------------
# Constructed motions
# ---------------------------------------------------------------------------------------

def quintic(t, t0, t1, amp):
    """0 -> amp on [t0, t1] with zero velocity and acceleration at both ends; exact v, a."""
    t = np.asarray(t, dtype=float)
    T = t1 - t0
    x = np.clip((t - t0) / T, 0.0, 1.0)
    return (amp * x**3 * (10 - 15 * x + 6 * x * x), amp * 30 * x * x * (1 - x) ** 2 / T,
            amp * 60 * x * (1 - x) * (1 - 2 * x) / T**2)


def halfcos(t, t0, t1, amp):
    """0 -> amp on [t0, t1], half-cosine (at rest at the ends, accelerating from t0)."""
    t = np.asarray(t, dtype=float)
    w = math.pi / (t1 - t0)
    x = np.clip(t, t0, t1) - t0
    inside = (t > t0) & (t < t1)
    return (amp * 0.5 * (1 - np.cos(w * x)), np.where(inside, amp * 0.5 * w * np.sin(w * x), 0.0),
            np.where(inside, amp * 0.5 * w * w * np.cos(w * x), 0.0))


def add(*profiles):
    return tuple(sum(p[i] for p in profiles) for i in range(3))


def tmt_only(profile, span=0.3, q_ref=1.6, others=(-1.0, 1.5, -1.5)):
    """Leg motion: q_tmt = q_ref + profile(t), the other joints still."""
    def f(t):
        e, de, dde = profile(t)
        q = np.tile([q_ref, *others], (t.size, 1))
        v = np.zeros_like(q)
        a = np.zeros_like(q)
        q[:, 0] += e
        v[:, 0] = de
        a[:, 0] = dde
        return q, v, a

    return JointMotion.analytic(f, LEG_JOINTS, 0.0, span)


def drop_then_rise(depth=0.2, t_bottom=0.1, rise=0.6, t_top=0.25, span=0.3, q_ref=1.6,
                   t_drop=0.0):
    """A countermovement down by ``depth`` from t_drop to t_bottom, then an extension up by
    ``rise`` to t_top."""
    return tmt_only(lambda t: add(quintic(t, t_drop, t_bottom, -depth),
                                  quintic(t, t_bottom, t_top, rise)), span, q_ref)


@pytest.fixture(scope="module")
def bird():
    return load_bird("guinea_fowl", "ground", wings=False)


def vertical_jump(bird, tmt_offset, *, x_g=0.02, rise_m=0.09, rise_s=0.12, profile=halfcos,
                  span=0.2, q_tmt=2.0, pitch=0.65, hip_y0=0.165):
    """A jump whose hip rises vertically (``profile`` over [0, rise_s]) with the body pitch
    fixed and the CoG at x = ``x_g`` over the foot, the TMT held at ``q_tmt`` (inverse
    kinematics of the guinea fowl's leg, splined); then ``tmt_offset(t)`` -> (e, e', e'')
    is added to q_tmt, which rotates the whole jump rigidly about the TMT joint."""
    m = bird.morphology
    l_tmt, l_tib, l_fem = m.tarsometatarsus_m, m.tibiotarsus_m, m.femur_m
    cx, cy = m.cog_from_hip_m
    t = np.linspace(0.0, span, 801)
    ankle = l_tmt * np.array([math.cos(q_tmt), math.sin(q_tmt)])
    hip_x = x_g - (math.cos(pitch) * cx - math.sin(pitch) * cy)
    hip_y = hip_y0 + profile(t, 0.0, rise_s, rise_m)[0]
    dx, dy = hip_x - ankle[0], hip_y - ankle[1]
    dist = np.hypot(dx, dy)
    phi_tib = np.arctan2(dy, dx) - np.arccos((l_tib**2 + dist**2 - l_fem**2)
                                             / (2 * l_tib * dist))
    knee = ankle[:, None] + l_tib * np.stack([np.cos(phi_tib), np.sin(phi_tib)])
    phi_fem = np.arctan2(hip_y - knee[1], hip_x - knee[0])
    q = np.stack([np.full_like(t, q_tmt), phi_tib - q_tmt, phi_fem - phi_tib,
                  pitch - phi_fem], axis=1)
    base = JointMotion.cubic_spline(t, q, LEG_JOINTS)

    def f(tt):
        qq, vv, aa = (x.copy() for x in base.evaluate(tt))
        e, de, dde = tmt_offset(tt)
        qq[:, 0] += e
        vv[:, 0] = de
        aa[:, 0] = dde
        return qq, vv, aa

    return JointMotion.analytic(f, LEG_JOINTS, 0.0, span)


ADAPTIVE = SimulationSettings(integrator="adaptive")


def tmt(motion, t):
    q, v, a = motion.evaluate(np.atleast_1d(np.asarray(t, dtype=float)))
    return q[:, 0], v[:, 0], a[:, 0]


# ---------------------------------------------------------------------------------------
# Phases
# ---------------------------------------------------------------------------------------

def test_phases_of_a_drop_then_rise():
    m = drop_then_rise(depth=0.2, t_bottom=0.1, rise=0.6, t_top=0.25)
    ph = mod.tmt_phases(m)
    assert ph.extension_sign == 1
    assert ph.extension_start_s == pytest.approx(0.1, abs=1e-9)
    assert ph.extension_end_s == pytest.approx(0.25, abs=1e-4)  # grid-resolved end (held)
    assert ph.extension_range_rad == pytest.approx(0.6, abs=1e-9)
    assert ph.drop_start_s == 0.0 and ph.drop_reference_rad == pytest.approx(1.6)
    assert ph.drop_depth_rad == pytest.approx(0.2, abs=1e-9)
    # t_b: quintic(x) * 0.6 = 0.2 -> S(x) = 1/3, solved independently.
    from scipy.optimize import brentq
    x = brentq(lambda x: x**3 * (10 - 15 * x + 6 * x * x) - 1 / 3, 0, 1, xtol=1e-14)
    assert ph.drop_end_s == pytest.approx(0.1 + 0.15 * x, abs=1e-9)
    d = ph.to_dict()
    json.dumps(d)
    assert d["drop_depth_deg"] == pytest.approx(math.degrees(0.2))


def test_phases_of_a_falling_extension_and_wiggles():
    # Sign-agnostic: a rise then a larger fall; a 0.3 deg ripple is below the hysteresis.
    ripple = 0.5 * math.radians(0.3)

    def prof(t):
        e = add(quintic(t, 0.0, 0.08, 0.15), quintic(t, 0.08, 0.22, -0.5))
        w = 2 * math.pi * 60
        return (e[0] + ripple * np.sin(w * t), e[1] + ripple * w * np.cos(w * t),
                e[2] - ripple * w * w * np.sin(w * t))

    m = tmt_only(prof)
    ph = mod.tmt_phases(m)
    assert ph.extension_sign == -1
    # The turning point is the curve's true maximum (the ripple moves it off 0.08 s).
    t = np.linspace(0, 0.3, 300_001)
    assert ph.extension_start_s == pytest.approx(t[np.argmax(tmt(m, t)[0])], abs=2e-6)
    assert abs(tmt(m, ph.extension_start_s)[1][0]) < 1e-9
    assert ph.extension_start_s == pytest.approx(0.08, abs=0.01)
    assert ph.drop_depth_rad == pytest.approx(0.15, abs=2 * ripple)
    # Without a countermovement there is no drop: the synthetic trial extends from t = 0.
    syn = mod.tmt_phases(synthetic_motion("ground"))
    assert not syn.has_drop and syn.extension_start_s == 0.0 and syn.extension_sign == -1


# ---------------------------------------------------------------------------------------
# The modifications as kinematics
# ---------------------------------------------------------------------------------------

def _fd_check(motion, times, h=1e-6):
    q, v, a = motion.evaluate(times)
    qp, vp, _ = motion.evaluate(times + h)
    qm, vm, _ = motion.evaluate(times - h)
    # Central differences: error ~ h^2 q''' / 6 plus rounding ~ eps q / h.
    np.testing.assert_allclose((qp - qm) / (2 * h), v, rtol=0, atol=2e-6 * (1 + np.abs(v).max()))
    np.testing.assert_allclose((vp - vm) / (2 * h), a, rtol=0, atol=2e-5 * (1 + np.abs(a).max()))


@pytest.mark.parametrize("which", ["rate", "drop"])
def test_velocity_and_acceleration_are_exact_derivatives(which):
    m = drop_then_rise(t_drop=0.03)
    mm = mod.scale_tmt_rate(m, 1.3) if which == "rate" else mod.deepen_tmt_drop(m, 1.7)
    rng = np.random.default_rng(7)
    _fd_check(mm, np.sort(rng.uniform(1e-3, 0.299, 200)))
    # C2 at the joins of the blends: a is continuous (jump -> 0 as the gap shrinks).
    ph = mod.tmt_phases(m)
    joins = ([ph.extension_start_s, ph.extension_start_s + 0.2 * 0.15] if which == "rate"
             else [ph.drop_start_s, ph.extension_start_s, ph.drop_end_s])
    assert ph.drop_start_s == pytest.approx(0.03, abs=2e-4)
    for tj in joins:
        jumps = [abs(np.diff(tmt(mm, [tj - eps, tj + eps])[2])[0]) for eps in (1e-5, 1e-7)]
        # A kink in v would leave a finite jump in a; here it shrinks with the gap (finite
        # jerk), 100-fold for a 100-fold smaller gap.
        assert jumps[1] < 0.03 * jumps[0] + 1e-9


def test_factor_one_is_identity_and_continuous():
    m = drop_then_rise()
    assert mod.scale_tmt_rate(m, 1.0) is m and mod.deepen_tmt_drop(m, 1) is m
    t = np.linspace(0, 0.3, 301)
    for fn in (mod.scale_tmt_rate, mod.deepen_tmt_drop):
        near = fn(m, 1.0 + 1e-9)
        for x, y in zip(near.evaluate(t), m.evaluate(t), strict=True):
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-6)


def test_rate_scaling_defining_properties():
    m = drop_then_rise()  # extension leg [0.1, 0.25], blend over 0.03 s
    f = 1.4
    mm = mod.scale_tmt_rate(m, f)
    t_before = np.linspace(0, 0.1, 50)
    t_after = np.linspace(0.1 + 0.03 + 1e-9, 0.3, 80)
    q0 = float(tmt(m, 0.1)[0][0])
    for x, y in zip(mm.evaluate(t_before), m.evaluate(t_before), strict=True):
        np.testing.assert_array_equal(x, y)
    q, v, a = tmt(m, t_after)
    qn, vn, an = tmt(mm, t_after)
    np.testing.assert_allclose(vn, f * v, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(an, f * a, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(qn, q0 + f * (q - q0), rtol=0, atol=1e-12)
    # The final angle changes by (f - 1) times the extension's excursion.
    assert qn[-1] - q[-1] == pytest.approx((f - 1) * (q[-1] - q0), abs=1e-12)
    # Other joints untouched, also with wings in the motion.
    syn = synthetic_motion("ground")
    s2 = mod.scale_tmt_rate(syn, 1.3)
    tt = np.linspace(0, 0.25, 101)
    for x, y in zip(s2.evaluate(tt), syn.evaluate(tt), strict=True):
        np.testing.assert_array_equal(x[:, 1:], y[:, 1:])
    assert s2.joint_names == syn.joint_names and s2.units == syn.units


def test_drop_deepening_defining_properties():
    m = drop_then_rise(depth=0.2)
    ph = mod.tmt_phases(m)
    for f in (0.5, 1.5, 2.5):
        mm = mod.deepen_tmt_drop(m, f)
        bottom = float(tmt(mm, ph.extension_start_s)[0][0])
        assert ph.drop_reference_rad - bottom == pytest.approx(f * 0.2, abs=1e-12)
        t = np.linspace(0, 0.3, 3001)
        q, qn = tmt(m, t)[0], tmt(mm, t)[0]
        d, dn = q - ph.drop_reference_rad, qn - ph.drop_reference_rad
        # Same side of q_ref everywhere (so the same crossings), at most f times deeper.
        assert np.all(np.sign(dn) == np.sign(np.round(d, 14)))
        outside = (t >= ph.drop_end_s) | (t <= ph.drop_start_s)
        np.testing.assert_array_equal(qn[outside], q[outside])
        ph2 = mod.tmt_phases(mm)
        assert ph2.drop_end_s == pytest.approx(ph.drop_end_s, abs=1e-9)
        if f > 1:  # deeper: the bottom stays the deepest point (shallower: it may move)
            assert ph.drop_reference_rad - qn.min() == pytest.approx(f * 0.2, abs=1e-12)
            assert ph2.extension_start_s == pytest.approx(ph.extension_start_s, abs=1e-6)


def test_joint_limits_and_the_reported_largest_factor():
    m = drop_then_rise(rise=0.6)  # q from 1.6 - 0.2 = 1.4 up to 2.0 at the end
    with pytest.raises(InputError) as err:
        mod.scale_tmt_rate(m, 4.0)  # 1.4 + 4 * 0.6 = 3.8 > pi
    assert err.value.field == "tmt" and err.value.value > math.pi
    text = str(err.value)
    largest = float(text.rsplit("is ", 1)[1])
    exact = (math.pi - 1.4) / 0.6
    assert exact - 1e-3 <= largest <= exact
    mod.scale_tmt_rate(m, largest)  # the quoted factor is accepted, a little more is not
    with pytest.raises(InputError):
        mod.scale_tmt_rate(m, exact * 1.001)
    # Drop: 1.6 - f * 0.2 < 0 needs f > 8; custom limits tighten it.
    with pytest.raises(InputError, match="largest factor within them is 1.5"):
        mod.deepen_tmt_drop(m, 3.0, limits={"tmt": (1.3, 3.0)})
    mod.deepen_tmt_drop(m, 1.45, limits={"tmt": (1.3, 3.0)})
    # A factor below 1 stays between the motion and its reference level: only a motion
    # already outside the limits fails, and the message says so.
    mod.scale_tmt_rate(m, 0.1, limits={"tmt": (1.39, 2.01)})
    with pytest.raises(InputError, match="already outside"):
        mod.scale_tmt_rate(m, 0.5, limits={"tmt": (1.5, 3.0)})


def test_bad_inputs():
    m = drop_then_rise()
    for bad in (0.0, -1.0, float("nan"), True, "2"):
        with pytest.raises(InputError):
            mod.scale_tmt_rate(m, bad)
        with pytest.raises(InputError):
            mod.deepen_tmt_drop(m, bad)
    with pytest.raises(InputError):
        mod.scale_tmt_rate(m, 1.2, blend_fraction=0.0)
    no_tmt = JointMotion.analytic(lambda t: (np.zeros((t.size, 1)),) * 3, ("knee",), 0, 1)
    with pytest.raises(UnknownNameError):
        mod.scale_tmt_rate(no_tmt, 1.2)
    with pytest.raises(InputError, match="no early drop"):
        mod.deepen_tmt_drop(synthetic_motion("ground"), 1.5)
    with pytest.raises(InputError, match="moves less"):
        mod.scale_tmt_rate(tmt_only(lambda t: (0 * t, 0 * t, 0 * t)), 1.2)


def test_minus_g_time_and_impulse_cop():
    t = np.linspace(0, 0.2, 201)
    ay = 10.0 - 200.0 * t  # linear: interpolation is exact
    assert mod.minus_g_time(t, ay) == pytest.approx((10.0 + G) / 200.0, abs=1e-12)
    # Only a fall to -g counts: a stretch already below -g at the start is skipped.
    assert mod.minus_g_time(t, ay, t_from=0.15) is None
    ay2 = np.where(t < 0.05, -20.0, 10.0 - 200.0 * (t - 0.05))
    assert mod.minus_g_time(t, ay2) == pytest.approx(0.05 + (10.0 + G) / 200.0, abs=1e-12)
    assert mod.minus_g_time(t, np.full_like(t, -5.0)) is None
    fy = 20.0 + 5.0 * np.sin(30 * t)
    assert mod.impulse_cop(t, fy, 0.03 * fy, 0.0, 0.2) == pytest.approx(0.03, abs=1e-12)
    assert mod.impulse_cop(t, fy, fy, 0.5, 0.6) is None


# ---------------------------------------------------------------------------------------
# Physics: rigid rotation about the TMT joint, the rate mechanism
# ---------------------------------------------------------------------------------------

def rate_case(bird):
    """TMT held until 0.066 s, then rising anticlockwise (half-cosine, 0.3 rad over 0.1 s),
    CoG 2 cm ahead of the TMT joint; the unmodified flat-foot -g instant is ~0.075 s."""
    return vertical_jump(bird, lambda t: halfcos(t, 0.066, 0.166, 0.3))


def test_modified_com_is_rigid_rotation_about_tmt_joint(bird):
    m = rate_case(bird)
    step = 2e-5
    base = mod.flat_foot_prediction(bird, m, t_end_s=0.12, step_s=step)
    for f in (1.25, 1.5):
        mm = mod.scale_tmt_rate(m, f)
        pred = mod.flat_foot_prediction(bird, mm, t_end_s=0.12, step_s=step)
        delta = tmt(mm, pred.t)[0] - tmt(m, pred.t)[0]
        c, s = np.cos(delta), np.sin(delta)
        g0 = base.com_position_world
        rotated = np.stack([c * g0[:, 0] - s * g0[:, 1], s * g0[:, 0] + c * g0[:, 1]], 1)
        np.testing.assert_allclose(pred.com_position_world, rotated, rtol=0, atol=1e-12)
        # a from inverse dynamics (Newton on the support force) vs differentiating the
        # rotated path twice, away from the steps in acceleration (half-cosine onset of
        # the TMT at 0.066 s, hip stop at 0.12 s) and in jerk (end of the C2 blend).
        acc_fd = np.gradient(np.gradient(rotated, step, axis=0), step, axis=0)
        ph = mod.tmt_phases(m)
        blend_end = ph.extension_start_s + mod.DEFAULT_BLEND_FRACTION * (
            ph.extension_end_s - ph.extension_start_s)
        ok = (pred.t > 5 * step) & (pred.t < 0.11)  # the splined hip stop smears over knots
        for tk in (0.066, blend_end):
            ok &= np.abs(pred.t - tk) > 5 * step
        # Central differences err by h^2/12 times the 4th derivative, large in the blend.
        np.testing.assert_allclose(pred.com_acceleration_world[ok], acc_fd[ok], rtol=2e-4,
                                   atol=1e-3)


def test_faster_tmt_delays_minus_g_and_toe_off(bird):
    m = rate_case(bird)
    factors = (1.0, 1.2, 1.4)
    preds, take_off, lift_off = [], [], []
    for f in factors:
        mm = mod.scale_tmt_rate(m, f)
        preds.append(mod.flat_foot_prediction(bird, mm, t_end_s=0.12))
        res = mod.case_row(bird, mm, "firm", ADAPTIVE)
        take_off.append(res["take_off_time_s"])
        lift_off.append(res["minus_g_time_s"])
    # The premise (certain by construction): before the -g instant the faster TMT only
    # adds vertical acceleration.
    t_cross = [p.minus_g_time_s for p in preds]
    for lo, hi in zip(preds[:-1], preds[1:], strict=True):
        sel = lo.t <= min(t_cross)
        assert np.all(hi.com_acceleration_world[sel, 1] >= lo.com_acceleration_world[sel, 1]
                      - 1e-9)
    # Delays must exceed numerical noise by far: event location 1e-10 s, adaptive rtol 1e-7.
    assert np.all(np.diff(t_cross) > 1e-5)
    assert np.all(np.diff(take_off) > 1e-5)
    assert np.all(np.diff(lift_off) > 1e-5)
    # With no stutter the first lift-off is the take-off.
    assert lift_off == pytest.approx(take_off, abs=1e-12)


def test_synthetic_trial_shows_the_opposite_sign(bird):
    # Its TMT rotates clockwise from t = 0 with G ahead of the joint: x_G Delta'' < 0 and
    # -y_G Delta'^2 < 0 during the accelerating half (to 0.075 s), so a faster TMT brings
    # the flat-foot -g instant forward; the simulation (foot rocking back onto the rear
    # toe) moves take-off earlier too, by less.
    syn = synthetic_motion("ground")
    t_cross, take_off = [], []
    for f in (1.0, 1.2, 1.4):
        mm = mod.scale_tmt_rate(syn, f)
        t_cross.append(mod.flat_foot_prediction(bird, mm, t_end_s=0.1).minus_g_time_s)
        take_off.append(mod.case_row(bird, mm, "firm", ADAPTIVE)["take_off_time_s"])
    assert max(t_cross) < 0.075
    assert np.all(np.diff(t_cross) < -1e-5)
    assert np.all(np.diff(take_off) < 0)


# ---------------------------------------------------------------------------------------
# Physics: the drop and the early CoP
# ---------------------------------------------------------------------------------------

def gentle_drop_case(bird, sign=+1):
    """Slow jump (hip rises 5 cm over 0.6 s) with a TMT countermovement of 0.03 rad over
    0.25 s, anticlockwise for sign = +1, then an opposite extension of 0.05 rad over 0.3 s:
    accelerations small enough that the flat-foot CoP stays on the foot."""
    return vertical_jump(bird, lambda t: add(quintic(t, 0.0, 0.25, sign * 0.03),
                                             quintic(t, 0.25, 0.55, -sign * 0.05)),
                         rise_m=0.05, rise_s=0.6, profile=quintic, span=0.7)


def com_velocity(bird, motion, t):
    """Whole-body CoM velocity [m/s] with the foot at rest at the origin (Pinocchio)."""
    q, v, _ = motion.evaluate(np.array([t]))
    x = bird.configuration(q[0, :4])
    xd = np.zeros(bird.model.nv)
    xd[3:] = v[0, :4]
    pin.centerOfMass(bird.model, bird.data, x, xd)
    return bird.data.vcom[0][:2].copy()


@pytest.mark.parametrize("sign", [+1, -1])
def test_drop_shifts_impulse_cop_by_the_static_com_shift(bird, sign):
    m = gentle_drop_case(bird, sign)
    ph = mod.tmt_phases(m)
    assert ph.extension_sign == -sign and ph.drop_start_s == 0.0
    t_a, t0 = ph.drop_start_s, ph.extension_start_s
    step = 1e-4
    base = mod.flat_foot_prediction(bird, m, t_end_s=0.5, step_s=step)
    sel = (base.t >= t_a) & (base.t <= t0)
    t_w = base.t[sel][-1]  # the window as sampled ends within one step of t0
    impulse_m = trapezoid(base.moment_origin[sel], base.t[sel])
    impulse_f = trapezoid(base.force_world[sel, 1], base.t[sel])
    mass = bird.total_mass_kg
    cops = [base.impulse_cop(t_a, t0)]
    for f in (1.4, 2.0):
        mm = mod.deepen_tmt_drop(m, f)
        pred = mod.flat_foot_prediction(bird, mm, t_end_s=0.5, step_s=step)
        delta = tmt(mm, pred.t)[0] - tmt(m, pred.t)[0]
        g0 = base.com_position_world
        dx = np.cos(delta) * g0[:, 0] - np.sin(delta) * g0[:, 1] - g0[:, 0]
        # Closed form: the moment impulse gains m g int(dx_G); the vertical impulse gains
        # m times the change of the CoM's vertical velocity at the window's end (rotated
        # by Delta there, the rotation itself being at rest).
        d_end = float(tmt(mm, t_w)[0][0] - tmt(m, t_w)[0][0])
        vel = com_velocity(bird, m, t_w)
        dvy = math.sin(d_end) * vel[0] + (math.cos(d_end) - 1) * vel[1]
        expected = ((impulse_m + mass * G * trapezoid(dx[sel], pred.t[sel]))
                    / (impulse_f + mass * dvy))
        cops.append(pred.impulse_cop(t_a, t0))
        # Up to the trapezoidal rule and the window ending one grid step short of t0,
        # where the modification's rate is O(step): ~1e-7 m here.
        assert cops[-1] == pytest.approx(expected, abs=1e-6)
        assert abs(cops[-1] - cops[0]) > 3e-4  # a real effect, hundreds of times the tolerance
    # Anticlockwise countermovement: G rotates back, so the early CoP moves back.
    diffs = np.diff(cops)
    assert np.all(diffs < 0) if sign > 0 else np.all(diffs > 0)


def test_deeper_anticlockwise_drop_moves_simulated_cop_back(bird):
    m = gentle_drop_case(bird, +1)
    ph = mod.tmt_phases(m)
    win = (ph.drop_start_s, ph.extension_start_s)
    settings = SimulationSettings(integrator="adaptive", t_end_s=ph.drop_end_s + 0.02)
    sim_cop, pred_cop = [], []
    for f in (1.0, 1.2, 1.4):
        mm = mod.deepen_tmt_drop(m, f)
        pred = mod.flat_foot_prediction(bird, mm, t_end_s=0.5)
        inside = (pred.t >= win[0]) & (pred.t <= win[1])
        # Premise: the flat-foot CoP stays on the foot, so both toes stay loaded.
        assert np.all((pred.cop_x[inside] > pred.rear_toe_x_m)
                      & (pred.cop_x[inside] < pred.front_toe_x_m))
        row = mod.case_row(bird, mm, "firm", settings, early_phase_s=win)
        sim_cop.append(row["early_cop_m"])
        pred_cop.append(row["predicted_early_cop_m"])
        assert row["first_tipping_time_s"] is None
    assert np.all(np.diff(pred_cop) < 0)
    assert np.all(np.diff(sim_cop) < 0)
    # The compliant, slightly rocking foot follows the rigid-foot identity in size too:
    # within a factor 3 (measured: 1.5 times it), and within 2 mm in value.
    ratio = np.diff(sim_cop) / np.diff(pred_cop)
    assert np.all((ratio > 1 / 3) & (ratio < 3))
    np.testing.assert_allclose(sim_cop, pred_cop, atol=2e-3)


# ---------------------------------------------------------------------------------------
# The study
# ---------------------------------------------------------------------------------------

def test_modulation_study_is_json_ready(bird):
    m = gentle_drop_case(bird, +1)
    settings = SimulationSettings(integrator="adaptive", t_end_s=0.45)
    out = mod.modulation_study(m, bird, "firm", rate_factors=(1.0, 1.3, 50.0),
                               drop_factors=(1.0, 1.3), settings=settings)
    text = json.dumps(out, allow_nan=False)
    back = json.loads(text)
    assert [r["factor"] for r in back["tmt_rate_scale"]] == [1.0, 1.3, 50.0]
    assert "error" in back["tmt_rate_scale"][2]  # beyond the joint limits: recorded
    assert back["trends"]["toe_off_later_with_rate"] is None
    rows = back["tmt_drop_scale"]
    assert rows[1]["early_cop_m"] < rows[0]["early_cop_m"]
    assert back["trends"]["cop_back_with_drop"] is True
    assert back["early_phase_s"] == pytest.approx([0.0, mod.tmt_phases(m).extension_start_s])
    for row in rows:
        assert set(row) >= {"take_off_time_s", "minus_g_time_s", "predicted_minus_g_time_s",
                            "tipping_time_s", "early_cop_m", "predicted_early_cop_m"}


def test_sweep_parameters_call_these_functions():
    from avianid.studies.sweep import PARAMETERS, _resolve_hook

    assert _resolve_hook(PARAMETERS["tmt_rate_scale"].requires) is mod.scale_tmt_rate
    assert _resolve_hook(PARAMETERS["tmt_drop_scale"].requires) is mod.deepen_tmt_drop


@pytest.mark.parametrize("name, key", [("tmt_rate", "tmt_rate_scale"),
                                       ("tmt_drop", "tmt_drop_scale")])
def test_bundled_sweep_specs(name, key):
    from avianid.studies.sweep import load_spec

    spec = load_spec(name)
    assert spec.job == "ground" and spec.swept == (key,)
    assert [c.params[key] for c in spec.cases][0] == 1.0


def test_tipping_trend_counts_no_tip_as_later_and_needs_a_real_delay():
    from avianid.studies.modulation import _later_or_never

    def rows(*times):
        return [{"first_tipping_time_s": t} for t in times]

    assert _later_or_never(rows(0.045, None, None)) is True  # deeper drops: no tip at all
    assert _later_or_never(rows(0.045, 0.05, 0.06)) is True
    assert _later_or_never(rows(0.05, 0.045, None)) is False  # earlier at one step
    assert _later_or_never(rows(None, None)) is False  # never tips: nothing delayed
    assert _later_or_never(rows(0.05, 0.05)) is False
    assert _later_or_never([None]) is None  # a failed case
