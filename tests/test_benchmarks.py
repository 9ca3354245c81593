"""benchmarks/run.py keeps working: `--quick` runs every row and writes valid JSON.

Timing targets are deliberately not asserted (shared CI machines are noisy); only that each
row is present, well formed and, where it has a baseline, a positive finite ratio.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ROWS = ["cli", "stance", "table", "transition_library", "transition_vs_grid", "transition_scaling",
        "transition_24_legs", "player", "lsp"]


def test_quick_benchmarks_write_every_row(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick", "--json", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    doc = json.loads(out.read_text())
    assert doc["quick"] is True
    for key in ("platform", "cpu", "cores", "python", "numpy"):
        assert doc["machine"][key] not in (None, ""), key
    rows = {row["name"]: row for row in doc["rows"]}
    assert list(rows) == ROWS
    for name, row in rows.items():
        for key in ("what", "value", "unit", "baseline", "ratio", "target", "met"):
            assert key in row, (name, key)
        if row.get("skipped"):
            continue
        if row["ratio"] is not None:
            assert math.isfinite(row["ratio"]) and row["ratio"] > 0, name
            assert isinstance(row["met"], bool) or (row["met"] is None and row["target"] == "(reported)"), name
    assert rows["stance"]["sampled_min_count_wrong"] >= 0
    assert rows["table"]["positions_agree"] is True  # the numpy baseline computes the same table
    assert rows["transition_vs_grid"]["objective"]["worse"] == 0  # the search is never worse
    assert rows["transition_library"]["pairs"]
    assert all(c["ms"] is None or c["ms"] > 0 for c in rows["transition_scaling"]["cells"].values())
    player = rows["player"]
    assert player.get("skipped") == "skipped: no gaitdsl.runtime" or player["value"] > 0
    lsp = rows["lsp"]
    assert lsp.get("skipped") == "skipped: no pygls ([lsp])" or (lsp["value"] > 0 and lsp["lines"] == 300)
    assert "gaitc benchmarks" in r.stdout and "cli" in r.stdout
