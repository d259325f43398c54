"""The wheel ships every subpackage and the bundled data, and works outside the checkout.

``data/`` and ``urdf/`` stay at the top of the repository; ``pyproject.toml`` maps them into
the package as ``avianid/_data`` and ``avianid/_urdf``, where ``avianid/_paths.py`` looks
first. The wheel is built from a copy of the checkout (so the build neither litters the
checkout nor picks up a stale ``build/`` directory), installed without dependencies into a
fresh virtual environment that reuses this environment's packages, and run from a directory
outside the checkout; its answers must equal the checkout's.
"""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

from .conftest import run_cli

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "avianid"
MAPPED = {"avianid._data": ROOT / "data", "avianid._urdf": ROOT / "urdf"}
SHIPPED_DATA = {"avianid/_data": ("species/*.toml", "kinematics/*.csv", "sweeps/*.toml"),
                "avianid/_urdf": ("*.urdf",)}
PATH_KEYS = ("source_file", "kinematics")
"""JSON fields holding a file path: they differ between the wheel and the checkout."""
TOP_LEVEL_LEFTOVERS = {".git", "build", "dist", "out", "avianid-results", ".pytest_cache", ".ruff_cache",
                       ".import_linter_cache", ".ipynb_checkpoints"}


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))


def _package_dirs() -> set[str]:
    """Dotted names of the directories under ``avianid/`` that hold an ``__init__.py``."""
    return {".".join(p.parent.relative_to(ROOT).parts) for p in PACKAGE.rglob("__init__.py")}


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    missing = _package_dirs() - listed
    assert not missing, f"add {sorted(missing)} to [tool.setuptools] packages in pyproject.toml"
    stale = listed - _package_dirs() - set(MAPPED)
    assert not stale, f"remove {sorted(stale)} from [tool.setuptools] packages: no such package"


def test_every_directory_with_modules_is_a_package():
    """A directory of modules without ``__init__.py`` would be left out of the wheel silently."""
    dirs = {p.parent for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    assert sorted(d.relative_to(ROOT).as_posix() for d in dirs if not (d / "__init__.py").is_file()) == []


def test_the_data_mapping_points_at_the_top_level_data():
    config = _pyproject()["tool"]["setuptools"]
    assert {k: ROOT / v for k, v in config["package-dir"].items()} == MAPPED
    assert set(MAPPED) <= set(config["packages"])


def _ignore_leftovers(directory: str, names: list[str]) -> set[str]:
    top = Path(directory).resolve() == ROOT
    return {n for n in names
            if n == "__pycache__" or n.endswith(".egg-info") or (top and n in TOP_LEVEL_LEFTOVERS)}


def _without_paths_and_timings(d: dict) -> dict:
    out = {k: v for k, v in d.items() if k not in PATH_KEYS and "wall" not in k}
    if isinstance(out.get("morphology"), dict):  # the embedded morphology names its TOML
        out["morphology"] = {k: v for k, v in out["morphology"].items() if k != "path"}
    return out


def _setuptools_major() -> int:
    """Major version of this environment's setuptools (0 when it has none)."""
    try:
        return int(metadata.version("setuptools").split(".")[0])
    except (metadata.PackageNotFoundError, ValueError):
        return 0


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from a clean copy of the checkout."""
    source = tmp_path_factory.mktemp("source") / "avianid"
    shutil.copytree(ROOT, source, ignore=_ignore_leftovers)
    out = tmp_path_factory.mktemp("wheelhouse")
    cmd = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(out), str(source)]
    # The build backend must satisfy pyproject's build-system.requires; when this environment
    # has it, build offline against it, else let pip fetch it into an isolated build env.
    if _setuptools_major() >= 77:
        cmd.insert(4, "--no-build-isolation")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    (whl,) = out.glob("avianid-*.whl")
    return whl


@pytest.fixture(scope="module")
def venv(wheel, tmp_path_factory) -> Path:
    """A fresh virtual environment (with this environment's packages) holding the wheel."""
    env_dir = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(env_dir)],
                   check=True, timeout=300)
    # --system-site-packages reaches the base interpreter's packages only; when this
    # environment is itself a venv, its site-packages are added explicitly (as sites, so
    # that their .pth files, e.g. pin's, take effect). They come after the wheel's.
    if sys.prefix != sys.base_prefix:
        outer = [d for d in site.getsitepackages() if Path(d).is_dir()]
        (Path(_purelib(env_dir)) / "_outer_environment.pth").write_text(
            "".join(f"import site; site.addsitedir({d!r})\n" for d in outer), encoding="utf-8")
    python = env_dir / "bin" / "python"
    r = subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", "--quiet", str(wheel)],
                       capture_output=True, text=True, timeout=600, env=_outside_env())
    assert r.returncode == 0, r.stdout + r.stderr
    return env_dir


def _purelib(env_dir: Path) -> str:
    """The venv's site-packages directory."""
    return sysconfig.get_path("purelib", vars={"base": str(env_dir), "platbase": str(env_dir)})


def _outside_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    return env


def _run_in_venv(venv: Path, cwd: Path, program: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``program`` (a script of the venv: ``python``, ``avianid``) in ``cwd``."""
    return subprocess.run([str(venv / "bin" / program), *args], cwd=cwd, env=_outside_env(),
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def elsewhere(tmp_path_factory) -> Path:
    """A working directory outside the checkout."""
    return tmp_path_factory.mktemp("elsewhere")


@pytest.fixture(scope="module")
def installed_package(venv, elsewhere) -> Path:
    r = _run_in_venv(venv, elsewhere, "python", "-c", "import avianid; print(avianid.__file__)")
    assert r.returncode == 0, r.stderr
    package = Path(r.stdout.strip()).resolve().parent
    assert package.is_relative_to(venv.resolve()), f"the venv imports avianid from {package}, not its wheel"
    return package


@pytest.mark.slow
def test_the_wheel_holds_every_module_and_the_bundled_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    modules = {p.relative_to(ROOT).as_posix() for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    assert modules - names == set()
    data = {f"{inside}/{p.relative_to(MAPPED[inside.replace('/', '.')]).as_posix()}"
            for inside, patterns in SHIPPED_DATA.items()
            for pattern in patterns for p in MAPPED[inside.replace("/", ".")].glob(pattern)}
    assert len(data) >= 19 and data - names == set()
    shipped = {n for n in names if n.startswith(tuple(SHIPPED_DATA))}
    assert shipped == data, "the wheel ships only the bundled data (no generators, no caches)"


@pytest.mark.slow
def test_info_runs_from_the_wheel_outside_the_checkout(venv, elsewhere, installed_package):
    r = _run_in_venv(venv, elsewhere, "avianid", "info", "--species", "guinea_fowl", "--json")
    assert r.returncode == 0, r.stderr
    wheel_info = json.loads(r.stdout)
    assert Path(wheel_info["source_file"]) == installed_package / "_data" / "species" / "guinea_fowl.toml"
    ref = run_cli("info", "--species", "guinea_fowl", "--json")
    assert ref.returncode == 0, ref.stderr
    assert _without_paths_and_timings(wheel_info) == _without_paths_and_timings(json.loads(ref.stdout))


@pytest.mark.slow
def test_perch_from_the_wheel_equals_the_checkout(venv, elsewhere, installed_package):
    r = _run_in_venv(venv, elsewhere, "avianid", "perch", "--json")
    assert r.returncode == 0, r.stderr
    wheel_perch = json.loads(r.stdout)
    bundled_trial = installed_package / "_data" / "kinematics" / "diamond_dove_perch.csv"
    assert Path(wheel_perch["kinematics"]) == bundled_trial
    ref = run_cli("perch", "--json")
    assert ref.returncode == 0, ref.stderr
    assert _without_paths_and_timings(wheel_perch) == _without_paths_and_timings(json.loads(ref.stdout))
