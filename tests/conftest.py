import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

import gaitdsl.transition.problem as _transition_problem  # noqa: E402

_transition_problem.STRICT_SOLVER = True  # a model CP-SAT refuses fails the test instead of falling back


def run_gaitc(*args, cwd=None, env=None, input=None):
    """Run the gaitc CLI in a subprocess (as a user would) and return the CompletedProcess."""
    e = dict(os.environ)
    e.pop("GAITC_DEBUG", None)
    if env:
        e.update(env)
    return subprocess.run([sys.executable, "-m", "gaitdsl.cli", *map(str, args)], cwd=cwd or ROOT,
                          capture_output=True, text=True, env=e, input=input, timeout=300)


@pytest.fixture
def gaitc():
    return run_gaitc


@pytest.fixture
def write(tmp_path):
    """write("name.gait", text) -> path, inside a fresh temp folder."""

    def _write(name, text):
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
        return p

    return _write


RHEX = (ROOT / "gaits" / "rhex" / "rhex.gait").as_posix()


def cli_imports(*args, cwd=None) -> tuple[int, set[str]]:
    """Run the gaitc CLI as a user would, under `python -X importtime`, and return its exit
    status and every module it imported (importtime reports each as it is imported, so this
    works although gaitc ends with os._exit)."""
    e = dict(os.environ)
    e.pop("GAITC_DEBUG", None)
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "gaitdsl.cli", *map(str, args)], cwd=cwd or ROOT,
                       capture_output=True, text=True, env=e, timeout=300)
    mods = {line.split("|")[-1].strip() for line in p.stderr.splitlines() if line.startswith("import time:")}
    return p.returncode, mods
