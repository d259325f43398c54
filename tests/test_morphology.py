import math
import re
from pathlib import Path

import pytest

from avianid.errors import MorphologyError, UnknownNameError
from avianid.model import available_species, load_species, morphology_from_toml

from .conftest import SPECIES


def test_bundled_species_present():
    assert set(SPECIES) <= set(available_species())


@pytest.mark.parametrize("name,mass", [("guinea_fowl", 1.42), ("diamond_dove", 0.052)])
def test_species_masses_and_derived(name, mass):
    m = load_species(name)
    assert m.mass_kg == mass
    # L_max is the four segments femur + tibiotarsus + tarsometatarsus + front toe.
    assert math.isclose(m.leg_length_max_m,
                        m.femur_m + m.tibiotarsus_m + m.tarsometatarsus_m + m.front_toe_x_m)
    a, b = m.body_semi_axes_m
    assert math.isclose(math.pi * b * b, 0.00813 * mass**0.666, rel_tol=1e-12)
    assert math.isclose(a / b, 2.0)
    # van den Berg & Rayner wing allometry
    assert math.isclose(m.wing_mass_kg, 0.0706 * mass**1.098, rel_tol=1e-12)
    assert math.isclose(sum(m.wing_segment_lengths_m), m.wing_length_m, rel_tol=1e-12)


def test_every_number_has_a_source():
    for name in SPECIES:
        m = load_species(name)
        assert len(m.sources) == 25
        assert all(s.strip() for s in m.sources.values())


def _write_variant(tmp_path: Path, edit) -> Path:
    text = Path(load_species("diamond_dove").path).read_text()
    text = edit(text)
    p = tmp_path / "bird.toml"
    p.write_text(text)
    return p


def test_negative_length_names_field_and_file(tmp_path):
    p = _write_variant(tmp_path, lambda t: re.sub(r"femur = \{ value = 0.020", "femur = { value = -0.020", t,
                                                  count=1))
    with pytest.raises(MorphologyError) as e:
        morphology_from_toml(p)
    assert "leg.femur" in str(e.value) and str(p) in str(e.value) and "> 0" in str(e.value)


def test_missing_field(tmp_path):
    p = _write_variant(tmp_path, lambda t: re.sub(r"\ntibiotarsus = \{[^\n]*\n", "\n", t, count=1))
    with pytest.raises(MorphologyError, match=r"leg.tibiotarsus.*missing"):
        morphology_from_toml(p)


def test_mass_fractions_over_one(tmp_path):
    p = _write_variant(tmp_path, lambda t: t.replace('[leg_masses]\nfemur = { value = 0.040',
                                                      '[leg_masses]\nfemur = { value = 0.95'))
    with pytest.raises(MorphologyError, match=r"\[leg_masses\] femur"):
        morphology_from_toml(p)


def test_wrong_unit(tmp_path):
    p = _write_variant(tmp_path, lambda t: t.replace('value = 0.052, unit = "kg"',
                                                      'value = 52, unit = "g"'))
    with pytest.raises(MorphologyError, match=r"mass.total.*unit must be 'kg'"):
        morphology_from_toml(p)


def test_missing_source(tmp_path):
    p = _write_variant(tmp_path, lambda t: re.sub(r'(slenderness = \{[^}]*source = )"[^"]*"', r'\1""', t))
    with pytest.raises(MorphologyError, match=r"body.slenderness.*source"):
        morphology_from_toml(p)


def test_unknown_species_lists_valid():
    with pytest.raises(UnknownNameError) as e:
        load_species("nope")
    assert "guinea_fowl" in str(e.value) and "diamond_dove" in str(e.value)


def test_user_species_file_loads(tmp_path):
    p = _write_variant(tmp_path, lambda t: t.replace('name = "diamond_dove"', 'name = "my_dove"'))
    m = load_species(p)
    assert m.name == "my_dove" and m.path == str(p)
