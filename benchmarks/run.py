#!/usr/bin/env python
"""gaitc benchmarks: every row is a ratio against a baseline measured in the same run.

    python benchmarks/run.py [--quick] [--json OUT.json]

Prints a table and writes JSON (default benchmarks/results.json) with the machine it ran on.
Rows (see benchmarks/README.md for what each measures and why the baseline is fair):

  cli          `gaitc check validity gaits/rhex/tripod.gait`, median wall time, against
               `python -c "import numpy, lark, pydantic, typer"`            target ≤ 1.5×
  stance       exact `stance_intervals` on random 6–24-leg gaits, against sampling each gait
               at 10,000 phases with numpy                                  target < 1×
  table        `table_of` samples/s for a 6-leg, 2-joint gait at 100,000 samples, against one
               vectorised numpy expression of the same shapes                target ≤ 2×
  transition   `transition.search` per ordered pair of a library; on random 4-leg pairs against
               a plain 12-shift grid search (objective must be at least as good) target ≥ 100×
  scaling      search time vs legs (6, 8, 12, 24) and max_cycles (1..4)     (reported only)
  player       µs per `gaitdsl.runtime.Player.step` at 1 kHz against reading one numpy table row
  lsp          `gaitc lsp`: a change to a 300-line file until its diagnostics are published, against
               the whole in-process check of the same file                   target ≤ 100 ms

Timing targets are never asserted by the tests (machines are noisy); `met` in the JSON says
whether this run met them.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import platform
import random
import statistics
import subprocess
import sys
import tempfile
import time
from fractions import Fraction as F
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import gaitdsl  # noqa: E402
from gaitdsl.api import table_of  # noqa: E402
from gaitdsl.stance import stance_intervals  # noqa: E402
from gaitdsl.transition.reference import grid_best  # noqa: E402  (the brute force the tests use too)

# ----------------------------------------------------------------------------- helpers

def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def source_state() -> dict:
    """The commit measured, and whether the working tree had uncommitted changes."""
    def git(*a):
        r = subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": git("rev-parse", "HEAD"), "dirty": bool(status) if status is not None else None,
            "modified": status.splitlines() if status else []}


def best_of(fn, repeat: int) -> float:
    """Minimum wall time of `repeat` calls (the least disturbed by a noisy machine)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def row(name, what, value, unit, baseline, baseline_unit, ratio, target, met, **extra) -> dict:
    return {"name": name, "what": what, "value": value, "unit": unit, "baseline": baseline,
            "baseline_unit": baseline_unit, "ratio": ratio, "target": target, "met": met, **extra}


# ----------------------------------------------------------------------------- 1. CLI latency

def bench_cli(quick: bool) -> dict:
    runs = 3 if quick else 9
    gait = ROOT / "gaits" / "rhex" / "tripod.gait"
    env = dict(os.environ)
    env.pop("GAITC_DEBUG", None)
    # as installed: pip byte-compiles a wheel, and the dependencies here load from their
    # cached bytecode, so gaitdsl's must be cached too (in a temp folder, not in the repo),
    # even where the environment sets PYTHONDONTWRITEBYTECODE
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = tempfile.mkdtemp(prefix="gaitc-bench-pyc-")
    cli = [sys.executable, "-m", "gaitdsl.cli", "check", "validity", str(gait)]
    base = [sys.executable, "-c", "import numpy, lark, pydantic, typer"]

    def wall(cmd):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if r.returncode != 0:
            raise RuntimeError(f"{cmd} failed ({r.returncode}): {r.stderr.strip()}")
        return dt

    wall(cli), wall(base)  # warm the file cache and .pyc files
    t_cli, t_base = [], []
    for _ in range(runs):  # interleaved, so slow phases of a noisy machine hit both
        t_cli.append(wall(cli))
        t_base.append(wall(base))
    m_cli, m_base = statistics.median(t_cli), statistics.median(t_base)
    ratio = m_cli / m_base
    return row("cli", "gaitc check validity tripod.gait (median wall)", m_cli * 1e3, "ms",
               m_base * 1e3, "ms (import numpy, lark, pydantic, typer)", ratio, "<= 1.5x", ratio <= 1.5,
               runs=runs, cli_ms=[round(t * 1e3, 1) for t in t_cli], baseline_ms=[round(t * 1e3, 1) for t in t_base])


# ----------------------------------------------------------------------------- 2. stance analysis

def random_gaits(count: int, seed: int = 1):
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        n = rng.randint(6, 24)
        den = rng.choice([20, 100, 360, 1000, 997])
        offs = [F(rng.randrange(-den, 2 * den), den) for _ in range(n)]  # any number, taken mod 1
        duties = [F(rng.randint(0, den), den) for _ in range(n)]  # includes 0 and 1
        out.append((offs, duties))
    return out


def bench_stance(quick: bool) -> dict:
    count = 40 if quick else 10_000
    phases_n = 10_000
    gaits = random_gaits(count)
    floats = [(np.array([float(o) for o in offs]), np.array([float(d) for d in duties])) for offs, duties in gaits]

    def exact():
        mins = []
        for offs, duties in gaits:
            ivs = stance_intervals(offs, duties)
            mins.append(min(iv.mask.bit_count() for iv in ivs))
        return mins

    phases = np.arange(phases_n) / phases_n

    def sampled():
        mins = []
        for offs, duties in floats:
            stance = (phases[:, None] - offs[None, :]) % 1.0 < duties[None, :]
            mins.append(int(stance.sum(axis=1).min()))
        return mins

    t_exact = best_of(exact, 1)
    t_sample = best_of(sampled, 1)
    m_exact, m_sample = exact(), sampled()
    disagree = sum(a != b for a, b in zip(m_exact, m_sample, strict=True))
    ratio = t_exact / t_sample
    return row("stance", f"exact stance_intervals, {count} random 6-24-leg gaits", t_exact / count * 1e6,
               "us/gait", t_sample / count * 1e6, f"us/gait (numpy, {phases_n} phases)", ratio, "< 1x",
               ratio < 1, gaits=count, sampled_min_count_wrong=disagree)


# ----------------------------------------------------------------------------- 3. table compile

TABLE_GAIT = """robot bench {
    leg 1
    leg 2
    leg 3
    leg 4
    leg 5
    leg 6
    joint hip rotary
    joint knee limited(-60 deg, 60 deg)
    valid when stance >= 3
}

gait walk on bench {
    period 0.5 s
    offset 0 0.5 0 0.5 0 0.5
    duty 0.63
    shape hip = buehler(sweep 40 deg, center -10 deg)
    shape knee = keyframes linear {
        stance 0: 0 deg
        stance 1: 20 deg
        flight 0.5: 45 deg
    }
}
"""


def numpy_table(offs, duty, sweep_rad, center, knots_u, knots_r, samples):
    """The same shapes as TABLE_GAIT, as one vectorised numpy expression per joint (floats)."""
    phi = np.arange(samples)[:, None] / samples
    u = (phi - offs[None, :]) % 1.0
    wrapped = phi < offs[None, :]
    st = u < duty
    lo = center - sweep_rad / 2
    flight_rate = (2 * math.pi - sweep_rad) / (1 - duty)
    hip = np.where(st, lo + sweep_rad / duty * u, lo + sweep_rad + flight_rate * (u - duty)) - 2 * math.pi * wrapped
    dhip = np.where(st, sweep_rad / duty, flight_rate)
    knee = np.interp(u, knots_u, knots_r, period=1.0)
    slopes = np.diff(np.append(knots_r, knots_r[0])) / np.diff(np.append(knots_u, knots_u[0] + 1))
    dknee = slopes[np.searchsorted(knots_u, u, side="right") - 1]
    return hip, dhip, knee, dknee, st.astype(np.uint8)


def bench_table(quick: bool, tmp: Path) -> dict:
    samples = 10_000 if quick else 100_000
    p = tmp / "table_bench.gait"
    p.write_text(TABLE_GAIT)
    res = gaitdsl.check([str(p)])
    if res.errors:
        raise RuntimeError([d.message for d in res.errors])
    repeat = 3 if quick else 5
    t_gaitc = best_of(lambda: table_of(res, "walk", samples), repeat)
    offs = np.array([0, 0.5, 0, 0.5, 0, 0.5])
    d = 0.63
    ku = np.array([0.0, d, d + 0.5 * (1 - d)])
    kr = np.radians([0.0, 20.0, 45.0])
    t_numpy = best_of(lambda: numpy_table(offs, d, math.radians(40), math.radians(-10), ku, kr, samples), repeat)
    # the baseline computes the same thing (up to float rounding at knots)
    tab = table_of(res, "walk", samples)
    hip, dhip, knee, dknee, contact = numpy_table(offs, d, math.radians(40), math.radians(-10), ku, kr, samples)
    agree = bool(np.allclose(tab.position[:, :, 0], hip, atol=1e-6)
                 and np.allclose(tab.position[:, :, 1], knee, atol=1e-6))
    ratio = t_gaitc / t_numpy
    return row("table", f"table_of 6 legs x 2 joints, {samples} samples", samples / t_gaitc, "samples/s",
               samples / t_numpy, "samples/s (one numpy expression)", ratio, "<= 2x", ratio <= 2,
               samples=samples, gaitc_ms=t_gaitc * 1e3, numpy_ms=t_numpy * 1e3, positions_agree=agree)


# ----------------------------------------------------------------------------- 4. transitions

def random_pair_text(rng: random.Random, n: int) -> str:
    """Like tests/test_transitions.py's gait_pairs + _write_pair (a random wave order, jittered;
    duties 0.6-0.85; equal ground speeds)."""
    legs = "\n".join(f"    leg {i + 1}" for i in range(n))
    text = f"robot bot {{\n{legs}\n    valid when stance >= {max(1, n // 2)}\n}}\n"
    for name in "AB":
        per = rng.choice(["0.5", "0.8", "1", "1.2"])
        order = list(range(n))
        rng.shuffle(order)
        offs = [float(F(order[i], n) + F(rng.randint(0, 5), 100)) for i in range(n)]
        duty = [rng.randint(12, 17) / 20 for _ in range(n)]
        stride = rng.choice(["0.1", "0.15", "0.2"])
        strides = " ".join(str(F(stride) * F(d).limit_denominator(100)) for d in duty)
        text += (f"gait {name} on bot {{ period {per} s offset {' '.join(map(str, offs))} "
                 f"duty {' '.join(map(str, duty))} stride {strides} m }}\n")
    return text


def wave_pair_text(n: int) -> str:
    """Two wave gaits on an n-leg robot: A back-to-front at duty 3/4, B front-to-back at duty 2/3."""
    legs = "\n".join(f"    leg {i + 1}" for i in range(n))
    text = f"robot wave{n} {{\n{legs}\n    valid when stance >= {n // 2}\n}}\n"
    offA = " ".join(f"{i}/{n}" for i in range(n))
    offB = " ".join(f"{(n - 1 - i) * 2 % n}/{n}" for i in range(n))
    text += f"gait A on wave{n} {{ period 1 s offset {offA} duty 3/4 stride 0.075 m }}\n"
    text += f"gait B on wave{n} {{ period 1.2 s offset {offB} duty 2/3 stride 0.08 m }}\n"
    return text


def library_for_transitions() -> tuple[str, str]:
    rise = ROOT / "gaits" / "rise"
    if rise.is_dir() and any(rise.glob("*.gait")):
        return "@rise", "gaits/rise/ has gaits: using @rise"
    why = "gaits/rise/ is empty" if rise.is_dir() else "gaits/rise/ does not exist"
    return "@rhex", f"{why}: using @rhex"


# (complex: one benchmark's setup, runs and row, read top to bottom)
def bench_transitions(quick: bool, tmp: Path) -> tuple[dict, dict, dict]:  # noqa: C901
    from gaitdsl.transition import DEFAULT_MAX_CYCLES, NoTransition, matched_period, search

    # (a) every ordered pair of a library, search only
    lib, lib_note = library_for_transitions()
    try:
        res = gaitdsl.check([lib])
    except Exception as e:  # a library that is being written may not load yet
        if lib == "@rhex":
            raise
        lib_note += f", but checking it failed ({type(e).__name__}: {e}): using @rhex"
        lib = "@rhex"
        res = gaitdsl.check([lib])
    names = [n for n in res.reported
             if n in res.gaits and res.gaits[n].stance.valid and not res.gaits[n].stance.dynamic]
    per_pair = []
    ordered = list(itertools.permutations(names, 2))
    lib_cycles = 1 if quick else DEFAULT_MAX_CYCLES  # --quick: two pairs, one cycle, to stay fast
    for a, b in ordered[:2] if quick else ordered:
        try:
            t0 = time.perf_counter()
            found = search(res.gaits[a], res.gaits[b], max_cycles=lib_cycles)
            t = time.perf_counter() - t0
            per_pair.append({"pair": f"{a}->{b}", "ms": t * 1e3, "ratio": float(found.ratio),
                             "duration_s": float(found.duration)})
        except NoTransition as e:
            per_pair.append({"pair": f"{a}->{b}", "ms": None, "no_transition": e.reason})
    timed = [p["ms"] for p in per_pair if p["ms"] is not None]
    lib_row = row("transition_library",
                  f"search per ordered pair of {lib} ({len(per_pair)} of {len(ordered)} pairs, "
                  f"max_cycles {lib_cycles})",
                  statistics.median(timed) if timed else None, "ms/pair (median)", None, None, None,
                  "(reported)", None, library=lib, note=lib_note, max_cycles=lib_cycles, pairs=per_pair,
                  max_ms=max(timed) if timed else None, total_s=sum(timed) / 1e3)

    # (b) against the grid on random 4-leg pairs (the grid is 4^n combinations per shift;
    # --quick uses one 3-leg pair so it finishes in about a second)
    n_pairs, n_legs = (1, 3) if quick else (12, 4)
    rng = random.Random(7)
    pairs = []
    attempts = 0
    while len(pairs) < n_pairs and attempts < 50 * n_pairs:
        attempts += 1
        p = tmp / f"pair{attempts}.gait"
        p.write_text(random_pair_text(rng, n_legs))
        r = gaitdsl.check([str(p)])
        if r.errors or not (r.gaits["A"].stance.valid and r.gaits["B"].stance.valid):
            continue
        pairs.append(r)
    t_search = t_grid = 0.0
    better = worse = equal = both_none = 0
    details = []
    for r in pairs:
        aA, aB = r.gaits["A"], r.gaits["B"]
        TB, _ = matched_period(aA.gait, aB.gait, aA, aB, True)
        t0 = time.perf_counter()
        grid = grid_best(aA, aB, TB)
        tg = time.perf_counter() - t0
        t0 = time.perf_counter()
        try:
            found = search(aA, aB, max_cycles=2)
            key = (found.ratio, -found.duration)
        except NoTransition:
            key = None
        ts = time.perf_counter() - t0
        t_search += ts
        t_grid += tg
        if key is None and grid is None:
            both_none += 1
        elif grid is None or (key is not None and key > grid):
            better += 1
        elif key == grid:
            equal += 1
        else:
            worse += 1
        details.append({"search_ms": ts * 1e3, "grid_ms": tg * 1e3,
                        "search": None if key is None else [float(key[0]), float(-key[1])],
                        "grid": None if grid is None else [float(grid[0]), float(-grid[1])]})
    speedup = t_grid / t_search if t_search else None
    ok = speedup is not None and speedup >= 100 and worse == 0
    grid_row = row("transition_vs_grid",
                   f"search (max_cycles 2) vs 12-shift grid, {len(pairs)} random {n_legs}-leg pairs",
                   t_search / max(len(pairs), 1) * 1e3, "ms/pair", t_grid / max(len(pairs), 1) * 1e3,
                   "ms/pair (grid, K=2)", speedup, ">= 100x faster, objective >= grid", ok,
                   speedup_is="grid time / search time", legs=n_legs,
                   objective={"better": better, "equal": equal, "worse": worse, "neither_found": both_none},
                   pairs=details)

    # (c) scaling with legs and cycles; each cell runs in a child process with a time limit
    # (the search has no budget of its own), and once a leg count hits the limit its larger
    # max_cycles are not tried (the search only grows with cycles)
    legs_list = [6, 8] if quick else [6, 8, 12, 24]
    cycles = [1, 2] if quick else [1, 2, 3, 4]
    limit = 20.0 if quick else SCALING_LIMIT_S
    grid = {}
    for n in legs_list:
        p = tmp / f"wave{n}.gait"
        p.write_text(wave_pair_text(n))
        r = gaitdsl.check([str(p)])
        if r.errors or not (r.gaits["A"].stance.valid and r.gaits["B"].stance.valid):
            raise RuntimeError(f"wave pair with {n} legs is not valid: {[d.message for d in r.errors]}")
        stopped = False
        for K in cycles:
            cell = {"legs": n, "max_cycles": K, "ms": None, "outcome": f"not run (>{limit:.0f} s at fewer cycles)"}
            if not stopped:
                ms, outcome = _timed_search_child(str(p), K, limit)
                cell.update(ms=ms, outcome=outcome)
                stopped = ms is None
            grid[f"{n}x{K}"] = cell
    scale_row = row("transition_scaling", "search ms on wave-gait pairs, legs x max_cycles", None, "ms", None, None,
                    None, "(reported)", None, legs=legs_list, cycles=cycles, cells=grid, limit_s=limit)

    # (d) 24 legs, proven optimal (issue 19): a random pair over 3 cycles and a wave pair over
    # 4, with the solver, against the enumeration alone (no solver) in the same run
    cases = [("random24_K3", random_pair_text(random.Random(1), 24), 3), ("wave24_K4", wave_pair_text(24), 4)]
    if quick:
        cases = [("random8_K1", random_pair_text(random.Random(1), 8), 1), ("wave8_K2", wave_pair_text(8), 2)]
    big_limit = 20.0 if quick else BIG_LIMIT_S
    big = {}
    for name, text, K in cases:
        p = tmp / f"{name}.gait"
        p.write_text(text)
        solved = _timed_search_child(str(p), K, big_limit, solver=True)
        alone = _timed_search_child(str(p), K, big_limit, solver=False)
        big[name] = {"max_cycles": K, "solver_ms": solved[0], "solver": solved[1],
                     "alone_ms": alone[0], "alone": alone[1]}
    met = all(c["solver_ms"] is not None and c["solver_ms"] <= 30_000 and "proven" in c["solver"]
              and "not proven" not in c["solver"] for c in big.values())
    worst = max((c["solver_ms"] for c in big.values() if c["solver_ms"] is not None), default=None)
    big_row = row("transition_24_legs", "search on 24-leg pairs with CP-SAT (slowest case)", worst, "ms",
                  None, "ms (enumeration alone, per case below)", None, "<= 30 s each, proven optimal", met,
                  cases=big, limit_s=big_limit)
    return lib_row, grid_row, scale_row, big_row


SCALING_LIMIT_S = 60.0
BIG_LIMIT_S = 120.0


def _search_child(path: str, K: int, conn, solver: bool = True) -> None:
    from gaitdsl.transition import NoTransition, search
    from gaitdsl.transition import solver as cp

    if not solver:
        cp.installed = lambda: False  # (this child only: the enumeration alone)
    r = gaitdsl.check([path])
    t0 = time.perf_counter()
    try:
        found = search(r.gaits["A"], r.gaits["B"], max_cycles=K)
        outcome = f"ratio {float(found.ratio):.3f}, {float(found.duration):.4g} s" + (
            ", proven" if found.proven_optimal else ", not proven")
    except NoTransition:
        outcome = "no transition"
    conn.send(((time.perf_counter() - t0) * 1e3, outcome))
    conn.close()


def _timed_search_child(path: str, K: int, limit: float, solver: bool = True) -> tuple[float | None, str]:
    """(ms, outcome) of one search in a child process, or (None, 'timeout') past `limit` s."""
    import multiprocessing as mp

    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_search_child, args=(path, K, send, solver), daemon=True)
    proc.start()
    send.close()
    try:
        if recv.poll(limit + 5):  # + the child's own check() of the file
            return recv.recv()
        return None, f"timeout (> {limit:.0f} s)"
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join()


# ----------------------------------------------------------------------------- 5. player

def bench_player(quick: bool, tmp: Path) -> dict:
    try:
        from gaitdsl import runtime  # lazily: it may not exist yet
    except ImportError:
        return row("player", "Player.step at 1 kHz", None, "us/step", None, "us/row (numpy)", None, "(reported)",
                   None, skipped="skipped: no gaitdsl.runtime")
    p = tmp / "table_bench.gait"
    p.write_text(TABLE_GAIT)
    res = gaitdsl.check([str(p)])
    table = table_of(res, "walk", 1000)
    player = _make_player(runtime, res, tmp)
    steps = 20_000 if quick else 200_000
    dt = 1e-3

    def play():
        step = player.step
        for _ in range(steps):
            step(dt)

    pos = table.position
    S = len(pos)

    def read_rows():
        for k in range(steps):
            pos[k % S]

    t_play = best_of(play, 3)
    t_rows = best_of(read_rows, 3)
    ratio = t_play / t_rows
    return row("player", "Player.step(1 ms) at 1 kHz", t_play / steps * 1e6, "us/step", t_rows / steps * 1e6,
               "us/row (numpy table[k])", ratio, "(reported)", None, steps=steps)


def _make_player(runtime, res, tmp: Path):
    """A Player as a robot would build one: from the NPZ + JSON tables `gaitc compile` writes."""
    out = tmp / "tables"
    gaitdsl.compile_paths([str(tmp / "table_bench.gait")], out, ["npz", "json"], samples=1000)
    lib = runtime.Library.load_dir(out)
    return runtime.Player(lib, "walk")


# ----------------------------------------------------------------------------- 6. language server

def lsp_bench_text(lines: int = 300) -> str:
    """A generated `.gait` file of exactly `lines` lines: a 6-leg robot, a bundled import and
    gaits with per-leg overrides and rules, the last one padded with comments."""
    out = ['import "@rhex/tripod.gait"', "",
           "robot hexa {"] + [f'    leg {i} "leg {i}" at ({(i - 1) % 3 * 0.2 - 0.2:.1f}, {0.1 if i <= 3 else -0.1}) m'
                              for i in range(1, 7)] + [
           "    joint hip rotary", "    group left = 1 2 3", "    group right = 4 5 6",
           "    valid when stance >= 3 and stance(left) >= 1 and stance(right) >= 1", "}", ""]
    k = 0
    while len(out) + 11 <= lines:
        out += [f"gait g{k} on hexa {{", f"    period 0.{5 + k % 4} s", f"    duty 0.6{k % 10}",
                "    offset 0 0.5 0 0.5 0 0.5", "    shape hip = buehler(sweep 0.6 rad, center -0.15 rad)",
                "    stride 0.102 m", f"    leg 1 duty 0.7{k % 10}", "    leg 4 offset 0.5",
                "    valid when stance >= 2", "}", ""]
        k += 1
    out += [f"# padding {i}" for i in range(lines - len(out))]
    return "\n".join(out) + "\n"


class _LspPipe:
    """A minimal LSP client over a server's stdin and stdout (JSON-RPC with Content-Length)."""

    def __init__(self, cmd: list[str], env: dict):
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     env=env, cwd=ROOT)
        self.next_id = 0

    def send(self, method: str, params, request: bool = False) -> int | None:
        msg: dict = {"jsonrpc": "2.0", "method": method, "params": params}
        if request:
            self.next_id += 1
            msg["id"] = self.next_id
        body = json.dumps(msg).encode()
        assert self.proc.stdin is not None
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()
        return msg.get("id")

    def read(self) -> dict:
        assert self.proc.stdout is not None
        length = None
        while True:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("the language server closed its output")
            if line in (b"\r\n", b"\n"):
                break
            if line.lower().startswith(b"content-length:"):
                length = int(line.split(b":")[1])
        assert length is not None
        return json.loads(self.proc.stdout.read(length))

    def wait(self, pred) -> dict:
        while True:
            m = self.read()
            if pred(m):
                return m

    def close(self) -> None:
        rid = self.send("shutdown", None, request=True)
        self.wait(lambda m: m.get("id") == rid)
        self.send("exit", None)
        self.proc.wait(timeout=10)


def bench_lsp(quick: bool, tmp: Path) -> dict:
    what = "change -> publishDiagnostics, 300-line file, `gaitc lsp` (median)"
    try:
        import pygls  # noqa: F401  (only whether the [lsp] extra is there)
    except ImportError:
        return row("lsp", what, None, "ms", None, "ms", None, "<= 100 ms", None, skipped="skipped: no pygls ([lsp])")
    changes = 8 if quick else 60
    text = lsp_bench_text()
    path = tmp / "lsp_bench.gait"
    path.write_text(text)
    uri = path.resolve().as_uri()
    env = dict(os.environ)
    env.pop("GAITC_DEBUG", None)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    client = _LspPipe([sys.executable, "-m", "gaitdsl.cli", "lsp"], env)
    published = lambda v: lambda m: (m.get("method") == "textDocument/publishDiagnostics"  # noqa: E731
                                     and m["params"]["uri"] == uri and m["params"].get("version") == v)
    try:
        rid = client.send("initialize", {"processId": os.getpid(), "rootUri": None, "capabilities": {}}, request=True)
        client.wait(lambda m: m.get("id") == rid)
        client.send("initialized", {})
        client.send("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "gait", "version": 1,
                                                              "text": text}})
        first = client.wait(published(1))
        lines = text.split("\n")
        duty_lines = [i for i, ln in enumerate(lines) if ln.startswith("    duty 0.6")]
        times = []
        for k in range(changes):  # retype one gait's duty each time: one gait's analysis changes
            line = duty_lines[k % len(duty_lines)]
            version = k + 2
            new = f"0.{61 + k % 30}"
            t0 = time.perf_counter()
            client.send("textDocument/didChange", {
                "textDocument": {"uri": uri, "version": version},
                "contentChanges": [{"range": {"start": {"line": line, "character": 9},
                                              "end": {"line": line, "character": 13}}, "text": new}]})
            client.wait(published(version))
            times.append(time.perf_counter() - t0)
            lines[line] = lines[line][:9] + new + lines[line][13:]
        client.close()
    finally:
        if client.proc.poll() is None:
            client.proc.kill()
    # the baseline: the whole check `gaitc check` does of the same (last) text, in this process
    path.write_text("\n".join(lines))
    base = []
    for _ in range(max(3, changes // 4)):
        t0 = time.perf_counter()
        gaitdsl.check([str(path)])
        base.append(time.perf_counter() - t0)
    m, b = statistics.median(times) * 1e3, statistics.median(base) * 1e3
    return row("lsp", what, m, "ms", b, "ms (gaitdsl.check of the file, in process)", m / b, "<= 100 ms", m <= 100,
               changes=changes, lines=len(text.splitlines()), change_ms=[round(t * 1e3, 1) for t in times],
               baseline_ms=[round(t * 1e3, 1) for t in base], max_ms=max(times) * 1e3,
               diagnostics=len(first["params"]["diagnostics"]))


# ----------------------------------------------------------------------------- main

def fmt(x, unit=""):
    if x is None:
        return "-"
    if isinstance(x, float):
        if abs(x) >= 1e5:
            return f"{x:,.0f}"
        return f"{x:.3g}" if abs(x) < 100 else f"{x:.0f}"
    return str(x)


def print_table(doc: dict) -> None:
    m = doc["machine"]
    print(f"gaitc benchmarks ({'quick' if doc['quick'] else 'full'}) on {m['cpu']}, {m['cores']} cores, "
          f"Python {m['python']}, numpy {m['numpy']}")
    lines = [("row", "value", "baseline", "ratio", "target", "met")]
    for r in doc["rows"]:
        if r.get("skipped"):
            lines.append((r["name"], r["skipped"], "", "", "", ""))
            continue
        if r["name"] == "transition_scaling":
            continue
        val = f"{fmt(r['value'])} {r['unit']}" if r["value"] is not None else "-"
        base = f"{fmt(r['baseline'])} {r['baseline_unit']}" if r["baseline"] is not None else "-"
        ratio = f"{r['ratio']:.3g}x" if r["ratio"] is not None else "-"
        met = {True: "yes", False: "NO", None: ""}[r["met"]]
        lines.append((r["name"], val, base, ratio, r["target"], met))
    widths = [max(len(str(row[i])) for row in lines) for i in range(6)]
    for k, row in enumerate(lines):
        print("  ".join(str(c).ljust(w) for c, w in zip(row, widths, strict=True)).rstrip())
        if k == 0:
            print("  ".join("-" * w for w in widths))
    for r in doc["rows"]:
        if r["name"] == "transition_library":
            print(f"\ntransition library: {r['note']}; {r['what']}")
            found = sorted((p for p in r["pairs"] if p["ms"] is not None), key=lambda p: -p["ms"])
            none = [p["pair"] for p in r["pairs"] if p["ms"] is None]
            if found:
                print(f"  {len(found)} found: median {r['value']:.0f} ms, max {r['max_ms']:.0f} ms, "
                      f"total {r['total_s']:.1f} s; slowest: "
                      + ", ".join(f"{p['pair']} {p['ms']:.0f} ms" for p in found[:3]))
            if none:
                print(f"  {len(none)} with no transition (times not counted): {', '.join(none[:6])}"
                      + (" ..." if len(none) > 6 else ""))
        if r["name"] == "transition_vs_grid":
            o = r["objective"]
            print(f"search vs grid objective: {o['better']} better, {o['equal']} equal, {o['worse']} worse, "
                  f"{o['neither_found']} where neither found one")
        if r["name"] == "transition_scaling":
            print("\nsearch ms (wave pairs)  " + "  ".join(f"K={k:<6}" for k in r["cycles"]))
            for n in r["legs"]:
                cells = [r["cells"][f"{n}x{k}"] for k in r["cycles"]]
                print(f"  {n:>2} legs               " + "  ".join(
                    (f"{c['ms']:<8.0f}" if c["ms"] is not None else ">limit  ") for c in cells))
            print(f"  (a cell's search is stopped after {r['limit_s']:.0f} s; 'no transition' cells: "
                  + ", ".join(k for k, c in r["cells"].items() if c["outcome"] == "no transition") + ")")
        if r["name"] == "transition_24_legs":
            print("\n24 legs, proven optimal (each search stopped after "
                  f"{r['limit_s']:.0f} s):")
            for name, c in r["cases"].items():
                ms = lambda v: f"{v / 1e3:.1f} s" if v is not None else "over the limit"  # noqa: E731
                print(f"  {name}: with CP-SAT {ms(c['solver_ms'])} ({c['solver']}); "
                      f"enumeration alone {ms(c['alone_ms'])} ({c['alone']})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (a few seconds); for tests")
    ap.add_argument("--json", default=str(ROOT / "benchmarks" / "results.json"), help="where to write the results")
    ap.add_argument("--only", action="append", help="run only these rows (cli, stance, table, transition, player, lsp)")
    args = ap.parse_args(argv)
    only = set(args.only or ["cli", "stance", "table", "transition", "player", "lsp"])
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        plan = [("cli", ["cli"], lambda: [bench_cli(args.quick)]),
                ("stance", ["stance"], lambda: [bench_stance(args.quick)]),
                ("table", ["table"], lambda: [bench_table(args.quick, tmp)]),
                ("transition", ["transition_library", "transition_vs_grid", "transition_scaling", "transition_24_legs"],
                 lambda: list(bench_transitions(args.quick, tmp))),
                ("player", ["player"], lambda: [bench_player(args.quick, tmp)]),
                ("lsp", ["lsp"], lambda: [bench_lsp(args.quick, tmp)])]
        for key, names, fn in plan:
            if key not in only:
                continue
            try:
                rows.extend(fn())
            except Exception as e:  # a broken stage is a row that says so, not a lost run
                failed = f"error: {type(e).__name__}: {e}"
                print(f"benchmark {key} failed: {failed}", file=sys.stderr)
                rows.extend(row(n, failed, None, None, None, None, None, "-", None, skipped=failed) for n in names)
    doc = {"gaitc_benchmarks": 1, "quick": args.quick, "machine": machine(), "gaitc_version": gaitdsl.__version__,
           "source": source_state(),
           "seconds": time.perf_counter() - t0, "rows": rows}
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=2, default=str) + "\n")
    print_table(doc)
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
