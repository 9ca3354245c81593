"""Install from the wheel into a fresh virtual environment and run gaitc from an empty folder.

Slow (it builds a wheel and installs its dependencies from PyPI): marked `slow`, skipped
when building is impossible or there is no network.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def _network() -> bool:
    try:
        socket.create_connection(("pypi.org", 443), timeout=5).close()
        return True
    except OSError:
        return False


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    p = subprocess.run([sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "--no-build-isolation",
                        "-w", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    wheels = list(out.glob("gaitdsl-*.whl"))
    if p.returncode != 0 or not wheels:
        pytest.skip(f"cannot build the wheel here: {p.stderr[-500:]}")
    return wheels[0]


def test_wheel_carries_the_grammar_and_the_libraries(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "gaitdsl/_data/grammar/gait.lark" in names
    assert "gaitdsl/_data/gaits/rhex/rhex.gait" in names
    assert "gaitdsl/_data/gaits/rhex/tripod.gait" in names
    assert "gaitdsl/cli/__init__.py" in names and "gaitdsl/transition/search.py" in names
    assert not [n for n in names if n.startswith("tests/") or "__pycache__" in n]


def test_installed_gaitc_checks_the_bundled_library_from_an_empty_folder(wheel, tmp_path):
    if not _network():
        pytest.skip("no network to install the dependencies from PyPI")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    py = env_dir / "bin" / "python"
    p = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(wheel)], capture_output=True, text=True,
                       timeout=1200)
    if p.returncode != 0 and ("Could not find a version" in p.stderr or "NewConnectionError" in p.stderr):
        pytest.skip(f"dependencies not installable: {p.stderr[-300:]}")
    assert p.returncode == 0, p.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "GAITC_DEBUG", "VIRTUAL_ENV")}
    gaitc = env_dir / "bin" / "gaitc"
    q = subprocess.run([str(gaitc), "check", "validity", "@rhex"], cwd=empty, capture_output=True, text=True,
                       env=env, timeout=300)
    assert q.returncode == 0, q.stderr
    assert "@rhex/tripod.gait" in q.stdout
    # it really is the installed copy, not this checkout
    r = subprocess.run([str(py), "-c", "import gaitdsl, sys; print(gaitdsl.__file__)"], cwd=empty,
                       capture_output=True, text=True, env=env, timeout=60)
    assert str(env_dir) in r.stdout and str(ROOT) not in r.stdout
    assert list(empty.iterdir()) == []
