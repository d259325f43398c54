"""``--out`` directories are replaced whole and atomically: a failure or a SIGKILL at any
moment leaves the old directory or the complete new one, never a mixture; the next run
removes what a dead run left; a directory that is not an avianid result is refused unless
``--force``; a second run into the same directory is refused while the first writes it;
``load_result`` and ``replay`` refuse a directory without the completion marker."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from avianid.errors import InputError
from avianid.jobs import PerchOptions, load_result, perch_job, write_result
from avianid.jobs.files import COMPLETE_MARKER, read_marker, staged_output

ROOT = Path(__file__).resolve().parents[1]
PAUSE_TIMEOUT_S = 300.0
"""How long a subprocess may take to reach a pause point (a loaded machine); not asserted."""


RUN_S: dict[str, float] = {}
"""Measured duration of one run [s] (the template's)."""


# ------------------------------------------------------------------------------ helpers
def snapshot(d: Path) -> dict[str, bytes]:
    """Every file under ``d`` (hidden ones too), relative path -> bytes."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def debris(parent: Path, name: str) -> list[str]:
    """What a run into ``parent/name`` may leave beside it: staging, backup, lock."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


def is_complete_map(d: Path, angles: list[float]) -> bool:
    """``d`` is a whole stability-map result of the requested angles: the marker lists
    exactly the files present, and the JSON holds the angles that were asked for."""
    marker = read_marker(d)
    if marker is None or marker["job"] != "stability-map":
        return False
    present = sorted(k for k in snapshot(d) if k != COMPLETE_MARKER)
    doc = json.loads((d / "stability_map.json").read_text())
    return marker["files"] == present and doc["angles_deg"] == angles


def _env(pause: str | None = None) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
               MPLBACKEND="Agg")
    env.pop("AVIANID_TEST_PAUSE_AT", None)
    if pause:
        env["AVIANID_TEST_PAUSE_AT"] = pause
    return env


def map_cmd(out: Path, angles: list[float], *extra: str) -> list[str]:
    return [sys.executable, "-m", "avianid", "stability-map", "--angles",
            ",".join(f"{a:g}" for a in angles), "--out", str(out), *extra]


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, env=_env(), cwd=ROOT)


class Paused:
    """A subprocess stopped at a named point of writing its output (the test hook)."""

    def __init__(self, cmd: list[str], point: str):
        self.proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     text=True, env=_env(point), cwd=ROOT)
        reached = threading.Event()
        self.stderr: list[str] = []

        def read():
            for line in self.proc.stderr:
                self.stderr.append(line)
                if line.strip() == f"AVIANID_TEST_PAUSED {point}":
                    reached.set()
            reached.set()

        threading.Thread(target=read, daemon=True).start()
        reached.wait(PAUSE_TIMEOUT_S)
        if f"AVIANID_TEST_PAUSED {point}\n" not in self.stderr:
            self.proc.kill()
            self.proc.wait()
            pytest.fail(f"never reached {point}: {''.join(self.stderr)}")

    def kill(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        assert self.proc.wait(timeout=60) == -signal.SIGKILL


# ------------------------------------------------------------------- in-process behaviour
def _write(out: Path, files: dict[str, str], **kw) -> None:
    with staged_output(out, job="test", **kw) as stage:
        for name, text in files.items():
            (stage / name).parent.mkdir(parents=True, exist_ok=True)
            (stage / name).write_text(text)


def test_new_result_has_marker_listing_its_files_and_normal_permissions(tmp_path):
    out = tmp_path / "new"
    _write(out, {"a.csv": "1\n", "sub/b.json": "{}\n"})
    marker = read_marker(out)
    assert marker == {"format": "avianid-result", "version": 1, "job": "test",
                      "files": ["a.csv", "sub/b.json"]}
    mask = os.umask(0)
    os.umask(mask)
    assert (out.stat().st_mode & 0o777) == 0o777 & ~mask  # not mkdtemp's 0700
    assert debris(tmp_path, "new") == []


def test_replacing_a_result_keeps_none_of_its_old_files(tmp_path):
    out = tmp_path / "r"
    _write(out, {"a.csv": "old\n", "stale.png": "old\n"})
    _write(out, {"a.csv": "new\n"})
    assert snapshot(out).keys() == {"a.csv", COMPLETE_MARKER}
    assert (out / "a.csv").read_text() == "new\n"
    assert debris(tmp_path, "r") == []


def test_a_failure_leaves_the_old_result_byte_identical(tmp_path):
    out = tmp_path / "r"
    _write(out, {"a.csv": "old\n"})
    before = snapshot(out)
    with pytest.raises(RuntimeError), staged_output(out, job="test") as stage:
        (stage / "a.csv").write_text("half")
        raise RuntimeError("job failed")
    assert snapshot(out) == before and debris(tmp_path, "r") == []


@pytest.mark.parametrize("make, words", [
    (lambda p: (p.mkdir(), (p / "thesis.tex").write_text("x")), ("not an avianid result", "--force")),
    (lambda p: p.write_text("x"), ("not a directory",)),
    (lambda p: p.symlink_to(p.parent), ("symbolic link",)),
])
def test_what_is_not_a_result_is_refused_and_left_alone(tmp_path, make, words):
    out = tmp_path / "precious"
    make(out)
    before = snapshot(tmp_path) if not out.is_symlink() else None
    with pytest.raises(InputError) as err:
        _write(out, {"a.csv": "1\n"})
    msg = str(err.value)
    assert "\n" not in msg and str(out) in msg and all(w in msg for w in words)
    if before is not None:
        assert snapshot(tmp_path) == before


def test_force_replaces_a_foreign_directory_whole_and_an_empty_one_needs_no_force(tmp_path):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("x")
    _write(foreign, {"a.csv": "1\n"}, force=True)
    assert snapshot(foreign).keys() == {"a.csv", COMPLETE_MARKER}
    empty = tmp_path / "empty"
    empty.mkdir()
    _write(empty, {"a.csv": "1\n"})
    assert read_marker(empty)["files"] == ["a.csv"]


def test_a_second_writer_of_the_same_directory_is_refused(tmp_path):
    out = tmp_path / "r"
    with staged_output(out, job="test") as stage:
        (stage / "a.csv").write_text("first\n")
        with pytest.raises(InputError, match="another avianid run is writing"):
            _write(out, {"a.csv": "second\n"})
    assert (out / "a.csv").read_text() == "first\n"
    assert debris(tmp_path, "r") == []


def test_a_dead_runs_backup_is_restored_and_its_staging_removed(tmp_path):
    """Killed between the two renames (the target moved aside, the new one not yet in):
    the next run restores the old directory before anything else, and removes staging."""
    out = tmp_path / "r"
    _write(out, {"a.csv": "old\n"})
    old = snapshot(out)
    os.rename(out, tmp_path / ".r.backup-999999")
    (tmp_path / ".r.staging-999999-abc_12").mkdir()
    (tmp_path / ".r.staging-999999-abc_12" / "a.csv").write_text("half")
    (tmp_path / ".r.staging-1.staging-2-x").mkdir()  # another target's name: not touched
    with pytest.raises(InputError, match=r"died; the previous result is in .*\.r\.backup-999999"):
        load_result(out)
    with pytest.raises(RuntimeError), staged_output(out, job="test"):
        raise RuntimeError("this run fails too")
    assert snapshot(out) == old
    assert debris(tmp_path, "r") == [".r.staging-1.staging-2-x"]


# --------------------------------------------------------------------------- load_result
@pytest.fixture(scope="module")
def perch_result(tmp_path_factory):
    out = tmp_path_factory.mktemp("perch") / "perch"
    write_result(out, perch_job(PerchOptions()))
    return out


def test_load_result_and_replay_refuse_a_directory_without_the_marker(perch_result, tmp_path):
    assert load_result(perch_result).job == "perch"
    copy = tmp_path / "copy"
    copy.mkdir()
    for name, data in snapshot(perch_result).items():
        if name != COMPLETE_MARKER:
            (copy / name).write_bytes(data)
    with pytest.raises(InputError, match="not a complete avianid result"):
        load_result(copy)
    r = run([sys.executable, "-m", "avianid", "replay", str(copy), "--html", str(tmp_path / "x.html")])
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert r.stderr.startswith("avianid: error: ") and "not a complete avianid result" in r.stderr
    assert str(copy) in r.stderr and not (tmp_path / "x.html").exists()


# ------------------------------------------------------------------------- killed runs
@pytest.fixture(scope="module")
def old_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("template") / "map"
    t0 = time.monotonic()
    r = run(map_cmd(out, [10.0]))
    assert r.returncode == 0, r.stderr
    RUN_S["stability-map"] = time.monotonic() - t0  # how long a run takes here: aims kills
    return out


def test_sigkill_at_every_stage_of_the_write_leaves_old_or_new_and_no_debris(old_map, tmp_path):
    """A chain of runs into one --out, each killed at a named point of its write; before
    each pause the previous dead run's debris is gone, and after each kill the target is
    the old directory (same bytes) or the complete new one."""
    out = tmp_path / "map"
    subprocess.run(["cp", "-a", str(old_map), str(out)], check=True)
    current = snapshot(out)

    def only_own(p: Paused, kinds: set[str]) -> None:
        left = debris(tmp_path, "map")
        assert {n.split("-")[0].rsplit(".", 1)[1] for n in left} <= kinds | {"avianid"}, left
        assert all(n.endswith(".avianid-lock") or f"-{p.proc.pid}" in n for n in left), left

    for i, point in enumerate(["staged", "marked", "swap", "staged", "swapped"]):
        angles = [20.0 + i]
        p = Paused(map_cmd(out, angles), point)
        try:
            only_own(p, {"staging"})
            if point != "swapped":  # paused before its exchange: still the previous result
                assert snapshot(out) == current
        finally:
            p.kill()
        if point == "swapped":  # exchanged: the new one is in place, the old one at staging
            assert is_complete_map(out, angles)
            current = snapshot(out)
        else:
            assert snapshot(out) == current
    r = run(map_cmd(out, [45.0]))
    assert r.returncode == 0, r.stderr
    assert is_complete_map(out, [45.0]) and debris(tmp_path, "map") == []


@pytest.mark.parametrize("fraction", [0.6, 0.9, 1.0])
def test_sigkill_at_an_arbitrary_moment_leaves_old_or_new(old_map, tmp_path, fraction):
    """Killed at a fraction of a typical run's duration (late: the writing is at the end)."""
    out = tmp_path / "map"
    subprocess.run(["cp", "-a", str(old_map), str(out)], check=True)
    old = snapshot(out)
    proc = subprocess.Popen(map_cmd(out, [33.0]), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=_env(), cwd=ROOT)
    try:
        proc.wait(timeout=fraction * RUN_S["stability-map"])
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    assert out.exists()  # the exchange is one step: never missing
    assert snapshot(out) == old or is_complete_map(out, [33.0])
    r = run(map_cmd(out, [34.0]))
    assert r.returncode == 0, r.stderr
    assert is_complete_map(out, [34.0]) and debris(tmp_path, "map") == []


def test_a_second_run_into_a_directory_being_written_exits_2_at_once(old_map, tmp_path):
    out = tmp_path / "map"
    subprocess.run(["cp", "-a", str(old_map), str(out)], check=True)
    old = snapshot(out)
    first = Paused(map_cmd(out, [50.0]), "marked")
    try:
        r = run(map_cmd(out, [60.0]))
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
        assert "another avianid run is writing" in r.stderr and str(out) in r.stderr
        assert snapshot(out) == old
    finally:
        first.kill()


def test_cli_refuses_a_foreign_out_before_working_and_force_replaces_it(tmp_path):
    out = tmp_path / "notes"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    r = run(map_cmd(out, [30.0]))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "not an avianid result" in r.stderr and "--force" in r.stderr
    assert snapshot(out) == {"notes.txt": b"mine"} and debris(tmp_path, "notes") == []
    r = run(map_cmd(out, [30.0], "--force"))
    assert r.returncode == 0, r.stderr
    assert is_complete_map(out, [30.0]) and debris(tmp_path, "notes") == []


def test_without_an_atomic_exchange_two_renames_replace_the_directory(tmp_path, monkeypatch):
    """Where the file system cannot exchange two directories, the old one is set aside under
    the backup name, the new one renamed in, and the backup deleted."""
    from avianid.jobs import files

    out = tmp_path / "r"
    with staged_output(out, job="test") as stage:
        (stage / "a.csv").write_text("old\n")
    monkeypatch.setattr(files, "_exchange", lambda a, b: False)
    with staged_output(out, job="test") as stage:
        (stage / "a.csv").write_text("new\n")
    assert (out / "a.csv").read_text() == "new\n" and read_marker(out) is not None
    assert debris(tmp_path, "r") == []


def test_a_replaced_file_is_all_or_nothing_and_shared_like_a_new_file(tmp_path):
    """replaced_file (every single-file output: landmarks --out, export-mjcf, HTML replays,
    sweep tables): the mode of an ordinary new file under the umask, the old file kept
    whole when the writing fails, no temporary file left either way."""
    from avianid._files import replaced_file

    target = tmp_path / "out.txt"
    target.write_text("old", encoding="utf-8")
    old_mask = os.umask(0o027)
    try:
        with pytest.raises(RuntimeError), replaced_file(target) as tmp:
            tmp.write_text("half", encoding="utf-8")
            raise RuntimeError("the writer failed")
        assert target.read_text(encoding="utf-8") == "old"
        with replaced_file(target) as tmp:
            tmp.write_text("new", encoding="utf-8")
    finally:
        os.umask(old_mask)
    assert target.read_text(encoding="utf-8") == "new"
    assert target.stat().st_mode & 0o777 == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
