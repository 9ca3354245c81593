#!/usr/bin/env python
"""Golden outputs: hashes of everything gaitc writes for its bundled libraries.

A refactoring must leave every output byte-identical. This script runs the commands below
in a fresh folder, hashes every file they write and what they print (with the exit
status), and either records the hashes in `tests/data/golden.json` or compares with it:

    python scripts/golden.py --write    # record (after a deliberate change of output)
    python scripts/golden.py            # compare; exit 1 and list what differs
    python scripts/golden.py --only compile --only check_json   # a quicker partial compare

`tests/test_golden.py` runs the comparison.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "data" / "golden.json"
RHEX = str(ROOT / "gaits" / "rhex")
RISE = str(ROOT / "gaits" / "rise")

# (label, arguments); output paths are relative to the run folder
COMMANDS: list[tuple[str, list[str]]] = [
    ("compile", ["compile", RHEX, RISE, "-o", "compile",
                 "-f", "json", "-f", "csv", "-f", "npz", "-f", "c", "-f", "yaml"]),
    ("transition_rhex", ["transition", "--all", RHEX, "-o", "transition_rhex", "--jobs", "2"]),
    ("transition_rise", ["transition", "--all", RISE, "-o", "transition_rise", "--jobs", "2"]),
    ("plot_rhex", ["plot", "--all", RHEX, "-o", "plot_rhex"]),
    # every figure of @rise would take 7 minutes: its gaits and a sample of its transitions
    ("plot_rise", ["plot", "--all", "rise_sample", "-o", "plot_rise"]),
    ("plot_pair", ["plot", str(ROOT / "gaits" / "rhex" / "transitions" / "walk_to_stair_left.gait"),
                   "-o", "plot_pair.svg"]),
    ("check_json", ["check", "validity", RHEX, RISE, "--format", "json"]),
    ("check_text", ["check", "validity", RHEX, RISE]),
    ("report_json", ["report", RHEX, RISE, "--format", "json"]),
    ("report_text", ["report", RHEX, RISE]),
    ("report_html", ["report", RHEX, "--html", "report_rhex.html"]),
]


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def compute(only: list[str] | None = None) -> dict[str, str]:
    """Run the commands in a temporary folder; return {name: sha256} for outputs and streams."""
    hashes: dict[str, str] = {}
    env = dict(os.environ)
    env.pop("GAITC_DEBUG", None)
    env["PYTHONHASHSEED"] = "0"
    env["PYTHONPATH"] = str(ROOT)  # this checkout's gaitdsl, whatever is installed
    # inside the checkout, so that the relative imports written into transitions do not
    # depend on where the checkout or the temporary folder is
    with tempfile.TemporaryDirectory(dir=ROOT, prefix=".golden-") as tmp:
        run = Path(tmp)
        sample = run / "rise_sample"
        (sample / "transitions").mkdir(parents=True)
        for f in sorted(Path(RISE).glob("*.gait")):
            (sample / f.name).write_bytes(f.read_bytes())
        picked = sorted(Path(RISE, "transitions").glob("*.gait"))[::40]
        picked.append(Path(RISE, "transitions", "tripod_up_to_pentapod_high_duty.gait"))
        for f in picked:  # their imports name the copies beside them, not the bundled files
            (sample / "transitions" / f.name).write_bytes(f.read_bytes().replace(b'"@rise/', b'"../'))
        for label, args in COMMANDS:
            if only and label not in only:
                continue
            p = subprocess.run([sys.executable, "-m", "gaitdsl.cli", *args], cwd=run, env=env,
                               capture_output=True, timeout=1800)
            # printed paths are the library's absolute paths: make them relative to the repo
            out = p.stdout.replace(str(ROOT).encode(), b"<root>")
            err = p.stderr.replace(str(ROOT).encode(), b"<root>")
            out = re.sub(rb"in [0-9.]+ s \(", b"in <time> s (", out)  # `--all`'s wall time
            hashes[f"{label}: exit"] = str(p.returncode)
            hashes[f"{label}: stdout"] = _sha(out)
            hashes[f"{label}: stderr"] = _sha(err)
        for f in sorted(run.rglob("*")):
            if f.is_file() and not f.is_relative_to(sample):
                data = f.read_bytes().replace(str(ROOT).encode(), b"<root>")
                hashes[f.relative_to(run).as_posix()] = _sha(data)
    return hashes


def differences(expected: dict[str, str], actual: dict[str, str], partial: bool = False) -> list[str]:
    """Lines naming every entry that is missing, new or different (`partial`: only those run)."""
    lines = []
    for k in sorted(set(expected) | set(actual)):
        if k not in actual:
            if partial:
                continue
            lines.append(f"missing: {k}")
        elif k not in expected:
            lines.append(f"new:     {k}")
        elif expected[k] != actual[k]:
            lines.append(f"changed: {k}")
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"record the hashes in {GOLDEN.relative_to(ROOT)}")
    ap.add_argument("--only", action="append", metavar="LABEL",
                    help="run only this command (repeatable): " + ", ".join(c for c, _ in COMMANDS))
    args = ap.parse_args()
    if args.write and args.only:
        ap.error("--write records every command: leave out --only")
    actual = compute(args.only)
    if args.write:
        GOLDEN.write_text(json.dumps(actual, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        print(f"wrote {GOLDEN.relative_to(ROOT)} ({len(actual)} entries)")
        return 0
    diff = differences(json.loads(GOLDEN.read_text(encoding="utf-8")), actual, partial=bool(args.only))
    for line in diff:
        print(line)
    print("identical" if not diff else f"{len(diff)} differences")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
