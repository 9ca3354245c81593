"""What the player plays: runtime tables compiled from a checked `Result`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .. import runtime as rt
from ..api import Result, blocking_errors, table_of
from ..model import Robot
from ..report import gait_report


class SimSourceError(Exception):
    """The gait files have errors (diagnostics attached)."""

    def __init__(self, res: Result) -> None:
        super().__init__("source errors")
        self.res = res


@dataclass
class Played:
    """A gait or transition as the player takes it."""

    library: rt.Library  # the gait; or a transition with its source and target gaits
    start: str  # the gait the player starts in
    report: dict[str, Any]  # the gait's or transition's report (gaitdsl.report / gaitdsl.timeline)
    robot: Robot


def played(res: Result, name: str) -> Played:
    """Runtime tables for gait or transition `name` of `res`; `SimSourceError` when `res` has
    errors other than invalidity (an invalid gait is still simulated, to show what it does)."""
    if blocking_errors(res, allow_invalid=True):
        raise SimSourceError(res)
    if name in res.gaits:
        tab, rep = _gait(res, name)
        return Played(library=rt.Library([tab]), start=name, report=rep, robot=res.gaits[name].gait.robot)
    if name not in res.transitions:
        raise ValueError(f"no gait or transition {name!r} in the checked files")
    from ..timeline import transition_report

    ta = res.transitions[name]
    rep = transition_report(ta)
    t = table_of(res, name)
    ttab = rt.make_table("transition", rep, t.grid, t.position, t.velocity, t.contact, t.legs, t.joints)
    src, _ = _gait(res, rep["from"])
    dst, _ = _gait(res, rep["to"])
    lib = rt.Library([src, dst, ttab])
    lib.check()
    return Played(library=lib, start=rep["from"], report=rep, robot=ta.transition.robot)


def _gait(res: Result, name: str) -> tuple[rt.Table, dict[str, Any]]:
    a = res.gaits[name]
    t = table_of(res, name)
    tab = rt.make_table("gait", {"name": name, "period_s": float(a.gait.period)}, t.grid, t.position,
                        t.velocity, t.contact, t.legs, t.joints)
    return tab, gait_report(a)


def library(res: Result) -> tuple[rt.Library, dict[str, Robot]]:
    """Every gait and transition of `res` as one runtime library (the player routes through its
    transitions), and each declaration's robot; `SimSourceError` as for `played`."""
    if blocking_errors(res, allow_invalid=True):
        raise SimSourceError(res)
    from ..timeline import transition_report

    tabs = [_gait(res, name)[0] for name in res.gaits]
    robots = {name: a.gait.robot for name, a in res.gaits.items()}
    for name, ta in res.transitions.items():
        t = table_of(res, name)
        tabs.append(rt.make_table("transition", transition_report(ta), t.grid, t.position, t.velocity, t.contact,
                                  t.legs, t.joints))
        robots[name] = ta.transition.robot
    lib = rt.Library(tabs)
    lib.check()
    return lib, robots
