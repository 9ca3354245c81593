"""A dependency-free player for compiled gaits and transitions (numpy only).

This module imports nothing else from gaitdsl, so it can be copied, alone, onto a robot's
computer next to the tables `gaitc compile -f npz -f json` writes. It plays them:

    lib = Library.load_dir("tables/")              # every NAME.npz / NAME.json in the folder
    p = Player(lib, "tripod")                      # start walking at phase 0
    while True:                                    # the 1 kHz control loop
        f = p.step(0.001)                          # advance 1 ms
        send(f.position, f.velocity, f.contact)    # [L, J] rad, [L, J] rad/s, [L] 0/1
        if operator_pressed_stairs:
            p.request("stair")                     # switch at the next opportunity

`step` allocates no memory: it writes into buffers made when the player was built and
returns the same `Frame` each time (copy the arrays if you keep them across steps). It
interpolates linearly between table samples; for rotary joints (whose tables are unwrapped:
one cycle adds 2π) it keeps its output continuous across cycle wraps and across switches,
adding whole turns as needed, so a hip's angle only ever grows by its motion.

Switching (SPEC §3.5). A transition table was computed for gait A at its period starting at
A's phase `source_phase`, and ends in gait B at phase `target_phase + duration/T_B`, after
which B runs at `target_period_s` (ground-speed matched, not B's nominal period). `request`
finds the quickest way there: a transition whose `from`/`to` match, or the quickest chain of
them (a best-first search over the transitions loaded, each hop costing the wait for its
start phase plus its duration). The player keeps running the current gait until its phase
reaches the first hop's `source_phase`, then plays the transition, then the next hop, and
so on. When a gait runs at another period than the one a transition assumes (after a
speed-matched switch, say), the transition is replayed uniformly time-scaled by the ratio
of the periods: a configuration sequence that is valid stays valid under a uniform change
of time scale, but joint speeds scale by its inverse. `Player(..., time_scaling=False)`
refuses such hops instead. `Player.status()` reports where the player is (gait, phase,
period actually run, route).

Table files: NPZ (`phase` or `time_s`, `position` [S, L, J], `velocity`, `contact` [S, L],
`legs`, `joints`) carries no period or transition metadata, so the player reads it from the
report `NAME.json` beside it (or from the NPZ if a future gaitc stores it there, or from
keyword arguments to `load_table`). A JSON report alone is also a complete table.
"""

from __future__ import annotations

import heapq
import json
import math
import os
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

# This file imports nothing but numpy and the few stdlib modules above (tests/test_runtime.py
# holds it to that), so its annotations use builtins: metadata values are numbers or names.
_Meta = dict[str, float | str]

__all__ = ["Table", "Library", "Player", "Frame", "Hop", "RouteError", "load_table", "FamilyTable", "FamilyPlayer",
           "load_family"]

TWO_PI = 2.0 * math.pi
# how far (rad) a transition's first/last row may be from the gait it joins, beyond whole
# turns, before the library calls the pair inconsistent (a table of another gait or phase)
JOIN_TOLERANCE_RAD = 1e-3
_META_KEYS = ("kind", "name", "period_s", "from", "to", "source_phase", "target_phase",
              "source_period_s", "target_period_s", "duration_s")


class RouteError(LookupError):
    """No loaded transition (or chain of them) leads to the requested gait."""


# ----------------------------------------------------------------- tables

@dataclass
class Table:
    """One compiled gait (phase grid) or transition (time grid), ready to play.

    For a gait, `position` and `velocity` have one extra row appended: row S is row 0 one
    cycle later (position + `turns`), so interpolation across the wrap needs no branch.
    `turns` [L, J] is what one cycle adds to each joint (2π for a rotary joint, 0 otherwise).
    """

    kind: str  # "gait" | "transition"
    name: str
    legs: tuple[str, ...]
    joints: tuple[str, ...]
    grid: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    contact: np.ndarray
    period_s: float = 0.0  # gaits: nominal period the table's velocities assume
    turns: np.ndarray | None = None
    # transitions
    source: str | None = None
    target: str | None = None
    source_phase: float = 0.0
    target_phase: float = 0.0
    source_period_s: float = 0.0
    target_period_s: float = 0.0
    duration_s: float = 0.0
    pv: np.ndarray = field(init=False)  # [rows, 2·L·J]: positions then velocities, flattened, per row

    def __post_init__(self) -> None:
        rows = self.position.shape[0]
        self.pv = np.ascontiguousarray(np.concatenate(
            [self.position.reshape(rows, -1), self.velocity.reshape(rows, -1)], axis=1))

    @property
    def samples(self) -> int:
        return len(self.grid)

    @property
    def end_phase(self) -> float:
        """Target gait phase at the end of a transition."""
        return (self.target_phase + self.duration_s / self.target_period_s) % 1.0


def _as_str_tuple(a: npt.ArrayLike) -> tuple[str, ...]:
    return tuple(str(x) for x in np.asarray(a).tolist())


def _meta_from_npz(z: np.lib.npyio.NpzFile) -> _Meta:
    out: _Meta = {}
    for k in _META_KEYS:
        if k in z.files:
            v = z[k]
            out[k] = v.item() if v.shape == () else v.tolist()
    return out


def load_table(path: str | os.PathLike[str], **meta: float | str) -> Table:
    """Load one compiled gait or transition from NAME.npz or NAME.json.

    For an NPZ, metadata (period, and for transitions from/to/phases/periods/duration) comes
    from arrays of those names in the NPZ if present, else from the report NAME.json beside
    it, else from keyword arguments (`period_s=0.53`, `name="tripod"`, ...); keyword
    arguments override both.
    """
    path = os.fspath(path)
    stem, ext = os.path.splitext(path)
    if ext == ".json":
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
        if "table" not in doc:
            raise ValueError(f"{path}: a report without a table (compile it with gaitc compile -f json)")
        tab = doc["table"]
        kind = doc.get("kind", meta.get("kind", "gait"))
        grid = np.asarray(tab["phase"] if "phase" in tab else tab["time_s"], dtype=np.float64)
        contact = np.asarray(tab["contact"], dtype=np.uint8)
        legs = tuple(str(x) for x in doc.get("legs", range(contact.shape[1])))
        pos_d, vel_d = tab.get("position", {}), tab.get("velocity", {})
        joints = tuple(pos_d.keys())
        s, n_l = contact.shape
        pos = np.zeros((s, n_l, len(joints)))
        vel = np.zeros((s, n_l, len(joints)))
        for j, name in enumerate(joints):
            pos[:, :, j] = np.asarray(pos_d[name], dtype=np.float64)
            vel[:, :, j] = np.asarray(vel_d[name], dtype=np.float64)
        info = {k: doc[k] for k in _META_KEYS if k in doc}
        info.setdefault("name", os.path.basename(stem))
    elif ext == ".npz":
        with np.load(path, allow_pickle=False) as z:
            if "family" in z.files:
                raise ValueError(f"{path}: a family's grid table: load it with load_family and play it with "
                                 "FamilyPlayer")
            kind = "gait" if "phase" in z.files else "transition"
            grid = np.asarray(z["phase"] if kind == "gait" else z["time_s"], dtype=np.float64)
            pos = np.asarray(z["position"], dtype=np.float64)
            vel = np.asarray(z["velocity"], dtype=np.float64)
            contact = np.asarray(z["contact"], dtype=np.uint8)
            legs = _as_str_tuple(z["legs"])
            joints = _as_str_tuple(z["joints"])
            info = _meta_from_npz(z)
        side = stem + ".json"
        if os.path.exists(side):
            with open(side, encoding="utf-8") as fh:
                doc = json.load(fh)
            for k in _META_KEYS:
                if k in doc and k not in info:
                    info[k] = doc[k]
        info.setdefault("name", os.path.basename(stem))
        info.setdefault("kind", kind)
    else:
        raise ValueError(f"{path}: expected a .npz or .json table")
    info.update(meta)
    return make_table(info.get("kind", kind), info, grid, pos, vel, contact, legs, joints, path)


def make_table(kind: object, info: _Meta, grid: npt.ArrayLike, pos: npt.ArrayLike, vel: npt.ArrayLike,
               contact: npt.ArrayLike, legs: tuple[str, ...] | list[str], joints: tuple[str, ...] | list[str],
               where: str = "table") -> Table:
    """Build a playable `Table` from arrays (as `gaitdsl.compile.Table` holds them) and metadata."""
    grid = np.ascontiguousarray(grid, dtype=np.float64)
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    vel = np.ascontiguousarray(vel, dtype=np.float64)
    contact = np.ascontiguousarray(contact, dtype=np.uint8)
    s = len(grid)
    if pos.ndim != 3 or pos.shape[0] != s or vel.shape != pos.shape or contact.shape != pos.shape[:2]:
        raise ValueError(f"{where}: inconsistent table shapes {pos.shape}, {vel.shape}, {contact.shape}")
    name = str(info.get("name", "?"))

    def need(key: str) -> float | str:
        if key not in info:
            raise ValueError(f"{where}: {kind} {name!r} needs {key!r} (put the report NAME.json beside the "
                             f"NPZ, or pass {key}=... to load_table)")
        return info[key]

    if kind == "gait":
        if s < 1:
            raise ValueError(f"{where}: empty table")
        if s > 1 and not np.allclose(np.diff(grid), 1.0 / s, rtol=1e-6, atol=1e-12):
            raise ValueError(f"{where}: the phase grid is not k/S")
        period = float(need("period_s"))
        if not period > 0:
            raise ValueError(f"{where}: period_s must be positive")
        # what one cycle adds: whole turns for rotary joints, nothing for limited ones
        span = pos[-1] - pos[0] if s > 1 else np.zeros(pos.shape[1:])
        turns = np.round(span / TWO_PI) * TWO_PI
        pos_x = np.concatenate([pos, (pos[0] + turns)[None]], axis=0)
        vel_x = np.concatenate([vel, vel[:1]], axis=0)
        return Table("gait", name, tuple(legs), tuple(joints), grid, pos_x, vel_x, contact,
                     period_s=period, turns=turns)
    if kind != "transition":
        raise ValueError(f"{where}: unknown kind {kind!r}")
    if s < 2:
        raise ValueError(f"{where}: a transition table needs at least two samples")
    dur = float(need("duration_s"))
    if not np.allclose(grid, np.linspace(0.0, dur, s), rtol=1e-9, atol=1e-9):
        raise ValueError(f"{where}: the time grid is not k·D/(S−1)")
    return Table("transition", name, tuple(legs), tuple(joints), grid, pos, vel, contact,
                 period_s=dur, source=str(need("from")), target=str(need("to")),
                 source_phase=float(need("source_phase")) % 1.0, target_phase=float(need("target_phase")) % 1.0,
                 source_period_s=float(need("source_period_s")), target_period_s=float(need("target_period_s")),
                 duration_s=dur)


def gait_position(t: Table, phase: float) -> np.ndarray:
    """Interpolated joint positions [L, J] of gait table `t` at `phase` in [0, 1) (allocates)."""
    s = t.samples
    x = (phase % 1.0) * s
    i = min(int(x), s - 1)
    f = x - i
    row: np.ndarray = t.position[i] + (t.position[i + 1] - t.position[i]) * f
    return row


def _whole_turns(diff: np.ndarray) -> np.ndarray:
    return np.round(diff / TWO_PI) * TWO_PI


# ----------------------------------------------------------------- library and routes

@dataclass(frozen=True)
class Hop:
    """One transition of a route, as it will be played."""

    transition: str
    source: str
    target: str
    scale: float  # time scale applied (1 = as compiled)
    wait_s: float  # time spent in the source gait before it starts
    duration_s: float  # scaled duration
    target_period_s: float  # period the target runs at afterwards


class Library:
    """Gait and transition tables by name, with a route search between gaits."""

    # (no typing import here for Iterable: see the note at the top)
    def __init__(self, tables=()) -> None:  # type: ignore[no-untyped-def]
        self.gaits: dict[str, Table] = {}
        self.transitions: dict[str, Table] = {}
        for t in tables:
            self.add(t)

    def add(self, t: Table) -> None:
        if t.name in self.gaits or t.name in self.transitions:
            raise ValueError(f"two tables named {t.name!r}")
        (self.gaits if t.kind == "gait" else self.transitions)[t.name] = t

    @classmethod
    def load_dir(cls, folder: str | os.PathLike[str], check: bool = True) -> Library:
        """Every NAME.npz (metadata from NAME.json beside it) or lone NAME.json in `folder`."""
        folder = os.fspath(folder)
        names = sorted(os.listdir(folder))
        stems: dict[str, str] = {}
        for n in names:
            stem, ext = os.path.splitext(n)
            if ext == ".npz" or (ext == ".json" and stem not in stems):
                stems[stem] = os.path.join(folder, n)
        lib = cls(load_table(p) for p in stems.values())
        if check:
            lib.check()
        return lib

    @classmethod
    def load(cls, paths, check: bool = True) -> Library:  # type: ignore[no-untyped-def]  # (as __init__)
        lib = cls(load_table(p) for p in paths)
        if check:
            lib.check()
        return lib

    def check(self) -> None:
        """Raise ValueError when a transition does not join the gaits it names.

        Its first row must be its source gait at `source_phase`, and its last row its target
        gait at `end_phase`, up to whole turns of rotary joints (tolerance JOIN_TOLERANCE_RAD
        plus one sample's interpolation). Transitions whose gaits are not loaded are skipped.
        """
        for t in self.transitions.values():
            for gname, row, phase, what in ((t.source, t.position[0], t.source_phase, "start"),
                                            (t.target, t.position[-1], t.end_phase, "end")):
                g = self.gaits.get(gname) if gname is not None else None
                if g is None:
                    continue
                if g.legs != t.legs or g.joints != t.joints:
                    raise ValueError(f"transition {t.name}: legs/joints differ from gait {gname}")
                d = row - gait_position(g, phase)
                d = d - _whole_turns(d)
                step = np.abs(np.diff(g.position, axis=0)).max() if g.position.size else 0.0
                if d.size and np.abs(d).max() > JOIN_TOLERANCE_RAD + step:
                    raise ValueError(f"transition {t.name}: its {what} is {np.abs(d).max():.3g} rad away from "
                                     f"gait {gname} at phase {phase:.6g}")

    def route(self, current: str, phase: float, period_s: float, target: str,
              time_scaling: bool = True, max_hops: int = 8) -> list[Hop]:
        """Quickest chain of transitions from gait `current` (now at `phase`, running at
        `period_s`) to gait `target`: best-first on the time until the target gait runs
        (each hop: the wait for its source phase, then its duration). Raises RouteError."""
        if target not in self.gaits:
            raise RouteError(f"unknown gait {target!r}; loaded: {', '.join(sorted(self.gaits)) or 'none'}")
        if current == target:
            return []
        out_edges: dict[str, list[Table]] = {}
        for t in self.transitions.values():
            if t.target in self.gaits:
                assert t.source is not None  # (make_table gives every transition both ends)
                out_edges.setdefault(t.source, []).append(t)
        counter = 0
        heap: list[tuple[float, int, int, str, float, float, tuple[Hop, ...]]] = [
            (0.0, 0, counter, current, phase, period_s, ())]
        seen: set[tuple[str, float, float]] = set()  # (gait, phase, period): the same state has the same future
        while heap:
            cost, hops, _, gait, ph, per, path = heapq.heappop(heap)
            if gait == target:
                return list(path)
            key = (gait, round(ph, 9), round(per, 9))
            if key in seen or hops >= max_hops:
                continue
            seen.add(key)
            for t in sorted(out_edges.get(gait, ()), key=lambda t: t.name):
                assert t.source is not None and t.target is not None
                if any(h.source == t.target for h in path) or t.target == current:
                    continue  # no cycles
                scale = per / t.source_period_s
                if abs(scale - 1.0) < 1e-9:
                    scale = 1.0
                elif not time_scaling:
                    continue
                wait = ((t.source_phase - ph) % 1.0) * per
                if wait >= per * (1 - 1e-12):
                    wait = 0.0
                dur = t.duration_s * scale
                hop = Hop(t.name, t.source, t.target, scale, wait, dur, t.target_period_s * scale)
                counter += 1
                heapq.heappush(heap, (cost + wait + dur, hops + 1, counter, t.target, t.end_phase,
                                      hop.target_period_s, path + (hop,)))
        why = "" if time_scaling else " (time scaling is off: a hop's source period must match)"
        raise RouteError(f"no transition or chain of transitions from {current!r} to {target!r}{why}")


# ----------------------------------------------------------------- player

class Frame:
    """What `Player.step` returns: preallocated, overwritten by every step.

    position [L, J] rad (continuous, unwrapped), velocity [L, J] rad/s at the rate actually
    played, contact [L] uint8 (the table's contact at the last sample at or before now).
    """

    __slots__ = ("position", "velocity", "contact")

    def __init__(self, buf: np.ndarray, n_legs: int, n_joints: int):
        m = n_legs * n_joints
        self.position = buf[:m].reshape(n_legs, n_joints)  # views: the player writes buf
        self.velocity = buf[m:].reshape(n_legs, n_joints)
        self.contact = np.zeros(n_legs, dtype=np.uint8)


_GAIT, _TRANSITION = 0, 1


class Player:
    """Plays a library's gaits, switching through its transitions on request.

    `step(dt)` advances the clock by dt seconds and returns the `Frame` for the new instant;
    it allocates nothing (no numpy arrays; only transient Python floats). `request(name)`
    plans the switch (and may allocate); `status()` reports the state.
    """

    def __init__(self, library: Library, gait: str, phase: float = 0.0, period_s: float | None = None,
                 time_scaling: bool = True):
        if gait not in library.gaits:
            raise RouteError(f"unknown gait {gait!r}; loaded: {', '.join(sorted(library.gaits)) or 'none'}")
        self.lib = library
        g = library.gaits[gait]
        self.legs, self.joints = g.legs, g.joints
        for t in list(library.gaits.values()) + list(library.transitions.values()):
            if t.legs != self.legs or t.joints != self.joints:
                raise ValueError(f"table {t.name} has other legs or joints than {gait}")
        n_l, n_j = len(self.legs), len(self.joints)
        m = n_l * n_j
        self._buf = np.zeros(2 * m)  # the frame's positions then velocities
        self.frame = Frame(self._buf, n_l, n_j)
        self._acc = np.zeros(2 * m)  # whole turns added to positions (the velocity half stays 0)
        self._acc_pos = self._acc[:m].reshape(n_l, n_j)
        self._scale = np.ones(2 * m)  # 1 for positions, the played/table rate for velocities
        self._scale_vel = self._scale[m:]
        self._w = np.zeros(2)  # interpolation weights of rows i and i+1
        self._tmp = np.zeros((n_l, n_j))
        self.time_scaling = time_scaling
        self.time_s = 0.0
        self._mode = _GAIT
        self._gait = g
        self._phase = float(phase) % 1.0
        self._period = float(period_s) if period_s else g.period_s
        self._rate = 1.0
        self._set_rate(g.period_s / self._period)  # table velocity → played velocity
        self._tr: Table | None = None
        self._tr_t = 0.0  # seconds into the (scaled) transition
        self._tr_scale = 1.0
        self._route: list[Hop] = []  # hops planned, not yet started
        self.history: list[tuple[float, str, str]] = []  # (time_s, "gait"|"transition", name)
        self.history.append((0.0, "gait", g.name))
        self._evaluate()

    # ------------------------------------------------------------- requests

    @property
    def gait(self) -> str:
        """The gait running now, or, during a transition, the one it leads to."""
        if self._mode == _TRANSITION:
            assert self._tr is not None and self._tr.target is not None
            return self._tr.target
        return self._gait.name

    @property
    def phase(self) -> float:
        return self._phase

    @property
    def period_s(self) -> float:
        """Period the current gait is actually run at (after any speed-matched switch)."""
        return self._period

    @property
    def in_transition(self) -> bool:
        return self._mode == _TRANSITION

    def request(self, gait: str) -> list[Hop]:
        """Switch to `gait` at the next opportunity; returns the planned route (empty when
        already there). During a transition the request is planned when it ends. Raises
        RouteError when no route exists (the current plan is then left unchanged)."""
        if gait not in self.lib.gaits:
            raise RouteError(f"unknown gait {gait!r}; loaded: {', '.join(sorted(self.lib.gaits))}")
        if self._mode == _TRANSITION:
            t = self._tr
            assert t is not None and t.target is not None
            route = self.lib.route(t.target, t.end_phase, t.target_period_s * self._tr_scale, gait,
                                   self.time_scaling)
        else:
            route = self.lib.route(self._gait.name, self._phase, self._period, gait, self.time_scaling)
        self._route = route
        return list(route)

    def status(self) -> dict[str, float | str | list[str]]:
        s = {"time_s": self.time_s, "mode": "transition" if self._mode == _TRANSITION else "gait",
             "gait": self.gait, "period_s": self._period, "phase": self._phase,
             "route": [h.transition for h in self._route]}
        if self._mode == _TRANSITION:
            assert self._tr is not None
            s.update(transition=self._tr.name, transition_time_s=self._tr_t,
                     transition_duration_s=self._tr.duration_s * self._tr_scale, time_scale=self._tr_scale,
                     target_period_s=self._tr.target_period_s * self._tr_scale)
        return s

    # ------------------------------------------------------------- the clock

    def step(self, dt: float) -> Frame:
        """Advance by dt seconds (≥ 0) and return the frame for the new instant (no allocation)."""
        if not dt >= 0.0:
            raise ValueError("dt must be a non-negative number")
        start = self.time_s
        rem = dt
        while True:
            if self._mode == _GAIT:
                per = self._period
                if self._route:
                    hop_t = self.lib.transitions[self._route[0].transition]
                    wait = hop_t.source_phase - self._phase
                    if wait < 0.0:
                        wait += 1.0
                    wait *= per
                    if wait <= rem:
                        rem -= wait
                        if hop_t.source_phase < self._phase:  # the wait crosses a cycle wrap
                            assert self._gait.turns is not None  # (a gait table has its turns)
                            np.add(self._acc_pos, self._gait.turns, out=self._acc_pos)
                        self._phase = hop_t.source_phase
                        self.time_s = start + (dt - rem)
                        self._begin(hop_t)
                        continue
                self._advance_phase(rem / per)
                break
            assert self._tr is not None  # (in a transition)
            dur = self._tr.duration_s * self._tr_scale
            left = dur - self._tr_t
            if rem < left:
                self._tr_t += rem
                break
            rem -= left
            self._tr_t = dur
            self.time_s = start + (dt - rem)
            self._finish()
        self.time_s = start + dt
        self._evaluate()
        return self.frame

    def _advance_phase(self, dphase: float) -> None:
        ph = self._phase + dphase
        if ph >= 1.0:
            n = math.floor(ph)
            ph -= n
            turns = self._gait.turns
            assert turns is not None  # (a gait table has its turns)
            for _ in range(int(n)):
                np.add(self._acc_pos, turns, out=self._acc_pos)
        self._phase = ph

    def _begin(self, t: Table) -> None:
        hop = self._route.pop(0)
        self._evaluate()  # the current gait at the transition's source phase
        self._mode = _TRANSITION
        self._tr = t
        self._tr_t = 0.0
        self._tr_scale = hop.scale
        self._set_rate(1.0 / hop.scale)
        self._join(t.position[0])
        self.history.append((self.time_s, "transition", t.name))

    def _finish(self) -> None:
        t = self._tr
        assert t is not None and t.target is not None
        self._evaluate()  # the transition's last row
        g = self.lib.gaits[t.target]
        self._mode = _GAIT
        self._gait = g
        self._phase = t.end_phase
        self._period = t.target_period_s * self._tr_scale
        self._set_rate(g.period_s / self._period)
        self._tr = None
        # start position of the target gait (interpolated, like _evaluate does)
        s = g.samples
        x = self._phase * s
        i = min(int(x), s - 1)
        f = x - i
        np.subtract(g.position[i + 1], g.position[i], out=self._tmp)
        np.multiply(self._tmp, f, out=self._tmp)
        np.add(self._tmp, g.position[i], out=self._tmp)
        self._join(self._tmp)
        self.history.append((self.time_s, "gait", g.name))

    def _join(self, new_row: np.ndarray) -> None:
        """Set the offset so that the new table's `new_row` continues the current output."""
        # acc = whole turns nearest to (current output − new row)
        a = self._acc_pos
        np.subtract(self.frame.position, new_row, out=a)
        np.divide(a, TWO_PI, out=a)
        np.round(a, out=a)
        np.multiply(a, TWO_PI, out=a)

    def _set_rate(self, rate: float) -> None:
        self._rate = rate
        self._scale_vel.fill(rate)

    def _evaluate(self) -> None:
        if self._mode == _GAIT:
            g = self._gait
            s = g.samples
            x = self._phase * s
            i = int(x)
            if i >= s:
                i = s - 1
            f = x - i
        else:
            assert self._tr is not None  # (in a transition)
            g = self._tr
            s = g.samples
            x = self._tr_t / (self._tr_scale * g.duration_s) * (s - 1)
            i = int(x)
            if i >= s - 1:
                i = s - 2
            f = x - i
            if f > 1.0:
                f = 1.0
        w = self._w
        w[0] = 1.0 - f
        w[1] = f
        buf = self._buf
        np.dot(w, g.pv[i:i + 2], out=buf)  # rows i, i+1 blended: positions and velocities at once
        np.add(buf, self._acc, out=buf)
        if self._rate != 1.0:
            np.multiply(buf, self._scale, out=buf)
        np.copyto(self.frame.contact, g.contact[i + 1 if f >= 1.0 else i])


# ----------------------------------------------------------------- families

def _ratio(text: str) -> tuple[int, int]:
    """An exact rational written `p` or `p/q` (as gaitc writes them) as integers (q > 0)."""
    num, _, den = text.partition("/")
    return int(num), int(den or 1)


def _inside(x: float, bound: str, below: bool, included: bool) -> bool:
    """Whether float x is on the valid side of the exact rational `bound`, exactly (x ≥ bound for
    a lower bound, ≤ for an upper one; strictly when the bound is excluded)."""
    p, q = _ratio(bound)
    a, b = x.as_integer_ratio()  # x = a / b exactly
    lhs, rhs = a * q, p * b  # x vs bound, both over b·q > 0
    if below:
        return lhs >= rhs if included else lhs > rhs
    return lhs <= rhs if included else lhs < rhs


def _nearest_inside(bound: str, below: bool, included: bool) -> float:
    """The float nearest `bound` on its valid side (the bound itself when it is a float and included)."""
    p, q = _ratio(bound)
    x = p / q
    step = math.inf if below else -math.inf
    while not _inside(x, bound, below, included):
        x = math.nextafter(x, step)
    return x


@dataclass
class FamilyTable:
    """A family's grid table (`gaitc compile F.gait -f npz --grid p=N`), ready to steer.

    `position`/`velocity` [G₁, …, G_P, S + 1, L, J] (row S is row 0 one cycle later, as in
    `Table`), `period` affine (`period_const` + `period_coef`·p), each leg's stance windows as
    affine starts and ends, and the valid set as boxes (`valid_lo`, `valid_hi`: floats chosen
    inside the exact bounds, which `valid_exact` keeps)."""

    name: str
    parameters: tuple[str, ...]
    grids: tuple[np.ndarray, ...]
    legs: tuple[str, ...]
    joints: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    turns: np.ndarray  # [L, J] what one cycle adds
    period_const: float
    period_coef: np.ndarray  # [P]
    windows: np.ndarray  # [L] windows per leg
    windowed: np.ndarray  # [L] 1: length = end − start (+1 when ≤ 0); 0: length = end − start
    start_const: np.ndarray  # [L, W]
    start_coef: np.ndarray  # [L, W, P]
    end_const: np.ndarray
    end_coef: np.ndarray
    valid_lo: np.ndarray  # [B, P]
    valid_hi: np.ndarray
    valid_exact: np.ndarray  # [B, P, 2] the exact bounds, "p/q"
    valid_included: np.ndarray  # [B, P, 2]

    @property
    def samples(self) -> int:
        return int(self.position.shape[len(self.parameters)]) - 1

    def period_at(self, p: np.ndarray) -> float:
        """The member's period at parameter values p (s)."""
        return float(self.period_const + np.dot(self.period_coef, p))

    def box_of(self, p: np.ndarray) -> int | None:
        """The valid box holding p, exactly (the first), or None."""
        for b in range(len(self.valid_lo)):
            if all(_inside(float(p[k]), str(self.valid_exact[b, k, 0]), True, bool(self.valid_included[b, k, 0]))
                   and _inside(float(p[k]), str(self.valid_exact[b, k, 1]), False, bool(self.valid_included[b, k, 1]))
                   for k in range(len(self.parameters))):
                return b
        return None


def load_family(path: str | os.PathLike[str]) -> FamilyTable:
    """Load a family grid table NAME.npz (docs/formats.md, "Family grids")."""
    path = os.fspath(path)
    with np.load(path, allow_pickle=False) as z:
        if "family" not in z.files:
            raise ValueError(f"{path}: not a family grid table (compile one with gaitc compile F.gait -f npz "
                             "--grid P=N)")
        params = _as_str_tuple(z["parameters"])
        grids = tuple(np.asarray(z[f"grid_{n}"], dtype=np.float64) for n in params)
        pos = np.asarray(z["position"], dtype=np.float64)
        vel = np.asarray(z["velocity"], dtype=np.float64)
        n_p = len(params)
        s = pos.shape[n_p]
        span = pos[(0,) * n_p][-1] - pos[(0,) * n_p][0] if s > 1 else np.zeros(pos.shape[n_p + 1:])
        turns = np.round(span / TWO_PI) * TWO_PI
        pos_x = np.concatenate([pos, pos[..., :1, :, :] + turns], axis=n_p)
        vel_x = np.concatenate([vel, vel[..., :1, :, :]], axis=n_p)
        exact = np.stack([np.asarray(z["valid_min_exact"], dtype=str), np.asarray(z["valid_max_exact"], dtype=str)],
                         axis=-1).reshape(-1, n_p, 2)
        included = np.stack([np.asarray(z["valid_min_included"], dtype=bool),
                             np.asarray(z["valid_max_included"], dtype=bool)], axis=-1).reshape(-1, n_p, 2)
        lo = np.array([[_nearest_inside(str(exact[b, k, 0]), True, bool(included[b, k, 0])) for k in range(n_p)]
                       for b in range(len(exact))]).reshape(-1, n_p)
        hi = np.array([[_nearest_inside(str(exact[b, k, 1]), False, bool(included[b, k, 1])) for k in range(n_p)]
                       for b in range(len(exact))]).reshape(-1, n_p)
        return FamilyTable(
            name=str(np.asarray(z["family"]).reshape(-1)[0]), parameters=params, grids=grids,
            legs=_as_str_tuple(z["legs"]), joints=_as_str_tuple(z["joints"]), position=pos_x, velocity=vel_x,
            turns=turns, period_const=float(np.asarray(z["period_const"]).reshape(-1)[0]),
            period_coef=np.asarray(z["period_coef"], dtype=np.float64).reshape(n_p),
            windows=np.asarray(z["stance_windows"], dtype=np.int64),
            windowed=np.asarray(z["stance_windowed"], dtype=np.int64),
            start_const=np.asarray(z["stance_start_const"], dtype=np.float64),
            start_coef=np.asarray(z["stance_start_coef"], dtype=np.float64),
            end_const=np.asarray(z["stance_end_const"], dtype=np.float64),
            end_coef=np.asarray(z["stance_end_coef"], dtype=np.float64),
            valid_lo=lo, valid_hi=hi, valid_exact=exact, valid_included=included)


class FamilyPlayer:
    """Plays a family's member at a parameter value that the caller steers (docs/runtime.md).

    `set_parameters(turn=0.3)` sets a target at any time; every `step(dt)` moves each parameter
    toward its target by at most `rate[p]·dt` (`rate`: parameter units per second; default the
    parameter's whole range per 2 s), then advances the phase by dt / T(p) at the member's
    period T(p): the phase stays continuous while the period changes. A target outside the
    valid set is **clamped** to the nearest value of the valid interval (box) holding the
    current value, so the parameter never leaves it (the path between two points of a box is
    inside it); `set_parameters` returns the target it took.

    Contact is the member's exact stance at the current parameter and phase, from the family's
    affine stance windows (float arithmetic on the event phases). Joint positions are the grid
    members' tables interpolated linearly in phase between samples and multilinearly in the
    parameters between grid members (so exact at grid members, an interpolation between).
    """

    def __init__(self, table: FamilyTable, rate: float | dict[str, float] | None = None, phase: float = 0.0,
                 **start: float):
        self.table = t = table
        n_p = len(t.parameters)
        if not len(t.valid_lo):
            raise ValueError(f"family {t.name!r}: no valid member in its grid table")
        unknown = sorted(set(start) - set(t.parameters))
        if unknown:
            raise ValueError(f"family {t.name!r} has no parameter {unknown[0]!r} "
                             f"(parameters: {', '.join(t.parameters)})")
        mid = (t.valid_lo[0] + t.valid_hi[0]) / 2
        p = np.array([float(start.get(n, mid[k])) for k, n in enumerate(t.parameters)])
        box = t.box_of(p)
        if box is None:
            at = dict(zip(t.parameters, p.tolist(), strict=True))
            raise ValueError(f"family {t.name!r}: the start {at} is outside the valid set")
        self._box = box
        self._p = p
        self._target = p.copy()
        lo = np.array([g[0] for g in t.grids])
        hi = np.array([g[-1] for g in t.grids])
        if rate is None:
            self.rate = (hi - lo) / 2.0
        elif isinstance(rate, dict):
            self.rate = np.array([float(rate.get(n, (hi[k] - lo[k]) / 2.0)) for k, n in enumerate(t.parameters)])
        else:
            self.rate = np.full(n_p, float(rate))
        if not np.all(self.rate > 0):
            raise ValueError("rate must be positive")
        self.legs, self.joints = t.legs, t.joints
        n_l, n_j = len(t.legs), len(t.joints)
        self._buf = np.zeros(2 * n_l * n_j)
        self.frame = Frame(self._buf, n_l, n_j)
        self._acc = np.zeros((n_l, n_j))
        self._phase = float(phase) % 1.0
        self.time_s = 0.0
        self._evaluate()

    @property
    def parameters(self) -> dict[str, float]:
        """The parameter values played now."""
        return dict(zip(self.table.parameters, self._p.tolist(), strict=True))

    @property
    def phase(self) -> float:
        return self._phase

    @property
    def period_s(self) -> float:
        return self.table.period_at(self._p)

    def set_parameters(self, **values: float) -> dict[str, float]:
        """Steer toward `values` (the others keep their targets); returns the target taken, each
        value clamped into the valid interval (box) that holds the current value. Raises
        ValueError for an unknown parameter or a value that is not a finite number."""
        t = self.table
        for n, v in values.items():
            if n not in t.parameters:
                raise ValueError(f"family {t.name!r} has no parameter {n!r} (parameters: {', '.join(t.parameters)})")
            if not math.isfinite(float(v)):
                raise ValueError(f"{n} = {v!r} is not a finite number")
            k = t.parameters.index(n)
            self._target[k] = min(max(float(v), float(t.valid_lo[self._box, k])), float(t.valid_hi[self._box, k]))
        return dict(zip(t.parameters, self._target.tolist(), strict=True))

    def status(self) -> dict[str, float | str | list[str]]:
        s: dict[str, float | str | list[str]] = {"time_s": self.time_s, "mode": "family", "gait": self.table.name,
                                                 "period_s": self.period_s, "phase": self._phase, "route": []}
        for k, n in enumerate(self.table.parameters):
            s[f"parameter_{n}"] = float(self._p[k])
            s[f"target_{n}"] = float(self._target[k])
        return s

    def step(self, dt: float) -> Frame:
        """Advance by dt seconds (≥ 0): move the parameters toward their targets at the bounded
        rate, advance the phase at the new member's period, and return the frame."""
        if not dt >= 0.0:
            raise ValueError("dt must be a non-negative number")
        gap = self._target - self._p
        reach = self.rate * dt
        self._p = np.where(np.abs(gap) <= reach, self._target, self._p + np.sign(gap) * reach)
        ph = self._phase + dt / self.period_s
        if ph >= 1.0:
            n = math.floor(ph)
            ph -= n
            self._acc += self.table.turns * n
        self._phase = ph
        self.time_s += dt
        self._evaluate()
        return self.frame

    def contact_at(self, p: np.ndarray, phase: float) -> np.ndarray:
        """[L] 0/1: the member's stance at parameter values p and phase (its affine windows)."""
        t = self.table
        out = np.zeros(len(t.legs), dtype=np.uint8)
        for i in range(len(t.legs)):
            for w in range(int(t.windows[i])):
                start = t.start_const[i, w] + float(np.dot(t.start_coef[i, w], p))
                end = t.end_const[i, w] + float(np.dot(t.end_coef[i, w], p))
                length = end - start
                if t.windowed[i] and length <= 0:
                    length += 1.0
                if (phase - start) % 1.0 < length:
                    out[i] = 1
        return out

    def _evaluate(self) -> None:
        t = self.table
        n_p = len(t.parameters)
        idx, wts = [], []
        for k in range(n_p):
            g = t.grids[k]
            j = int(np.searchsorted(g, self._p[k], side="right")) - 1
            j = min(max(j, 0), len(g) - 2)
            f = (self._p[k] - g[j]) / (g[j + 1] - g[j])
            idx.append(j)
            wts.append(min(max(f, 0.0), 1.0))
        s = t.samples
        x = self._phase * s
        i = min(int(x), s - 1)
        f = x - i
        m = len(t.legs) * len(t.joints)
        pos = np.zeros((len(t.legs), len(t.joints)))
        vel = np.zeros_like(pos)
        for corner in range(1 << n_p):
            w = 1.0
            at: list[int] = []
            for k in range(n_p):
                up = corner >> k & 1
                w *= wts[k] if up else 1.0 - wts[k]
                at.append(idx[k] + up)
            if w == 0.0:
                continue
            rows_p = t.position[tuple(at)]
            rows_v = t.velocity[tuple(at)]
            pos += w * (rows_p[i] + (rows_p[i + 1] - rows_p[i]) * f)
            vel += w * (rows_v[i] + (rows_v[i + 1] - rows_v[i]) * f)
        self._buf[:m] = (pos + self._acc).reshape(-1)
        self._buf[m:] = vel.reshape(-1)
        np.copyto(self.frame.contact, self.contact_at(self._p, self._phase))
