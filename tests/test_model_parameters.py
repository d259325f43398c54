"""The Pinocchio models' inertial parameters, recomputed from first principles.

Every number here comes from the species TOML (read with tomllib, not through
:class:`avianid.model.morphology.Morphology`) and the formulas the README and the species
module cite, written out again without the URDF builder:

* body: a solid prolate spheroid whose circular cross-section is the allometric frontal
  area S = A m^B (Pennycuick et al. 1988), so b = sqrt(S / pi), a = slenderness * b;
  I_long = 2/5 m_b b^2, I_transverse = 1/5 m_b (a^2 + b^2), about the CoG;
* wings: m_w = A m^B and l_w = A m^B per wing (van den Berg & Rayner 1995), split into
  humerus, forearm and hand by the length fractions, m_w / 3 each, each a solid cylinder
  of radius 0.05 L with its CoM at mid-length along the span;
* legs: massless (the paper's model) or, with ``massive_legs``, the TOML's mass fractions of
  the total mass, each segment a solid cylinder of radius 0.08 L with its CoM at
  mid-length; the foot a cylinder from the rear to the front toe;
* the body takes the rest of the mass, so the total is the species mass;
* L_max = femur + tibiotarsus + tarsometatarsus + front toe;
* the whole-body CoM in the trial's crouch by planar forward kinematics of the leg chain.

The model's parameters must equal these to 1e-12 (relative for masses and inertias,
metres for positions): a wrong allometry, mass split, inertia formula or joint origin in
the builder fails here, whatever the golden files say.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from avianid.model import load_bird

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
SPECIES_DIR = ROOT / "data" / "species"
TOL = 1e-12

# A species that is neither bundled bird: pigeon-like numbers (assumed, for the test only).
TEST_SPECIES_TOML = """
[species]
name = "test_pigeon"
scientific_name = "Columba testis"
[mass]
total = { value = 0.35, unit = "kg", source = "assumed: test" }
[leg]
femur = { value = 0.042, unit = "m", source = "assumed: test" }
tibiotarsus = { value = 0.061, unit = "m", source = "assumed: test" }
tarsometatarsus = { value = 0.033, unit = "m", source = "assumed: test" }
[foot]
rear_toe_x = { value = -0.017, unit = "m", source = "assumed: test" }
front_toe_x = { value = 0.041, unit = "m", source = "assumed: test" }
[body]
cog_from_hip_x = { value = 0.021, unit = "m", source = "assumed: test" }
cog_from_hip_y = { value = -0.011, unit = "m", source = "assumed: test" }
slenderness = { value = 2.4, unit = "1", source = "assumed: test" }
frontal_area_coefficient = { value = 0.0091, unit = "m2/kg^B", source = "assumed: test" }
frontal_area_exponent = { value = 0.70, unit = "1", source = "assumed: test" }
[wing]
mass_coefficient = { value = 0.065, unit = "kg/kg^B", source = "assumed: test" }
mass_exponent = { value = 1.05, unit = "1", source = "assumed: test" }
length_coefficient = { value = 0.51, unit = "m/kg^B", source = "assumed: test" }
length_exponent = { value = 0.38, unit = "1", source = "assumed: test" }
humerus_fraction = { value = 0.22, unit = "1", source = "assumed: test" }
forearm_fraction = { value = 0.33, unit = "1", source = "assumed: test" }
hand_fraction = { value = 0.45, unit = "1", source = "assumed: test" }
shoulder_from_cog_x = { value = 0.015, unit = "m", source = "assumed: test" }
shoulder_from_cog_y = { value = 0.012, unit = "m", source = "assumed: test" }
shoulder_from_cog_z = { value = 0.019, unit = "m", source = "assumed: test" }
[leg_masses]
femur = { value = 0.07, unit = "1", source = "assumed: test" }
tibiotarsus = { value = 0.04, unit = "1", source = "assumed: test" }
tarsometatarsus = { value = 0.011, unit = "1", source = "assumed: test" }
foot = { value = 0.004, unit = "1", source = "assumed: test" }
"""

# A crouch for the test species (relative coordinates [rad]); the bundled species use the
# first sample of their bundled trial.
TEST_CROUCH = {"tmt": 1.3, "ankle": -2.0, "knee": 2.0, "hip": -1.8}
BUNDLED_TRIALS = {"guinea_fowl": "guinea_fowl_ground", "diamond_dove": "diamond_dove_perch"}


@pytest.fixture(scope="module")
def test_species_path(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("species") / "test_pigeon.toml"
    p.write_text(TEST_SPECIES_TOML, encoding="utf-8")
    return p


def _toml_numbers(path: Path) -> dict[str, float]:
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    return {f"{sec}.{key}": float(entry["value"]) for sec, table in doc.items()
            if sec != "species" for key, entry in table.items()}


def _cylinder(mass: float, length: float, radius: float, axis: int) -> np.ndarray:
    across = mass * (3.0 * radius**2 + length**2) / 12.0
    d = [across] * 3
    d[axis] = 0.5 * mass * radius**2
    return np.diag(d)


def expected_bodies(n: dict[str, float], *, wings: bool, massive_legs: bool,
                    slenderness: float | None = None, cog_shift_m: float = 0.0) -> dict:
    """{joint carrying the body: (mass [kg], CoM in the joint frame [m], inertia about the
    CoM in the joint frame [kg m^2])} from the TOML numbers alone."""
    m = n["mass.total"]
    frac = {k: n[f"leg_masses.{k}"] if massive_legs else 0.0
            for k in ("femur", "tibiotarsus", "tarsometatarsus", "foot")}
    m_wing = n["wing.mass_coefficient"] * m ** n["wing.mass_exponent"] if wings else 0.0
    l_wing = n["wing.length_coefficient"] * m ** n["wing.length_exponent"]
    out = {}
    rear, front = n["foot.rear_toe_x"], n["foot.front_toe_x"]
    foot_len = front - rear
    m_foot = frac["foot"] * m
    out["foot"] = (m_foot, np.array([0.5 * (rear + front), 0, 0]),
                   _cylinder(m_foot, foot_len, 0.08 * foot_len, 0))
    for joint, seg in (("tmt", "tarsometatarsus"), ("ankle", "tibiotarsus"), ("knee", "femur")):
        L, ms = n[f"leg.{seg}"], frac[seg] * m
        out[joint] = (ms, np.array([0.5 * L, 0, 0]), _cylinder(ms, L, 0.08 * L, 0))
    m_body = m - sum(frac.values()) * m - 2.0 * m_wing
    S = n["body.frontal_area_coefficient"] * m ** n["body.frontal_area_exponent"]
    b = math.sqrt(S / math.pi)
    a = (slenderness or n["body.slenderness"]) * b
    out["hip"] = (m_body, np.array([n["body.cog_from_hip_x"] + cog_shift_m, n["body.cog_from_hip_y"], 0]),
                  np.diag([0.4 * m_body * b * b, 0.2 * m_body * (a * a + b * b),
                           0.2 * m_body * (a * a + b * b)]))
    if wings:
        fr = (n["wing.humerus_fraction"], n["wing.forearm_fraction"], n["wing.hand_fraction"])
        for side, z in (("left", 1.0), ("right", -1.0)):
            for joint, f in zip(("shoulder_pitch", "elbow", "wrist_twist"), fr, strict=True):
                L = f * l_wing
                out[f"{side}_{joint}"] = (m_wing / 3.0, np.array([0, 0, z * 0.5 * L]),
                                          _cylinder(m_wing / 3.0, L, 0.05 * L, 2))
    return out


def _species_cases(test_species_path):
    return [(SPECIES_DIR / "guinea_fowl.toml", "guinea_fowl"),
            (SPECIES_DIR / "diamond_dove.toml", "diamond_dove"),
            (test_species_path, str(test_species_path))]


VARIANTS = [
    dict(wings=True, massive_legs=False),
    dict(wings=False, massive_legs=False),
    dict(wings=True, massive_legs=True),
    dict(wings=False, massive_legs=True, slenderness=3.0, cog_shift_m=0.004),
]


def _body_of(model: pin.Model, joint: str) -> pin.Inertia:
    if joint == "foot":  # the root link: the universe of the perch model, the root joint of the ground one
        return model.inertias[1 if model.names[1] == "root_joint" else 0]
    return model.inertias[model.getJointId(joint)]


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda v: "-".join(f"{k}={v[k]}" for k in v))
@pytest.mark.parametrize("kind", ["perch", "ground"])
def test_link_masses_coms_and_inertias_follow_from_the_toml(test_species_path, kind, variant):
    for path, name in _species_cases(test_species_path):
        n = _toml_numbers(path)
        bird = load_bird(name, kind, **variant)
        expected = expected_bodies(n, **variant)
        total = 0.0
        for joint, (mass, com, inertia) in expected.items():
            body = _body_of(bird.model, joint)
            where = f"{path.name} {kind} {variant} body of '{joint}'"
            assert body.mass == pytest.approx(mass, rel=TOL, abs=1e-15), where
            if mass > 0:
                np.testing.assert_allclose(body.lever, com, rtol=0, atol=TOL, err_msg=where)
                np.testing.assert_allclose(body.inertia, inertia, rtol=TOL,
                                           atol=TOL * np.abs(inertia).max(), err_msg=where)
            total += mass
        # nothing else carries mass, and the total is the species mass
        assert sum(i.mass for i in bird.model.inertias) == pytest.approx(total, rel=TOL)
        assert total == pytest.approx(n["mass.total"], rel=TOL)
        assert bird.total_mass_kg == pytest.approx(n["mass.total"], rel=TOL)


def test_leg_length_and_joint_origins_follow_from_the_toml(test_species_path):
    for path, name in _species_cases(test_species_path):
        n = _toml_numbers(path)
        bird = load_bird(name, "perch")
        model = bird.model
        for joint, parent_seg in (("ankle", "tarsometatarsus"), ("knee", "tibiotarsus"),
                                  ("hip", "femur")):
            np.testing.assert_allclose(model.jointPlacements[model.getJointId(joint)].translation,
                                       [n[f"leg.{parent_seg}"], 0, 0], atol=TOL, err_msg=joint)
        assert np.allclose(model.jointPlacements[model.getJointId("tmt")].translation, 0, atol=TOL)
        front = model.frames[model.getFrameId("front_toe")].placement.translation
        rear = model.frames[model.getFrameId("rear_toe")].placement.translation
        np.testing.assert_allclose(front, [n["foot.front_toe_x"], 0, 0], atol=TOL)
        np.testing.assert_allclose(rear, [n["foot.rear_toe_x"], 0, 0], atol=TOL)
        l_max = n["leg.femur"] + n["leg.tibiotarsus"] + n["leg.tarsometatarsus"] + n["foot.front_toe_x"]
        assert bird.morphology.leg_length_max_m == pytest.approx(l_max, rel=TOL)
        # the model's own chain: joint offsets along the extended leg plus the front toe
        chain = sum(float(np.linalg.norm(model.jointPlacements[model.getJointId(j)].translation))
                    for j in ("ankle", "knee", "hip")) + float(front[0])
        assert chain == pytest.approx(l_max, rel=TOL)
        for side, z in (("left", 1.0), ("right", -1.0)):
            shoulder = model.jointPlacements[model.getJointId(f"{side}_shoulder_elevation")].translation
            np.testing.assert_allclose(
                shoulder, [n["body.cog_from_hip_x"] + n["wing.shoulder_from_cog_x"],
                           n["body.cog_from_hip_y"] + n["wing.shoulder_from_cog_y"],
                           z * n["wing.shoulder_from_cog_z"]], atol=TOL, err_msg=side)


def _crouch(name: str) -> dict[str, float]:
    if name not in BUNDLED_TRIALS:
        return TEST_CROUCH
    from avianid.kinematics import load_trial

    trial = load_trial(BUNDLED_TRIALS[name], wings=False)
    q0, _, _ = trial.motion.evaluate(np.array([trial.motion.t_start]))
    return dict(zip(trial.motion.joint_names, q0[0], strict=True))


def _planar_com(n: dict[str, float], crouch: dict[str, float], *, massive_legs: bool,
                with_foot: bool = True) -> np.ndarray:
    """Whole-body CoM [m] in the foot frame by planar forward kinematics (wings at zero
    angles: each wing's segments straddle the body plane, their CoMs at the shoulder in x, y).
    ``with_foot=False`` leaves out the root link (see the perch model below)."""
    bodies = expected_bodies(n, wings=True, massive_legs=massive_legs)
    if not with_foot:
        bodies["foot"] = (0.0, bodies["foot"][1], bodies["foot"][2])

    def rot(a):
        return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])

    origin, theta = np.zeros(2), 0.0
    weighted = bodies["foot"][0] * bodies["foot"][1][:2]
    mass = bodies["foot"][0]
    for joint, length_key in (("tmt", "leg.tarsometatarsus"), ("ankle", "leg.tibiotarsus"),
                              ("knee", "leg.femur"), ("hip", None)):
        theta += crouch[joint]
        R = rot(theta)
        m_j, com_j, _ = bodies[joint]
        weighted = weighted + m_j * (origin + R @ com_j[:2])
        mass += m_j
        if joint == "hip":
            shoulder = origin + R @ np.array([n["body.cog_from_hip_x"] + n["wing.shoulder_from_cog_x"],
                                              n["body.cog_from_hip_y"] + n["wing.shoulder_from_cog_y"]])
            m_wings = sum(v[0] for k, v in bodies.items() if k.startswith(("left_", "right_")))
            weighted = weighted + m_wings * shoulder
            mass += m_wings
        else:
            origin = origin + R @ np.array([n[length_key], 0.0])
    return weighted / mass


@pytest.mark.parametrize("massive_legs", [False, True])
def test_whole_body_com_in_the_crouch_by_planar_kinematics(test_species_path, massive_legs):
    for path, name in _species_cases(test_species_path):
        n = _toml_numbers(path)
        crouch = _crouch(Path(name).stem if name in BUNDLED_TRIALS else name)
        for kind in ("perch", "ground"):
            # The perch model's root link (the foot) is fixed to the world: Pinocchio's
            # centerOfMass leaves the universe's inertia out, so there the CoM is that of the
            # moving bird (the same with massless legs, whose foot has no mass).
            expected = _planar_com(n, crouch, massive_legs=massive_legs, with_foot=kind == "ground")
            bird = load_bird(name, kind, massive_legs=massive_legs)
            q = pin.neutral(bird.model)
            off = 3 if kind == "ground" else 0
            for j in ("tmt", "ankle", "knee", "hip"):
                q[off + bird.joint_names.index(j)] = crouch[j]
            com = pin.centerOfMass(bird.model, bird.data, q)
            np.testing.assert_allclose(com[:2], expected, rtol=0, atol=TOL,
                                       err_msg=f"{path.name} {kind}")
            assert abs(com[2]) < TOL  # the wings mirror each other
