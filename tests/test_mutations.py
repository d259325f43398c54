"""Mutation check: planted physics bugs must be caught by tests that check physics.

Each mutant is a one-place change of the package's source (the snippet must occur exactly
once, so a mutant whose code moved fails loudly instead of silently mutating nothing),
applied to a temporary copy of the repository.  The copy's tests that check the physics
against something independent of the code -- closed forms, the paper's constants, the
model parameters recomputed from the species file -- are run against it; golden values of
the reconstructed trials and the URDF staleness check are deliberately not among them.  At
least one of those tests must fail for every mutant; which ones did is recorded on the test
(``caught_by``, shown with ``pytest -rA``) and printed.

The same tests are first run on the unmutated copy, where they must all pass, so a mutant
is never "caught" by a broken copy.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.mutation

PARAMS = "tests/test_model_parameters.py"
CONSTANTS = "tests/test_paper_constants.py"
STABILITY = "tests/test_stability.py"
CONTACT = "tests/test_contact.py"


@dataclass(frozen=True)
class Mutant:
    name: str
    path: str  # repository-relative file
    old: str
    new: str
    tests: tuple[str, ...]  # independent tests expected to catch it (node ids or files)
    occurrences: int = 1  # how many places the snippet stands in (all are mutated)


MUTANTS = (
    Mutant("friction force sign", "avianid/dynamics/contact.py",
           "f_t = -self.tangential_damping_n_s_per_m * tangential_velocity * inside",
           "f_t = self.tangential_damping_n_s_per_m * tangential_velocity * inside",
           (CONSTANTS, CONTACT)),
    Mutant("friction x 0.5 in the law", "avianid/dynamics/contact.py",
           "f_t = -self.tangential_damping_n_s_per_m * tangential_velocity * inside",
           "f_t = -0.5 * self.tangential_damping_n_s_per_m * tangential_velocity * inside",
           (CONSTANTS, CONTACT)),
    Mutant("friction constant 1e3 -> 5e2 N s/m", "avianid/dynamics/contact.py",
           "DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M = 1.0e3",
           "DEFAULT_TANGENTIAL_DAMPING_N_S_PER_M = 5.0e2",
           (CONSTANTS, CONTACT, "tests/test_rk4_stability.py")),
    Mutant("contact damping rule on the whole mass per toe", "avianid/dynamics/contact.py",
           "c = critical_damping(self.stiffness_n_per_m, total_mass_kg / n_contacts)",
           "c = critical_damping(self.stiffness_n_per_m, total_mass_kg)",
           (CONSTANTS, CONTACT)),
    Mutant("body inertia x 1.1", "avianid/model/urdf.py",
           "body_inertia = np.diag([0.4 * mb * b * b,",
           "body_inertia = 1.1 * np.diag([0.4 * mb * b * b,",
           (PARAMS,)),
    Mutant("body inertia about the wrong axis", "avianid/model/urdf.py",
           "body_inertia = np.diag([0.4 * mb * b * b, 0.2 * mb * (a * a + b * b), 0.2 * mb * (a * a + b * b)])",
           "body_inertia = np.diag([0.2 * mb * (a * a + b * b), 0.2 * mb * (a * a + b * b), 0.4 * mb * b * b])",
           (PARAMS,)),
    Mutant("one leg segment's mass x 1.1 (femur)", "avianid/model/urdf.py",
           "legs = {k: (f * m if variant.massive_legs else 0.0)",
           "legs = {k: ((1.1 if k == 'femur' else 1.0) * f * m if variant.massive_legs else 0.0)",
           (PARAMS,)),
    Mutant("TMT joint origin moved by 1 mm", "avianid/model/urdf.py",
           'parent, joint_xyz = "foot", (0.0, 0.0, 0.0)',
           'parent, joint_xyz = "foot", (0.001, 0.0, 0.0)',
           (PARAMS,)),
    Mutant("wing-mass allometry exponent x 1.01", "avianid/model/morphology.py",
           'wing_mass_kg=v("wing", "mass_coefficient") * m ** v("wing", "mass_exponent")',
           'wing_mass_kg=v("wing", "mass_coefficient") * m ** (1.01 * v("wing", "mass_exponent"))',
           (PARAMS,)),
    Mutant("CoP x 1.1", "avianid/stability.py",
           "x_p = com[:, 0] + (torque - height * reaction[:, 0]) / safe_ry",
           "x_p = 1.1 * (com[:, 0] + (torque - height * reaction[:, 0]) / safe_ry)",
           (STABILITY,)),
    Mutant("gravity sign in the centroidal engine", "avianid/simulate/centroidal.py",
           "ay = Fy * inv_m - G - al * cwx",
           "ay = Fy * inv_m + G - al * cwx",
           (f"{CONSTANTS}::test_gravity_is_9_81_in_the_ground_engine_in_free_flight",),
           occurrences=2),  # the generic kernel and the two-fixed-contact fast path
    Mutant("friction moment sign in the centroidal engine", "avianid/simulate/centroidal.py",
           "Mr = Mr + rx * fn - ry * ft",
           "Mr = Mr + rx * fn + ry * ft",
           ("tests/test_simulate.py::test_centroidal_kernel_matches_the_partitioned_mass_matrix",
            "tests/test_simulate.py::test_rnea_of_the_simulated_motion_reproduces_the_contact_wrench")),
)

_COPIED = ("avianid", "data", "urdf", "tests", "pyproject.toml")
_GUARD = (
    "\n# mutation check: the copy must test its own package, not an installed one\n"
    "import avianid as _avianid_under_test\n"
    "assert Path(_avianid_under_test.__file__).resolve().is_relative_to(ROOT), "
    "_avianid_under_test.__file__\n"
)


def _copy_repo(dest: Path) -> Path:
    dest.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".pytest_cache")
    for name in _COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    conftest = dest / "tests" / "conftest.py"
    conftest.write_text(conftest.read_text(encoding="utf-8") + _GUARD, encoding="utf-8")
    return dest


def _run_tests(repo: Path, tests, junit: Path) -> tuple[int, list[str], str]:
    """Run ``tests`` in ``repo``; (exit status, failed test ids, output tail)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(repo)
    env.setdefault("MPLBACKEND", "Agg")
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
                        "--junitxml", str(junit), *tests], cwd=repo, env=env, capture_output=True,
                       text=True, timeout=900)
    failed = []
    if junit.exists():
        for case in ET.parse(junit).getroot().iter("testcase"):
            if case.find("failure") is not None or case.find("error") is not None:
                failed.append(f"{case.get('classname')}::{case.get('name')}")
    return r.returncode, failed, (r.stdout + r.stderr)[-3000:]


@pytest.fixture(scope="module")
def clean_copy(tmp_path_factory) -> Path:
    """A copy of the repository whose catching tests all pass unmutated."""
    repo = _copy_repo(tmp_path_factory.mktemp("unmutated") / "repo")
    tests = sorted({t for m in MUTANTS for t in m.tests})
    code, failed, tail = _run_tests(repo, tests, repo / "junit.xml")
    assert code == 0 and not failed, f"the catching tests fail on the unmutated copy: {failed}\n{tail}"
    return repo


@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.name for m in MUTANTS])
def test_mutant_is_caught_by_an_independent_test(mutant, clean_copy, tmp_path, record_property):
    repo = tmp_path / "repo"
    shutil.copytree(clean_copy, repo, ignore=shutil.ignore_patterns("__pycache__", "junit.xml"))
    target = repo / mutant.path
    text = target.read_text(encoding="utf-8")
    count = text.count(mutant.old)
    assert count == mutant.occurrences, (
        f"mutant '{mutant.name}': its snippet occurs {count} times in {mutant.path}, not "
        f"{mutant.occurrences} (the code moved or changed); update the mutant")
    target.write_text(text.replace(mutant.old, mutant.new), encoding="utf-8")
    code, failed, tail = _run_tests(repo, mutant.tests, tmp_path / "junit.xml")
    record_property("caught_by", failed)
    print(f"mutant '{mutant.name}' caught by: {', '.join(failed) or 'NOTHING'}")
    assert code != 0 and failed, f"mutant '{mutant.name}' survived {mutant.tests}\n{tail}"
