"""The runtime player (gaitdsl.runtime): loading, interpolation, wraps, switching, no allocation."""

import ast
import math
import shutil
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_gaitc

from gaitdsl import runtime as rt
from gaitdsl.runtime import Library, Player, RouteError, load_table, make_table

TWO_PI = 2 * math.pi


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    """tripod, stair, walk and the transitions tripod→stair and stair→walk, compiled to npz + json."""
    d = tmp_path_factory.mktemp("tables")
    env = {"PYTHONPATH": str(ROOT)}  # run from a temp folder: find this checkout's gaitdsl
    for a, b, extra in (("@rhex/tripod.gait", "@rhex/stair.gait", []),
                        ("@rhex/stair.gait", "@rhex/walks.gait", ["--to", "walk"])):
        r = run_gaitc("transition", a, b, *extra, "-o", d / f"{Path(a).stem}_{Path(b).stem}.gait", cwd=d, env=env)
        assert r.returncode == 0, r.stderr
    out = d / "out"
    r = run_gaitc("compile", "@rhex/tripod.gait", "@rhex/stair.gait", "@rhex/walks.gait",
                  d / "tripod_stair.gait", d / "stair_walks.gait", "-o", out, "-f", "npz", "-f", "json", cwd=d, env=env)
    assert r.returncode == 0, r.stderr
    for n in ("walk_slow", "walk_fast", "jog"):  # keep the library small and known
        for ext in ("npz", "json"):
            (out / f"{n}.{ext}").unlink()
    return out


def frames(p, n, dt=0.001):
    pos, vel, con, mode = [], [], [], []
    for _ in range(n):
        f = p.step(dt)
        pos.append(f.position.copy())
        vel.append(f.velocity.copy())
        con.append(f.contact.copy())
        mode.append(p.in_transition)
    return np.array(pos), np.array(vel), np.array(con), np.array(mode)


def test_npz_with_report_and_json_alone_load_the_same(tables):
    a = load_table(tables / "tripod.npz")
    b = load_table(tables / "tripod.json")
    assert a.kind == b.kind == "gait" and a.name == b.name == "tripod"
    assert a.period_s == b.period_s == 0.53
    assert a.legs == b.legs == ("1", "2", "3", "4", "5", "6") and a.joints == b.joints == ("hip",)
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.velocity, b.velocity)
    np.testing.assert_array_equal(a.contact, b.contact)
    np.testing.assert_array_equal(a.turns, np.full((6, 1), TWO_PI))  # rotary hip: one turn per cycle
    t = load_table(tables / "tripod_to_stair.npz")
    u = load_table(tables / "tripod_to_stair.json")
    assert (t.kind, t.source, t.target) == (u.kind, u.source, u.target) == ("transition", "tripod", "stair")
    assert t.duration_s == u.duration_s and t.target_period_s == u.target_period_s < 0.8  # speed-matched


def test_npz_alone_needs_its_metadata(tables, tmp_path):
    shutil.copy(tables / "tripod.npz", tmp_path / "tripod.npz")
    with pytest.raises(ValueError, match="period_s"):
        load_table(tmp_path / "tripod.npz")
    assert load_table(tmp_path / "tripod.npz", period_s=0.53).period_s == 0.53
    shutil.copy(tables / "tripod_to_stair.npz", tmp_path / "t.npz")
    with pytest.raises(ValueError, match="duration_s|from|source_phase"):
        load_table(tmp_path / "t.npz")


def test_gait_plays_its_table_and_interpolates(tables):
    lib = Library.load_dir(tables)
    g = lib.gaits["tripod"]
    n = g.samples
    p = Player(lib, "tripod")
    dt = g.period_s / n  # one sample per step: the player lands on the samples
    for k in range(1, 3 * n + 1):
        f = p.step(dt)
        kk = k % n
        cyc = k // n
        exp = g.position[kk] + cyc * g.turns
        assert np.allclose(f.position, exp, atol=1e-7), k
        assert np.array_equal(f.contact, g.contact[kk]) or abs(p.phase * n - round(p.phase * n)) < 1e-6
    # half-way between samples: the mean of the neighbours
    p = Player(lib, "tripod", phase=(10.5 / n))
    np.testing.assert_allclose(p.frame.position, (g.position[10] + g.position[11]) / 2, atol=1e-12)
    np.testing.assert_array_equal(p.frame.contact, g.contact[10])


def test_rotary_output_is_continuous_and_gains_a_turn_per_cycle(tables):
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    T = p.period_s
    pos, vel, _, _ = frames(p, 5000)
    steps = np.diff(pos, axis=0)
    assert np.all(steps > 0)  # a Buehler clock only moves forward: no wrap ever steps back 2π
    assert steps.max() <= np.abs(vel).max() * 0.001 * 1.01
    # one period later every hip is exactly one revolution further
    k = int(round(T / 0.001 * 3))  # 3 periods = 1590 steps, an integer number of ms
    np.testing.assert_allclose(pos[k:] - pos[:-k], 3 * TWO_PI, atol=1e-6)
    assert pos[-1, 0, 0] - pos[0, 0, 0] > 9 * TWO_PI


def test_transition_starts_at_source_phase_and_target_runs_at_its_target_period(tables):
    lib = Library.load_dir(tables)
    tr = lib.transitions["tripod_to_stair"]
    p = Player(lib, "tripod", phase=0.0)
    route = p.request("stair")
    assert [h.transition for h in route] == ["tripod_to_stair"]
    wait = (tr.source_phase % 1.0) * 0.53
    assert route[0].wait_s == pytest.approx(wait)
    pos, vel, con, mode = frames(p, 2000)
    times = [t for t, _, _ in p.history]
    assert [k for _, k, _ in p.history] == ["gait", "transition", "gait"]
    assert times[1] == pytest.approx(wait, abs=1e-12)
    assert times[2] == pytest.approx(wait + tr.duration_s, abs=1e-12)
    assert p.gait == "stair" and not p.in_transition
    assert p.period_s == pytest.approx(tr.target_period_s) and p.period_s != 0.8
    end_phase = (tr.target_phase + tr.duration_s / tr.target_period_s) % 1.0
    assert p.phase == pytest.approx((end_phase + (2.0 - times[2]) / tr.target_period_s) % 1.0, abs=1e-9)
    # in the transition the player plays the transition table (up to whole turns)
    k = int(math.floor((wait + 0.2) / 0.001)) - 1  # frame at t = (k+1) ms
    t_in = (k + 1) * 0.001 - wait
    x = t_in / tr.duration_s * (tr.samples - 1)
    i = int(x)
    exp = tr.position[i] + (tr.position[i + 1] - tr.position[i]) * (x - i)
    d = pos[k] - exp
    np.testing.assert_allclose(d - np.round(d / TWO_PI) * TWO_PI, 0, atol=1e-9)
    np.testing.assert_array_equal(con[k], tr.contact[i])
    assert mode[k]
    # continuity throughout, against the fastest motion any of the three tables asks for
    vmax = max(np.abs(lib.gaits["tripod"].velocity).max(), np.abs(tr.velocity).max(),
               np.abs(lib.gaits["stair"].velocity).max() * 0.8 / tr.target_period_s)
    assert np.abs(np.diff(pos, axis=0)).max() <= vmax * 0.001 * 1.01
    # the stair table is played faster: velocities scaled by nominal / played period
    g = lib.gaits["stair"]
    assert np.abs(vel[-1]).max() > 0
    s = p.phase * g.samples
    i = int(s)
    np.testing.assert_allclose(vel[-1], (g.velocity[i] + (g.velocity[i + 1] - g.velocity[i]) * (s - i))
                               * 0.8 / p.period_s, rtol=1e-9)


def test_chain_is_found_and_time_scaled(tables):
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    route = p.request("walk")  # no tripod→walk: tripod→stair→walk
    assert [h.transition for h in route] == ["tripod_to_stair", "stair_to_walk"]
    s2w = lib.transitions["stair_to_walk"]
    t2s = lib.transitions["tripod_to_stair"]
    # stair runs at its speed-matched period, so stair→walk (computed at 0.8 s) is replayed scaled
    assert route[1].scale == pytest.approx(t2s.target_period_s / 0.8)
    assert route[1].target_period_s == pytest.approx(s2w.target_period_s * route[1].scale)
    pos, vel, _, _ = frames(p, 4000)
    assert [n for _, _, n in p.history] == ["tripod", "tripod_to_stair", "stair", "stair_to_walk", "walk"]
    assert p.period_s == pytest.approx(route[1].target_period_s)
    vmax = np.abs(vel).max()
    assert np.abs(np.diff(pos, axis=0)).max() <= vmax * 0.001 * 1.05
    with pytest.raises(RouteError, match="time scaling is off"):
        Player(lib, "tripod", time_scaling=False).request("walk")
    with pytest.raises(RouteError, match="no transition"):
        Player(lib, "walk").request("tripod")
    with pytest.raises(RouteError, match="unknown gait"):
        p.request("moonwalk")


def _synthetic(name, kind, **meta):
    s = 4
    pos = np.zeros((s, 1, 1))
    con = np.ones((s, 1), dtype=np.uint8)
    grid = np.arange(s) / s if kind == "gait" else np.linspace(0, meta["duration_s"], s)
    info = dict(name=name, **meta)
    return make_table(kind, info, grid, pos, pos.copy(), con, ("1",), ("q",))


def test_route_prefers_the_quickest_chain():
    def tr(name, a, b, dur, sp=0.0):
        return _synthetic(name, "transition", **{"from": a, "to": b}, source_phase=sp, target_phase=0.0,
                          source_period_s=1.0, target_period_s=1.0, duration_s=dur)

    lib = Library([_synthetic(n, "gait", period_s=1.0) for n in "ABC"]
                  + [tr("AB", "A", "B", 5.0), tr("AC", "A", "C", 1.0), tr("CB", "C", "B", 1.0)])
    assert [h.transition for h in lib.route("A", 0.0, 1.0, "B")] == ["AC", "CB"]
    lib.add(tr("AB_fast", "A", "B", 1.5))
    assert [h.transition for h in lib.route("A", 0.0, 1.0, "B")] == ["AB_fast"]
    # waiting counts: a direct hop that starts 0.9 cycle from now loses to one starting now
    lib.add(tr("AB_late", "A", "B", 0.1, sp=0.9))
    lib.add(tr("AB_now", "A", "B", 0.5, sp=0.0))
    assert [h.transition for h in lib.route("A", 0.0, 1.0, "B")] == ["AB_now"]
    assert [h.transition for h in lib.route("A", 0.85, 1.0, "B")] == ["AB_late"]
    assert lib.route("A", 0.0, 1.0, "A") == []


def test_library_rejects_a_transition_that_does_not_join_its_gaits(tables, tmp_path):
    for n in ("tripod", "stair", "tripod_to_stair"):
        for ext in ("npz", "json"):
            shutil.copy(tables / f"{n}.{ext}", tmp_path / f"{n}.{ext}")
    Library.load_dir(tmp_path)  # consistent
    bad = load_table(tmp_path / "tripod_to_stair.npz", source_phase=0.3)  # not where it was computed
    lib = Library([load_table(tmp_path / "tripod.npz"), load_table(tmp_path / "stair.npz"), bad])
    with pytest.raises(ValueError, match="start"):
        lib.check()


def test_request_during_a_transition_plans_from_its_end(tables):
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    p.request("stair")
    while not p.in_transition:
        p.step(0.001)
    route = p.request("walk")
    assert [h.transition for h in route] == ["stair_to_walk"]
    for _ in range(4000):
        p.step(0.001)
    assert [n for _, _, n in p.history] == ["tripod", "tripod_to_stair", "stair", "stair_to_walk", "walk"]


def test_big_steps_cross_whole_switches(tables):
    """One step longer than a whole transition still passes through it, in order."""
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    p.request("walk")
    p.step(10.0)
    assert p.gait == "walk" and [n for _, _, n in p.history][-1] == "walk"
    q = Player(lib, "tripod")
    q.request("walk")
    for _ in range(10000):
        q.step(0.001)
    assert p.phase == pytest.approx(q.phase, abs=1e-6)
    np.testing.assert_allclose(p.frame.position, q.frame.position, atol=1e-5)


def test_step_allocates_nothing(tables):
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    p.request("stair")
    for _ in range(1000):
        p.step(0.001)  # warm up (includes the switch)
    assert not p.in_transition
    f0 = p.frame
    pos0 = f0.position
    tracemalloc.start()
    try:
        for _ in range(100):
            p.step(0.001)
        a = tracemalloc.take_snapshot()
        for _ in range(20000):
            f = p.step(0.001)
        b = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    grown = sum(s.size_diff for s in b.compare_to(a, "filename") if "tracemalloc" not in s.traceback[0].filename)
    assert grown < 2048, grown  # 20 000 steps: nothing kept (a leak of even 1 byte/step would show)
    assert f is f0 and f.position is pos0  # the same buffers every time


def test_step_is_fast_enough_for_a_1khz_loop(tables):
    lib = Library.load_dir(tables)
    p = Player(lib, "tripod")
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(20000):
            p.step(0.001)
        best = min(best, (time.perf_counter() - t0) / 20000)
    assert best < 100e-6, f"{best * 1e6:.1f} µs per step"  # < 10 % of a 1 ms budget, even on a slow runner


def test_runtime_stands_alone(tmp_path):
    """Copied alone next to a script, the module imports and plays with numpy only."""
    tree = ast.parse((ROOT / "gaitdsl" / "runtime.py").read_text(encoding="utf-8"))
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {(n.module or "").split(".")[0] for n in ast.walk(tree)
                 if isinstance(n, ast.ImportFrom) and n.level == 0}
    assert not any(isinstance(n, ast.ImportFrom) and n.level for n in ast.walk(tree))  # no relative import
    assert imported <= {"__future__", "heapq", "json", "math", "os", "dataclasses", "numpy"}, imported
    shutil.copy(ROOT / "gaitdsl" / "runtime.py", tmp_path / "runtime.py")
    code = ("import sys, numpy as np, runtime as rt\n"
            "g = rt.make_table('gait', {'name': 'g', 'period_s': 1.0}, np.arange(4) / 4,"
            " np.arange(4.0).reshape(4, 1, 1) * np.pi / 2, np.full((4, 1, 1), 2 * np.pi), np.ones((4, 1), 'u1'),"
            " ('1',), ('hip',))\n"
            "p = rt.Player(rt.Library([g]), 'g')\n"
            "x = [float(p.step(0.125).position[0, 0]) for _ in range(16)]\n"
            "assert all(b > a for a, b in zip(x, x[1:])), x\n"
            "assert abs(x[-1] - 4 * np.pi) < 1e-12, x[-1]\n"
            "assert not any(m.startswith('gaitdsl') for m in sys.modules), 'imported gaitdsl'\n"
            "assert not any(m in sys.modules for m in ('lark', 'pydantic', 'typer', 'matplotlib'))\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "PYTHONNOUSERSITE": "1"})
    assert r.returncode == 0, r.stderr


def test_bad_dt_and_unknown_start(tables):
    lib = Library.load_dir(tables)
    with pytest.raises(RouteError):
        Player(lib, "nope")
    p = Player(lib, "tripod")
    for bad in (-0.001, float("nan")):
        with pytest.raises(ValueError):
            p.step(bad)
    assert rt.__all__
