"""Start-up: ``import avianid`` and the CLI load only what a command needs.

Checked in fresh interpreters (``sys.modules`` at exit): importing the package or
building the CLI parser loads neither yourdfpy, trimesh, matplotlib nor meshcat, and a
perch job loads no yourdfpy/trimesh/matplotlib once its model is in the URDF cache.
The pieces that make it so are checked against what they replace: the lazy public API
resolves every name to the defining module's object, the cached URDF is byte-identical
to a fresh one and misses when its inputs change, and the scipy-free not-a-knot spline
equals scipy's ``CubicSpline`` to the last bit.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import avianid
from avianid.kinematics import splines
from avianid.model import load_species, urdf_cache
from avianid.model.urdf import ModelVariant, urdf_string

HEAVY = ("yourdfpy", "trimesh", "matplotlib", "meshcat")

# run the code, then print the heavy top-level packages left in sys.modules (stderr)
_REPORT = ("\nimport sys, json\n"
           "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules} & set(%r))), "
           "file=sys.stderr)\n")


def _loaded(code: str, env=None, heavy=HEAVY) -> list[str]:
    r = subprocess.run([sys.executable, "-c", code + _REPORT % (heavy,)], capture_output=True,
                       text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stderr.strip().splitlines()[-1])


def test_import_avianid_loads_no_heavy_package():
    assert _loaded("import avianid", heavy=(*HEAVY, "scipy")) == []


def test_cli_parser_loads_no_heavy_package():
    assert _loaded("from avianid.cli import build_parser\nbuild_parser()") == []


_PERCH = ("import contextlib, io, json\nfrom avianid.cli import main\n"
          "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
          "    assert main(['perch', '--json']) == 0\n"
          "assert json.loads(out.getvalue())['job'] == 'perch'\n")


def test_perch_job_loads_no_urdf_writer_nor_matplotlib(tmp_path):
    env = {**os.environ, urdf_cache.CACHE_ENV: str(tmp_path / "cache")}
    # the first run generates the dove's URDF (yourdfpy is allowed then) and caches it
    assert set(_loaded(_PERCH, env)) <= {"yourdfpy", "trimesh"}
    assert list((tmp_path / "cache" / "urdf").glob("*.urdf"))
    assert _loaded(_PERCH, env) == []


def test_perch_command_loads_no_simulation_or_sweep_module(tmp_path):
    # the parser holds the perch subcommand alone (not ground's integrator and actuation
    # choices), and the job layer imports the ground job only for a ground job
    env = {**os.environ, urdf_cache.CACHE_ENV: str(tmp_path / "cache")}
    code = _PERCH + ("import sys\nassert not [m for m in sys.modules if m.startswith(("
                     "'avianid.simulate', 'avianid.studies', 'avianid.jobs.ground'))], "
                     "sorted(m for m in sys.modules if m.startswith('avianid.'))\n")
    _loaded(code, env)


def test_one_command_parser_is_that_command_of_the_whole_parser():
    import argparse
    import importlib

    from avianid.cli import _COMMAND_MODULES, build_parser

    def subcommands(parser):
        (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        return action.choices

    whole = subcommands(build_parser())
    owned = [command for name in _COMMAND_MODULES
             for command in importlib.import_module(f"avianid.cli.{name}").PARSERS]
    assert owned == list(whole)  # each subcommand in one module, in the parser's order
    for command in whole:
        alone = subcommands(build_parser(command))
        assert list(alone) == [command]
        assert alone[command].format_help() == whole[command].format_help()
    assert list(subcommands(build_parser("no-such-command"))) == list(whole)


def test_every_public_name_resolves_to_its_module_object():
    import importlib

    assert set(avianid.__all__) <= set(dir(avianid))
    for name in avianid.__all__:
        if name == "__version__":
            continue
        module = importlib.import_module(avianid._EXPORTS[name], "avianid")
        assert getattr(avianid, name) is getattr(module, name), name
    with pytest.raises(AttributeError):
        avianid.no_such_name  # noqa: B018


def test_simulate_stays_the_function_when_the_subpackage_is_imported():
    import avianid.simulate.api  # binds the subpackage on the package: the name must win

    assert avianid.simulate is avianid.simulate.__globals__["simulate"]
    assert callable(avianid.simulate) and avianid.simulate.__name__ == "simulate"


@pytest.fixture
def cache_in(tmp_path, monkeypatch):
    monkeypatch.setenv(urdf_cache.CACHE_ENV, str(tmp_path))
    urdf_cache.clear_memory()
    yield tmp_path / "urdf"
    urdf_cache.clear_memory()


def test_cached_urdf_is_the_generated_one_and_is_reused(cache_in):
    morph = load_species("guinea_fowl")
    variant = ModelVariant(wings=False, foot="articulated")
    fresh = urdf_string(morph, variant)
    assert urdf_cache.cached_urdf_string(morph, variant) == fresh
    files = list(cache_in.glob("*.urdf"))
    assert len(files) == 1 and files[0].read_text(encoding="utf-8") == fresh
    urdf_cache.clear_memory()
    files[0].write_text(fresh.replace('name="guinea_fowl', 'name="from_disk'), encoding="utf-8")
    assert "from_disk" in urdf_cache.cached_urdf_string(morph, variant)  # read, not rebuilt


def test_urdf_cache_misses_when_morphology_variant_or_generator_change(cache_in, monkeypatch):
    morph = load_species("guinea_fowl")
    key = urdf_cache.cache_key(morph, ModelVariant())
    heavier = morph.scaled(mass=1.01)
    assert urdf_cache.cache_key(heavier, ModelVariant()) != key
    assert urdf_cache.cache_key(morph, ModelVariant(cog_shift_m=1e-6)) != key
    assert urdf_cache.cached_urdf_string(heavier) == urdf_string(heavier)
    assert urdf_cache.cached_urdf_string(morph) == urdf_string(morph)
    monkeypatch.setattr(urdf_cache, "_generator_stamp", "edited generator")
    assert urdf_cache.cache_key(morph, ModelVariant()) != key


def test_cached_toy_jumper_urdf_is_the_built_one_and_its_key_follows_the_jumper(cache_in):
    from avianid.model import toy_jumper as tj

    toy, longer = tj.ToyJumper(), tj.ToyJumper(max_leg_length_m=0.31)
    built = tj.toy_jumper_urdf(toy).write_xml_string()
    built = built.decode() if isinstance(built, bytes) else built
    assert tj.toy_jumper_urdf_string(toy) == built
    (path,) = cache_in.glob("*.urdf")
    assert path.read_text(encoding="utf-8") == built
    other = tj.toy_jumper_urdf_string(longer)  # another jumper: another entry
    assert other != built and len(list(cache_in.glob("*.urdf"))) == 2
    assert 'upper="0.31"' in other
    urdf_cache.clear_memory()
    path.write_text(built.replace('name="toy_jumper"', 'name="from_disk"'), encoding="utf-8")
    assert 'name="from_disk"' in tj.toy_jumper_urdf_string(toy)  # read, not rebuilt


def test_truncated_cache_file_is_rebuilt_and_off_keeps_nothing(cache_in, monkeypatch):
    morph = load_species("diamond_dove")
    fresh = urdf_cache.cached_urdf_string(morph)
    (path,) = cache_in.glob("*.urdf")
    path.write_text(fresh[: len(fresh) // 2], encoding="utf-8")  # an interrupted write
    urdf_cache.clear_memory()
    assert urdf_cache.cached_urdf_string(morph) == fresh
    assert path.read_text(encoding="utf-8") == fresh
    monkeypatch.setenv(urdf_cache.CACHE_ENV, "off")
    path.unlink()
    urdf_cache.clear_memory()
    assert urdf_cache.cached_urdf_string(morph) == fresh
    assert not path.exists()


def test_disk_cache_keeps_at_most_its_limit(cache_in, monkeypatch):
    monkeypatch.setattr(urdf_cache, "DISK_ENTRIES", 2)
    morph = load_species("diamond_dove")
    for shift in (0.0, 1e-4, 2e-4, 3e-4):
        urdf_cache.cached_urdf_string(morph, ModelVariant(cog_shift_m=shift))
    assert len(list(cache_in.glob("*.urdf"))) == 2


def test_not_a_knot_spline_equals_scipy_to_the_last_bit():
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(7)
    pivoted = 0
    for _ in range(300):
        n, nj = int(rng.integers(4, 30)), int(rng.integers(1, 8))
        # uneven steps over 3 decades, so the elimination also swaps rows
        x = np.cumsum(rng.uniform(1e-3, 1.0, n) ** rng.uniform(0.2, 4.0))
        y = rng.normal(size=(n, nj)) * 10 ** rng.uniform(-3, 3)
        ref = CubicSpline(x, y, axis=0)
        block = splines._not_a_knot_block(x, y)
        np.testing.assert_array_equal(block.x, ref.x)
        np.testing.assert_array_equal(block.g[:, 0], np.transpose(ref.c, (1, 0, 2)))
        dx = np.diff(x)
        pivoted += bool(np.any(dx[2:] > 3 * dx[:-2]))
    assert pivoted > 10


def test_bundled_trials_spline_as_with_scipy():
    from scipy.interpolate import CubicSpline

    from avianid.kinematics.trials import DEFAULT_TRIALS, load_trial

    for job in ("perch", "ground"):
        f = load_trial(DEFAULT_TRIALS[job]).file
        q, v, a = f.motion().evaluate(t := np.linspace(f.t[0], f.t[-1], 301))
        ref = CubicSpline(f.t, f.relative(), axis=0)
        for nu, got in enumerate((q, v, a)):
            want = ref(t, nu)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
