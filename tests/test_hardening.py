"""Resource limits, atomic outputs under SIGKILL, and determinism of transition outputs."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT

import gaitdsl
from gaitdsl import api
from gaitdsl.check import MAX_LEGS
from gaitdsl.compile import MAX_SAMPLES
from gaitdsl.emit import remove_stale_temps, write_all
from gaitdsl.loader import MAX_FILE_BYTES, UsageError

TRIPOD = (ROOT / "gaits" / "rhex" / "tripod.gait").as_posix()


def gaitc(*args, cwd=None, env=None):
    e = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    e.pop("GAITC_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "gaitdsl.cli", *map(str, args)], cwd=cwd or ROOT,
                          capture_output=True, text=True, env=e, timeout=300)


def robot(n_legs: int, joints: str = "joint hip rotary") -> str:
    legs = "".join(f"  leg {i}\n" for i in range(n_legs))
    return "robot r {\n" + legs + f"  {joints}\n  valid when stance >= 0\n}}\n"


# ----------------------------------------------------------------- limits

def test_legs_at_the_limit_are_fine_and_one_more_is_g502(tmp_path):
    f = tmp_path / "r.gait"
    f.write_text(robot(MAX_LEGS), encoding="utf-8")
    assert gaitdsl.check([f.as_posix()]).diagnostics == []
    f.write_text(robot(MAX_LEGS + 1), encoding="utf-8")
    (d,) = gaitdsl.check([f.as_posix()]).diagnostics
    assert (d.code, d.span.line, d.span.column) == ("G502", 1, 7)
    assert str(MAX_LEGS) in d.message


def test_thousands_of_legs_are_refused_fast(tmp_path):
    f = tmp_path / "r.gait"
    f.write_text(robot(20_000), encoding="utf-8")
    t0 = time.monotonic()
    codes = [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics]
    assert codes == ["G502"]
    assert time.monotonic() - t0 < 20


def test_file_size_limit_is_by_bytes_not_characters(tmp_path):
    """A file of multi-byte characters under the limit in characters but over it in bytes."""
    f = tmp_path / "u.gait"
    f.write_text("robot r { leg 1 }\n# " + "é" * (MAX_FILE_BYTES // 2) + "\n", encoding="utf-8")
    assert len(f.read_text(encoding="utf-8")) < MAX_FILE_BYTES < f.stat().st_size
    assert [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics] == ["G501"]


@pytest.mark.parametrize("samples", [str(MAX_SAMPLES + 1), "10000000000", "-5", "0"])
def test_samples_out_of_range_exit_2_with_a_message(tmp_path, samples):
    p = gaitc("compile", TRIPOD, "-o", tmp_path / "o", "--samples", samples, cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "samples" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "o").exists()


def test_samples_times_table_size_is_bounded_exit_2(tmp_path):
    """MAX_SAMPLES of a 6-leg gait would take gigabytes in every format: refused up front."""
    p = gaitc("compile", TRIPOD, "-o", tmp_path / "o", "--samples", str(MAX_SAMPLES), "-f", "csv", cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "values" in p.stderr and f"{api.MAX_TABLE_VALUES:,}" in p.stderr
    assert not (tmp_path / "o").exists()


def test_table_value_limit_boundary(tmp_path):
    res = gaitdsl.check([TRIPOD])
    per_sample = 6 * 1
    ok = api.MAX_TABLE_VALUES // per_sample
    with pytest.raises(UsageError):
        api.compile_outputs(res, tmp_path, ["json"], samples=ok + 1)
    # at the limit the check passes (only the cheap npz is built, to keep the test quick)
    outs = api.compile_outputs(res, tmp_path, ["npz"], samples=ok)
    assert [p.name for p, _ in outs] == ["tripod.npz"]


def test_import_depth_limit_with_a_cycle_free_diamond(tmp_path):
    """Each file imports the next two: depth bounded, every file loaded once (no blow-up)."""
    n = 40
    for i in range(n):
        imps = "".join(f'import "f{j}.gait"\n' for j in (i + 1, i + 2) if j < n)
        (tmp_path / f"f{i}.gait").write_text(imps + (f"robot r{i} {{ leg 1 }}\n"), encoding="utf-8")
    t0 = time.monotonic()
    res = gaitdsl.check([(tmp_path / "f0.gait").as_posix()])
    assert res.diagnostics == []
    assert len(res.checked.program.files) == n
    assert time.monotonic() - t0 < 10


def test_deep_braces_and_parentheses_are_syntax_errors_not_crashes(tmp_path):
    f = tmp_path / "b.gait"
    for text in ["{" * 100_000, "robot r { leg 1 at " + "(" * 100_000 + " }", "robot r { valid when " + "(" * 100_000]:
        f.write_text(text, encoding="utf-8")
        ds = gaitdsl.check([f.as_posix()]).diagnostics
        assert ds and all(d.span and d.span.line >= 1 for d in ds)
        assert {d.code for d in ds} <= {"G102", "G103", "G504"}


def test_a_long_value_list_is_one_g301(tmp_path):
    f = tmp_path / "v.gait"
    f.write_text(robot(2) + "gait g on r { period 1 s duty 0.5 offset " + "0 " * 200_000
                 + "shape hip = buehler(sweep 1 rad, center 0 rad) }\n", encoding="utf-8")
    codes = [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics]
    assert codes == ["G301"]


# ----------------------------------------------------------------- atomic outputs

FORMATS = ["-f", "json", "-f", "csv", "-f", "npz", "-f", "c", "-f", "yaml"]


def _many_gaits(folder: Path, n: int) -> Path:
    body = (ROOT / "gaits" / "rhex" / "tripod.gait").read_text(encoding="utf-8").split("gait tripod", 1)[1]
    (folder / "rhex.gait").write_text((ROOT / "gaits" / "rhex" / "rhex.gait").read_text(encoding="utf-8"),
                                      encoding="utf-8")
    f = folder / "many.gait"
    f.write_text('import "rhex.gait"\n' + "".join(f"gait g{i:03d}" + body for i in range(n)), encoding="utf-8")
    return f


def _old_outputs(out: Path, n: int) -> dict[str, bytes]:
    out.mkdir()
    old = {}
    for i in range(n):
        for ext in ("json", "csv", "npz", "h", "yaml"):
            name = f"g{i:03d}.{ext}"
            old[name] = f"old {name}\n".encode()
            (out / name).write_bytes(old[name])
    return old


def _check_after_kill(out: Path, old: dict[str, bytes]) -> list[str]:
    names = sorted(p.name for p in out.iterdir())
    visible = [n for n in names if not n.startswith(".")]
    hidden = [n for n in names if n.startswith(".")]
    assert visible == sorted(old), "a killed run left a visible stray file"
    for n in hidden:  # only the writer's own hidden temps may remain
        assert n.endswith(".tmp") and any(n.startswith(f".{o}.") for o in old), n
    for n in visible:
        data = (out / n).read_bytes()
        assert data == old[n] or (n.endswith(".json") and json.loads(data)["gaitc"] == 1) or len(data) > len(old[n]), n
    return hidden


def test_sigkill_while_writing_leaves_old_outputs_whole(tmp_path):
    n = 30
    src = _many_gaits(tmp_path, n)
    out = tmp_path / "out"
    old = _old_outputs(out, n)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "gaitdsl.cli", "compile", src.name, "-o", "out", *FORMATS,
                             "--samples", "1000"], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    saw_temp = False
    while time.monotonic() < deadline and proc.poll() is None:
        if any(p.name.endswith(".tmp") for p in out.iterdir()):
            saw_temp = True
            break
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if not saw_temp:
        pytest.skip("the run finished before its write phase could be caught")
    hidden = _check_after_kill(out, old)
    # no rename happened before every temp was written: old files are all still the old bytes
    assert all((out / k).read_bytes() == v for k, v in old.items())
    # a later run into the same folder removes the killed run's temps and writes everything
    p = gaitc("compile", TRIPOD, "-o", out, "-f", "json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    left = [x.name for x in out.iterdir() if x.name.startswith(".")]
    assert left == [], (hidden, left)


def test_sigkill_during_computation_changes_nothing(tmp_path):
    src = _many_gaits(tmp_path, 10)
    out = tmp_path / "out"
    old = _old_outputs(out, 10)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "gaitdsl.cli", "compile", src.name, "-o", "out", *FORMATS,
                             "--samples", "20000"], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(2.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert sorted(p.name for p in out.iterdir() if not p.name.endswith(".tmp")) == sorted(old)
    assert all((out / k).read_bytes() == v for k, v in old.items())


def test_failed_write_removes_its_temps_and_touches_nothing(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.json").write_bytes(b"old a")
    (out / "b.json").mkdir()  # a folder where a file must go: os.replace fails
    with pytest.raises(OSError):
        write_all([(out / "a.json", b"new a"), (out / "b.json", b"new b")])
    assert (out / "a.json").read_bytes() == b"old a"
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "b.json"]


def test_stale_temps_of_dead_processes_only_are_removed(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".x.json.{dead.pid}.abc123.tmp"
    live = tmp_path / f".x.json.{os.getppid()}.abc123.tmp"
    other = tmp_path / ".hidden_user_file.tmp"
    for f in (stale, live, other):
        f.write_bytes(b"t")
    assert remove_stale_temps(tmp_path) == [stale]
    assert live.exists() and other.exists() and not stale.exists()


# ----------------------------------------------------------------- determinism (what test_cli lacks)

def _digests(folder: Path) -> dict[str, str]:
    return {f.name: hashlib.sha256(f.read_bytes()).hexdigest() for f in sorted(folder.iterdir())}


def test_transition_file_and_its_outputs_are_deterministic(tmp_path):
    runs = []
    for i, seed in enumerate(["0", "1", "12345"]):
        d = tmp_path / f"run{i}"
        d.mkdir()
        # relative paths: `source` in the outputs is the path as given
        p = gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", "t.gait",
                  env={"PYTHONHASHSEED": seed}, cwd=d)
        assert p.returncode == 0, p.stderr
        q = gaitc("compile", "t.gait", "-o", "out", *FORMATS, "--samples", "300",
                  env={"PYTHONHASHSEED": seed}, cwd=d)
        assert q.returncode == 0, q.stderr
        r = gaitc("report", "--format", "json", "t.gait", env={"PYTHONHASHSEED": seed}, cwd=d)
        runs.append(((d / "t.gait").read_bytes(), _digests(d / "out"), r.stdout))
    assert set(runs[0][1]) == {f"tripod_to_stair.{e}" for e in ("json", "csv", "npz", "h", "yaml")}
    assert runs[0] == runs[1] == runs[2]
