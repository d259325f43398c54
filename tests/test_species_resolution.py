"""A user's own bird: a species TOML outside the package and kinematics files of its own.

The pigeon (Columba livia) below is the diamond dove's geometry scaled by 1.97 (lengths)
with a 0.40 kg body; its perch file is the bundled dove trial and its ground file the
bundled guinea fowl trial (which has no wing columns), each with ``species: Columba livia``.
The runs must use the pigeon's mass (0.40 kg, read from the TOML, against the dove's
0.052 kg and the guinea fowl's 1.42 kg) in perch, ground, replay, load_result and the API,
without touching the package; a mismatched or unknown species is an error.
"""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pytest

from avianid._paths import KINEMATICS_DIR, SPECIES_DIR
from avianid.errors import InputError
from avianid.model.species_search import SPECIES_PATH_ENV

from .conftest import run_cli

PIGEON_MASS_KG = 0.40
SCALE = 1.97  # (0.40 / 0.052) ** (1/3): the dove's shape at the pigeon's size

_LENGTHS = ("femur", "tibiotarsus", "tarsometatarsus", "rear_toe_x", "front_toe_x",
            "cog_from_hip_x", "cog_from_hip_y", "shoulder_from_cog_x", "shoulder_from_cog_y",
            "shoulder_from_cog_z")


def pigeon_toml(name="pigeon", binomial="Columba livia", common="rock pigeon",
                mass=PIGEON_MASS_KG) -> str:
    text = (SPECIES_DIR / "diamond_dove.toml").read_text(encoding="utf-8")
    text = text.replace('name = "diamond_dove"', f'name = "{name}"')
    text = text.replace('common_name = "diamond dove"', f'common_name = "{common}"')
    text = text.replace('scientific_name = "Geopelia cuneata"', f'scientific_name = "{binomial}"')
    text = re.sub(r'(\[mass\]\ntotal = \{ value = )[0-9.]+',
                  lambda m: f"{m.group(1)}{mass}", text)
    for key in _LENGTHS:
        text = re.sub(rf'(\n{key} = \{{ value = )(-?[0-9.]+)',
                      lambda m: f"{m.group(1)}{float(m.group(2)) * SCALE:.6g}", text)
    return text


def with_species(path, species: str) -> str:
    text = path.read_text(encoding="utf-8")
    first, rest = text.split("\n", 1)
    assert first.startswith("# species:")
    return f"# species: {species}\n{rest}"


@pytest.fixture()
def bird_files(tmp_path, monkeypatch):
    """(species dir, perch file, ground file), all outside the package."""
    monkeypatch.delenv(SPECIES_PATH_ENV, raising=False)
    sp = tmp_path / "my_species"
    sp.mkdir()
    (sp / "rock_pigeon.toml").write_text(pigeon_toml(), encoding="utf-8")
    perch = tmp_path / "pigeon_perch.csv"
    perch.write_text(with_species(KINEMATICS_DIR / "diamond_dove_perch.csv", "Columba livia"),
                     encoding="utf-8")
    ground = tmp_path / "pigeon_ground.csv"
    ground.write_text(with_species(KINEMATICS_DIR / "guinea_fowl_ground.csv",
                                   "Columba livia (rock pigeon)"), encoding="utf-8")
    return sp, perch, ground


def _json(*argv):
    r = run_cli(*argv, "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_the_pigeon_toml_is_plausible_and_not_the_dove(bird_files):
    from avianid.model.morphology import load_species

    sp, _, _ = bird_files
    pigeon = load_species(sp / "rock_pigeon.toml")
    dove = load_species("diamond_dove")
    assert pigeon.mass_kg == PIGEON_MASS_KG != dove.mass_kg
    assert pigeon.leg_length_max_m == pytest.approx(SCALE * dove.leg_length_max_m, rel=1e-5)


def test_perch_cli_runs_the_pigeon_from_the_file_species(bird_files, tmp_path):
    sp, perch, _ = bird_files
    info = _json("perch", str(perch), "--species-dir", str(sp), "--out", str(tmp_path / "p"))
    assert info["species"] == "pigeon"
    assert info["morphology"]["scientific_name"] == "Columba livia"
    assert info["morphology"]["mass_kg"] == PIGEON_MASS_KG
    assert info["wings"] is True and "x_wing_" in info["wings_reason"]
    # the dove on the same kinematics: another bird, other normalised forces (size matters
    # through the wings' mass share and L_max), so the pigeon really ran
    dove = _json("perch")
    assert dove["species"] == "diamond_dove"
    assert dove["peak_vertical_force_over_weight"] != info["peak_vertical_force_over_weight"]


def test_ground_cli_runs_the_wingless_pigeon_by_the_data(bird_files):
    sp, _, ground = bird_files
    info = _json("ground", str(ground), "--species-dir", str(sp), "--dt", "5e-5")
    assert info["species"] == "pigeon"
    assert info["morphology"]["mass_kg"] == PIGEON_MASS_KG
    assert info["wings"] is False and "no wing columns" in info["wings_reason"]
    r = run_cli("ground", str(ground), "--species-dir", str(sp), "--wings")
    assert r.returncode == 2
    assert str(ground) in r.stderr and "--no-wings" in r.stderr and "left_elbow" in r.stderr


def test_replay_and_load_result_need_no_toml(bird_files, tmp_path):
    """Made with a TOML in a temp dir; the TOML deleted; the result still rebuilds the same
    model (every body's mass) and replays."""
    from avianid.jobs.result_dir import load_result
    from avianid.model.bird import load_bird

    sp, perch, _ = bird_files
    out = tmp_path / "result"
    r = run_cli("perch", str(perch), "--species-dir", str(sp), "--out", str(out))
    assert r.returncode == 0, r.stderr
    before = load_bird(sp / "rock_pigeon.toml", "ground", wings=True)
    shutil.rmtree(sp)
    loaded = load_result(out)
    assert loaded.bird.morphology.name == "pigeon"
    assert loaded.bird.total_mass_kg == pytest.approx(PIGEON_MASS_KG, rel=1e-12)
    np.testing.assert_array_equal([i.mass for i in loaded.bird.model.inertias],
                                  [i.mass for i in before.model.inertias])
    html = tmp_path / "replay.html"
    r = run_cli("replay", str(out), "--html", str(html))
    assert r.returncode == 0, r.stderr
    assert html.stat().st_size > 10_000


def test_api_takes_species_dirs(bird_files):
    from avianid.jobs.ground import GroundOptions, ground_job
    from avianid.jobs.perch import PerchOptions, perch_job

    sp, perch, ground = bird_files
    job = perch_job(PerchOptions(kinematics=perch, species_dirs=(sp,),
                                 compare_without_wings=False))
    assert job.result.bird.total_mass_kg == pytest.approx(PIGEON_MASS_KG, rel=1e-12)
    g = ground_job(GroundOptions(kinematics=ground, species_dirs=[sp], dt_s=5e-5))
    assert g.result.bird.total_mass_kg == pytest.approx(PIGEON_MASS_KG, rel=1e-12)
    assert g.info["wings"] is False
    # the species given by any of its names, or by path, agrees with the file
    for name in ("Columba livia", "rock_pigeon", "ROCK PIGEON", "pigeon", sp / "rock_pigeon.toml"):
        opts = PerchOptions(kinematics=perch, species=name, species_dirs=(sp,),
                            compare_without_wings=False)
        assert perch_job(opts).info["species"] == "pigeon"


def test_a_mismatch_with_species_is_an_error(bird_files):
    sp, perch, _ = bird_files
    r = run_cli("perch", str(perch), "--species-dir", str(sp), "--species", "diamond_dove")
    assert r.returncode == 2
    assert str(perch) in r.stderr and "Columba livia" in r.stderr and "diamond_dove" in r.stderr
    from avianid.jobs.perch import PerchOptions, perch_job

    with pytest.raises(InputError) as err:
        perch_job(PerchOptions(kinematics=perch, species="guinea_fowl", species_dirs=(sp,)))
    assert err.value.source == str(perch) and err.value.field == "species"


def test_an_unknown_species_lists_the_available_ones(bird_files):
    _, perch, _ = bird_files
    r = run_cli("perch", str(perch))
    assert r.returncode == 2
    for word in (str(perch), "Columba livia", "diamond_dove", "Geopelia cuneata", "guinea_fowl",
                 "--species-dir", SPECIES_PATH_ENV):
        assert word in r.stderr, word


def test_the_environment_variable_adds_species_dirs(bird_files, tmp_path, monkeypatch):
    sp, perch, _ = bird_files
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.setenv(SPECIES_PATH_ENV, f"{empty}{__import__('os').pathsep}{sp}")
    info = _json("perch", str(perch))
    assert info["species"] == "pigeon" and info["morphology"]["mass_kg"] == PIGEON_MASS_KG
    info = _json("info", "--species", "Columba livia")
    assert info["mass_kg"] == PIGEON_MASS_KG and info["common_name"] == "rock pigeon"


def test_an_unreadable_toml_in_a_species_dir_breaks_only_its_own_name(tmp_path):
    """A .toml that is not a species file (a readme, a broken draft) beside the species does
    not stop the others from being found; a lookup of its own name gets its error, and a
    lookup that finds nothing names it."""
    from avianid.model.species_search import find_species

    d = tmp_path / "birds"
    d.mkdir()
    (d / "notes.toml").write_text("x\n", encoding="utf-8")
    (d / "pigeon.toml").write_text(pigeon_toml("pigeon"), encoding="utf-8")
    assert find_species("guinea_fowl", (d,)) == SPECIES_DIR / "guinea_fowl.toml"
    assert find_species("rock pigeon", (d,)) == d / "pigeon.toml"
    with pytest.raises(InputError, match="not valid TOML") as err:
        find_species("notes", (d,))
    assert err.value.source == str(d / "notes.toml")
    with pytest.raises(InputError, match=r"not read as species: .*notes\.toml"):
        find_species("dodo", (d,))
    (d / "typed.toml").write_text(pigeon_toml("typed").replace('common_name = "rock pigeon"',
                                                               "common_name = 3"), encoding="utf-8")
    with pytest.raises(InputError, match="species.common_name"):
        find_species("typed", (d,))


def test_info_and_the_exports_take_allow_implausible(tmp_path):
    """A bird outside the plausible ranges that perch and ground accept with
    --allow-implausible can be inspected and exported with it too."""
    text = (SPECIES_DIR / "diamond_dove.toml").read_text(encoding="utf-8")
    big = tmp_path / "big.toml"
    big.write_text(text.replace("femur = { value = 0.020", "femur = { value = 2.0"), encoding="utf-8")
    r = run_cli("info", "--species", str(big))
    assert r.returncode == 2 and "leg.femur" in r.stderr and "implausible" in r.stderr
    info = _json("info", "--species", str(big), "--allow-implausible")
    assert info["segment_lengths_m"]["femur"] == 2.0
    r = run_cli("export-mjcf", "--species", str(big), "--allow-implausible", "--out",
                str(tmp_path / "big.xml"))
    assert r.returncode == 0, r.stderr
    r = run_cli("export-opensim", "--species", str(big), "--allow-implausible", "--out",
                str(tmp_path / "osim"))
    assert r.returncode == 0, r.stderr


def test_species_dir_is_repeatable_and_ambiguity_is_an_error(bird_files, tmp_path):
    sp, perch, _ = bird_files
    other = tmp_path / "other"
    other.mkdir()
    (other / "kestrel.toml").write_text(pigeon_toml("kestrel", "Falco tinnunculus",
                                                    "common kestrel", 0.2), encoding="utf-8")
    info = _json("perch", str(perch), "--species-dir", str(other), "--species-dir", str(sp))
    assert info["species"] == "pigeon"
    info = _json("info", "--species", "common kestrel", "--species-dir", str(sp),
                 "--species-dir", str(other))
    assert info["mass_kg"] == 0.2
    (other / "pigeon2.toml").write_text(pigeon_toml("pigeon2"), encoding="utf-8")
    r = run_cli("perch", str(perch), "--species-dir", str(other), "--species-dir", str(sp))
    assert r.returncode == 2 and "ambiguous" in r.stderr
    assert "pigeon2" in r.stderr and "rock_pigeon" in r.stderr


def test_the_bundled_trials_resolve_to_their_bundled_species():
    from avianid.kinematics.trials import DEFAULT_SPECIES, DEFAULT_TRIALS, file_species
    from avianid.model.species_search import resolve_species_path

    for job, trial in DEFAULT_TRIALS.items():
        path = KINEMATICS_DIR / f"{trial}.csv"
        found = resolve_species_path(None, file_species(path), source=str(path))
        assert found == SPECIES_DIR / f"{DEFAULT_SPECIES[job]}.toml"


def test_a_sweep_takes_the_species_from_its_kinematics_file(bird_files, monkeypatch):
    from avianid.studies.sweep.spec import spec_from_dict

    sp, perch, _ = bird_files
    monkeypatch.setenv(SPECIES_PATH_ENV, str(sp))
    spec = spec_from_dict({"job": "perch", "base": {"kinematics": str(perch)},
                           "grid": {"wings": [True]}})
    assert spec.cases[0].params["species"] == str((sp / "rock_pigeon.toml").resolve())
    with pytest.raises(InputError, match="Columba livia"):
        spec_from_dict({"job": "perch", "species": "diamond_dove",
                        "base": {"kinematics": str(perch)}, "grid": {"wings": [True]}})


def test_exports_find_the_pigeon_by_name(bird_files, tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    sp, _, _ = bird_files
    info = _json("export-mjcf", "--species", "Columba livia", "--species-dir", str(sp),
                 "--out", str(tmp_path / "pigeon.xml"))
    assert info["mass_kg"] == pytest.approx(PIGEON_MASS_KG, rel=1e-9)
    monkeypatch.setenv(SPECIES_PATH_ENV, str(sp))  # by the environment variable, no option
    info = _json("export-opensim", "--species", "rock pigeon", "--no-wings",
                 "--out", str(tmp_path / "osim"))
    assert info["files"]["model"].endswith(".osim")
    import xml.etree.ElementTree as ET

    doc = ET.parse(tmp_path / "osim" / info["files"]["model"])
    total = sum(float(b.findtext("mass")) for b in doc.iter("Body"))
    assert total == pytest.approx(PIGEON_MASS_KG, rel=1e-9)
    monkeypatch.delenv(SPECIES_PATH_ENV)  # neither option nor variable: not found, said so
    r = run_cli("export-mjcf", "--species", "Columba livia", "--out", str(tmp_path / "x.xml"))
    assert r.returncode == 2 and "Columba livia" in r.stderr and "diamond_dove" in r.stderr
