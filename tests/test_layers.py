"""The package's layering holds: imports go one way down, and modules stay small.

The layers contract lives in ``pyproject.toml`` (``[tool.importlinter]``): cli > studies >
viz > jobs > simulate > dynamics > kinematics > model > analytic > stability >
conventions | _paths > errors; a module may import from its own layer or the layers below.
``lint-imports`` (import-linter) checks it; the second test shows that the check has
teeth by breaking the rule in a copy of the package.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "avianid"
MAX_MODULE_LINES = 650

_LINT_IMPORTS = ("import sys; from importlinter.cli import lint_imports_command; "
                 "sys.exit(lint_imports_command())")


def _lint_imports(project: Path) -> subprocess.CompletedProcess:
    """Run ``lint-imports`` on the package and ``pyproject.toml`` found in ``project``.

    project: directory holding ``avianid/`` and ``pyproject.toml``
    """
    env = {**os.environ, "PYTHONPATH": str(project)}
    return subprocess.run(
        [sys.executable, "-c", _LINT_IMPORTS, "--no-cache", "--no-logo", str(project / "pyproject.toml")],
        cwd=project, env=env, capture_output=True, text=True, timeout=300,
    )


def _copy_project(dest: Path) -> Path:
    """Copy the package and its ``pyproject.toml`` into ``dest`` (no caches)."""
    shutil.copytree(PACKAGE, dest / "avianid", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy2(ROOT / "pyproject.toml", dest / "pyproject.toml")
    return dest


def test_layers_contract_is_kept():
    r = _lint_imports(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "1 kept, 0 broken" in r.stdout, r.stdout


def test_a_lower_layer_importing_a_higher_one_breaks_the_contract(tmp_path):
    project = _copy_project(tmp_path)
    assert _lint_imports(project).returncode == 0
    bird = project / "avianid" / "model" / "bird.py"
    bird.write_text(bird.read_text(encoding="utf-8")
                    + "\nfrom ..jobs import perch  # the model layer reaching up into a job\n",
                    encoding="utf-8")
    r = _lint_imports(project)
    assert r.returncode != 0, r.stdout
    assert "BROKEN" in r.stdout and "0 kept, 1 broken" in r.stdout, r.stdout
    assert "avianid.model.bird -> avianid.jobs" in r.stdout, r.stdout


def _long_modules() -> dict[str, int]:
    lines = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        n = len(path.read_text(encoding="utf-8").splitlines())
        if n > MAX_MODULE_LINES:
            lines[path.relative_to(ROOT).as_posix()] = n
    return lines


def test_no_module_exceeds_650_lines():
    assert _long_modules() == {}


MAX_CLASS_LINES = 300


def test_no_class_exceeds_300_lines():
    import ast

    long = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and node.end_lineno - node.lineno + 1 > MAX_CLASS_LINES:
                long[f"{path.relative_to(ROOT).as_posix()}:{node.name}"] = node.end_lineno - node.lineno + 1
    assert long == {}
