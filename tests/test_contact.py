"""Tests of the toe contact laws (avianid.dynamics.contact)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from avianid.dynamics import (
    STIFFNESS_PRESETS_N_PER_M,
    ContactLaw,
    SpringDamperContact,
    contact_stiffness,
)
from avianid.dynamics.contact import critical_damping, forces_on_floats
from avianid.errors import InputError, UnknownNameError


def test_presets_are_the_papers_values():
    assert contact_stiffness("soft") == 2e3
    assert contact_stiffness("firm") == 4e4
    assert contact_stiffness("HARD") == 8e4
    assert contact_stiffness(12345.0) == 12345.0
    assert contact_stiffness("2.5e4") == 2.5e4


def test_unknown_preset_lists_the_valid_ones():
    with pytest.raises(UnknownNameError) as err:
        contact_stiffness("squishy")
    for name in STIFFNESS_PRESETS_N_PER_M:
        assert name in str(err.value)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), None])
def test_bad_stiffness_is_rejected(bad):
    with pytest.raises(InputError):
        contact_stiffness(bad)
    with pytest.raises(InputError):
        SpringDamperContact(stiffness_n_per_m=bad)


def test_bad_damping_is_rejected():
    with pytest.raises(InputError, match="damping_n_s_per_m"):
        SpringDamperContact(damping_n_s_per_m=-1.0)
    with pytest.raises(InputError, match="tangential_damping_n_s_per_m"):
        SpringDamperContact(tangential_damping_n_s_per_m=float("nan"))


def test_critical_damping_resolves_with_mass_per_contact():
    law = SpringDamperContact(stiffness_n_per_m=4e4).resolved(total_mass_kg=1.42, n_contacts=2)
    assert law.damping_n_s_per_m == pytest.approx(2.0 * math.sqrt(4e4 * 0.71), rel=1e-12)
    # an explicit damping is kept
    fixed = SpringDamperContact(damping_n_s_per_m=10.0).resolved(1.0, 2)
    assert fixed.damping_n_s_per_m == 10.0
    assert isinstance(law, ContactLaw)


def test_critical_damping_gives_a_critically_damped_oscillator():
    # x'' = -(k x + c x') / m with c = 2 sqrt(k m): x(t) = (1 + w t) e^{-w t} from x(0) = 1,
    # x'(0) = 0, which never crosses zero; any less damping overshoots.
    k, m = 4e4, 0.5
    c = critical_damping(k, m)
    w = math.sqrt(k / m)
    assert c == pytest.approx(2 * m * w)
    t = np.linspace(0, 10 / w, 2001)
    x = (1 + w * t) * np.exp(-w * t)
    xd = -w * w * t * np.exp(-w * t)
    xdd = w**3 * t * np.exp(-w * t) - w * w * np.exp(-w * t)
    np.testing.assert_allclose(m * xdd, -(k * x + c * xd), atol=1e-9 * k)


def test_normal_force_is_unilateral_and_never_pulls():
    law = SpringDamperContact(
        stiffness_n_per_m=1000.0, damping_n_s_per_m=10.0, tangential_damping_n_s_per_m=100.0
    )
    # penetrating, approaching: spring + damper
    f_t, f_n = law.forces(0.01, 0.5, 0.2)
    assert f_n == pytest.approx(1000 * 0.01 + 10 * 0.5)
    assert f_t == pytest.approx(-100 * 0.2)
    # penetrating but separating fast: the damper would pull -> zero, friction still acts
    f_t, f_n = law.forces(0.001, -1.0, 0.2)
    assert f_n == 0.0
    assert f_t == pytest.approx(-20.0)
    # above the ground: nothing, whatever the velocity
    f_t, f_n = law.forces(-0.001, 5.0, 3.0)
    assert f_n == 0.0 and f_t == 0.0


def test_forces_work_elementwise_on_arrays_like_on_floats():
    law = SpringDamperContact(stiffness_n_per_m=4e4).resolved(1.0, 2)
    rng = np.random.default_rng(1)
    d = rng.normal(scale=1e-3, size=50)
    dd = rng.normal(scale=0.1, size=50)
    vt = rng.normal(scale=0.1, size=50)
    f_t, f_n = law.forces(d, dd, vt)
    for i in range(50):
        ft_i, fn_i = law.forces(float(d[i]), float(dd[i]), float(vt[i]))
        assert f_t[i] == pytest.approx(ft_i, abs=1e-12)
        assert f_n[i] == pytest.approx(fn_i, abs=1e-12)
    assert np.all(f_n >= 0)
    assert np.all(f_n[d <= 0] == 0) and np.all(f_t[d <= 0] == 0)


def test_unresolved_damping_is_an_error_not_zero():
    with pytest.raises(InputError, match="resolved"):
        SpringDamperContact().forces(0.01, 0.0, 0.0)
    with pytest.raises(InputError, match="resolved"):
        SpringDamperContact().float_forces(0.01, 0.0, 0.0)


def _bits(x: float) -> str:
    return "nan" if math.isnan(x) else float(x).hex() + ("-" if math.copysign(1.0, x) < 0 else "+")


@pytest.mark.parametrize("friction", ["paper", "loaded", "coulomb"])
def test_the_float_kernel_equals_the_masked_kernel_bit_for_bit(friction):
    """float_forces (branches, for the integrators) gives exactly forces' values (masks):
    signed zeros, infinities and NaN included, on and off every switch."""
    law = SpringDamperContact(4e4, friction=friction, friction_coefficient=0.7).resolved(1.3, 2)
    special = [0.0, -0.0, 1e-3, -1e-3, 5e-7, -5e-7, 0.3, -0.3, 1e-300, -1e-300, math.inf, -math.inf,
               math.nan]
    rng = np.random.default_rng(5)
    random = (rng.uniform(-1, 1, (3000, 3)) * 10.0 ** rng.integers(-6, 1, (3000, 3))).tolist()
    cases = [(a, b, c) for a in special for b in special for c in special] + random
    seen = set()
    for args in cases:
        want = law.forces(*args)
        got = law.float_forces(*args)
        assert [_bits(x) for x in got] == [_bits(float(x)) for x in want], args
        seen.add((got[1] > 0.0, got[0] != 0.0))
    assert len(seen) >= 3  # loaded and not, with and without friction


def test_a_law_without_a_float_kernel_is_called_as_it_is():
    class Custom:
        def forces(self, penetration, penetration_rate, tangential_velocity):
            return 0.0, max(0.0, 1e4 * penetration)

    law = Custom()
    assert forces_on_floats(law) == law.forces
    resolved = SpringDamperContact().resolved(1.0, 2)
    assert forces_on_floats(resolved)(1e-3, 0.0, 0.1) == resolved.forces(1e-3, 0.0, 0.1)


def test_static_penetration_and_energy_are_consistent_with_the_force():
    law = SpringDamperContact(stiffness_n_per_m=2e3).resolved(1.0, 2)
    d = law.static_penetration(7.0)
    assert law.forces(d, 0.0, 0.0)[1] == pytest.approx(7.0, rel=1e-12)
    # the elastic energy is the work of the spring force: dE/d(delta) = k delta at rest
    deltas = np.linspace(0.0, 0.01, 101)
    E = law.elastic_energy(deltas)
    dE = np.gradient(E, deltas)
    np.testing.assert_allclose(dE[1:-1], law.forces(deltas, 0.0, 0.0)[1][1:-1], rtol=1e-6)
    assert law.elastic_energy(-0.01) == 0.0
