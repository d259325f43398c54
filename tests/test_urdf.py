"""Every committed URDF: loads in Pinocchio and yourdfpy, masses and inertias valid, current."""

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from avianid.model import COMMITTED_VARIANTS, URDF_DIR, load_species, urdf_path, urdf_string

from .conftest import SPECIES

CASES = [(s, v) for s in SPECIES for v in COMMITTED_VARIANTS]


def test_urdf_dir_has_exactly_the_committed_variants():
    expected = {urdf_path(s, v).name for s, v in CASES}
    assert {p.name for p in URDF_DIR.glob("*.urdf")} == expected


@pytest.mark.parametrize("species,variant", CASES, ids=lambda x: getattr(x, "suffix", x) or "default")
def test_committed_urdf_is_current(species, variant):
    path = urdf_path(species, variant)
    assert path.read_text() == urdf_string(load_species(species), variant), (
        f"{path} is stale: run `avianid build-urdf --in-package`")


@pytest.mark.parametrize("species,variant", CASES, ids=lambda x: getattr(x, "suffix", x) or "default")
def test_urdf_loads_and_is_physical(species, variant):
    path = urdf_path(species, variant)
    ydu = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True)
    model = pin.buildModelFromUrdf(str(path))
    mass = load_species(species).mass_kg
    # Pinocchio and yourdfpy see the same total mass, equal to the species mass.
    m_pin = sum(I.mass for I in model.inertias)
    m_yd = sum(lk.inertial.mass for lk in ydu.robot.links if lk.inertial is not None)
    assert m_pin == pytest.approx(mass, rel=1e-12)
    assert m_yd == pytest.approx(mass, rel=1e-12)
    for lk in ydu.robot.links:
        if lk.inertial is None:
            continue
        assert lk.inertial.mass >= 0
        d = np.linalg.eigvalsh(lk.inertial.inertia)
        assert np.all(d >= 0)
        assert d[0] + d[1] >= d[2] * (1 - 1e-12), lk.name  # triangle inequality
    # Joint set and counts
    names = [j.name for j in ydu.robot.joints if j.type == "revolute"]
    assert names[:4] == ["tmt", "ankle", "knee", "hip"]
    assert len(names) == (16 if variant.wings else 4)
    for frame in ("rear_toe", "front_toe", "perch_contact", "body_cog"):
        assert model.existFrame(frame)
    for lk in ydu.robot.links:  # every massive link is drawable
        if lk.inertial is not None and lk.inertial.mass > 0:
            assert lk.visuals, lk.name
