"""The command line as a user meets it (SPEC §6), run in subprocesses."""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import RHEX, ROOT
from conftest import run_gaitc as _run_gaitc


def run_gaitc(*args, cwd=None, env=None):
    """conftest's runner, also from a temp folder (the package is found via PYTHONPATH)."""
    return _run_gaitc(*args, cwd=cwd, env={"PYTHONPATH": str(ROOT), **(env or {})})

ROBOT = """robot bot {
    leg 1 at ( 0.1,  0.1) m
    leg 2 at ( 0.1, -0.1) m
    leg 3 at (-0.1,  0.1) m
    leg 4 at (-0.1, -0.1) m
    joint hip rotary
    valid when stance >= 2
}
"""
GOOD = ROBOT + """gait trot on bot {
    period 0.5 s
    offset 0 0.5 0.5 0
    duty 0.6
    stride 0.1 m
    shape hip = buehler(sweep 40 deg, center 0 deg)
}
"""
INVALID = ROBOT + """gait hop on bot {
    period 0.5 s
    offset 0 0.5 0.5 0
    duty 0.4
    shape hip = buehler(sweep 40 deg, center 0 deg)
}
"""
DIAGNOSTIC_FIELDS = {"code", "severity", "message", "file", "line", "column", "end_line", "end_column", "hint"}
TRACEBACK = re.compile(r"Traceback \(most recent call last\)|^\s+File \".*\", line \d+", re.M)


def no_traceback(p: subprocess.CompletedProcess) -> None:
    assert not TRACEBACK.search(p.stderr), p.stderr
    assert not TRACEBACK.search(p.stdout), p.stdout
    assert "internal error" not in p.stderr, p.stderr


# ----------------------------------------------------------------- exit status

def test_good_library_exits_0():
    p = run_gaitc("check", "validity", "@rhex")
    assert p.returncode == 0, p.stderr
    assert "gait tripod: valid" in p.stdout and "gait stair: valid" in p.stdout
    assert p.stderr == ""


def test_invalid_gait_exits_1(write):
    f = write("hop.gait", INVALID)
    p = run_gaitc("check", "validity", f)
    assert p.returncode == 1
    assert "INVALID" in p.stdout
    assert "error[G320]" in p.stderr
    no_traceback(p)


def test_source_error_exits_1(write):
    f = write("bad.gait", ROBOT + "gait g on bot { period 0.5 }\n")
    p = run_gaitc("check", "validity", f)
    assert p.returncode == 1
    assert "error[G302]" in p.stderr
    no_traceback(p)


@pytest.mark.parametrize("args", [
    ["check", "validity", "no/such/file.gait"],
    ["check", "validity", "@no_such_library"],
    ["check", "validity", "@rhex/no_such.gait"],
    ["report", "does_not_exist"],
    ["compile", "nowhere.gait"],
    ["check", "validity", "--format", "xml", "@rhex"],
    ["check", "validity", "--no-such-option", "@rhex"],
    ["check", "validity"],
    ["compile", "@rhex", "-f", "pdf"],
    ["compile", "@rhex", "--samples", "0"],
    ["compile", "@rhex", "--samples", "many"],
    ["no-such-command"],
])
def test_bad_usage_exits_2(args, tmp_path):
    p = run_gaitc(*args, cwd=tmp_path)
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert p.stderr.strip()
    no_traceback(p)
    assert list(tmp_path.iterdir()) == []


def test_missing_path_message_names_it(tmp_path):
    p = run_gaitc("check", "validity", "ghost.gait", cwd=tmp_path)
    assert p.returncode == 2 and "ghost.gait" in p.stderr
    p = run_gaitc("check", "validity", "@rhx", cwd=tmp_path)
    assert p.returncode == 2 and "@rhx" in p.stderr and "@rhex" in p.stderr  # lists what exists


def test_folder_without_gait_files_is_usage_error(tmp_path):
    (tmp_path / "empty").mkdir()
    p = run_gaitc("check", "validity", "empty", cwd=tmp_path)
    assert p.returncode == 2
    no_traceback(p)


# ----------------------------------------------------------------- text diagnostics

def test_text_diagnostic_layout(tmp_path):
    (tmp_path / "walk.gait").write_text(ROBOT + """gait g on bot {
    period 0.5 s
    offset 0 0.5 0.5 0
    duty 0.6
    leg 7 duty 0.5
    shape hip = buehler(sweep 40 deg, center 0 deg)
}
""", encoding="utf-8")
    p = run_gaitc("check", "validity", "walk.gait", cwd=tmp_path)
    assert p.returncode == 1
    lines = p.stderr.splitlines()
    assert lines[0] == "walk.gait:13:9: error[G205]: robot 'bot' has no leg '7'"
    assert lines[1] == "  13 |     leg 7 duty 0.5"
    assert lines[2] == "     |         ^"
    assert lines[3].startswith("  hint: ")


def test_caret_spans_the_whole_token(tmp_path):
    (tmp_path / "w.gait").write_text("robot r {\n    legs 1\n}\n", encoding="utf-8")
    p = run_gaitc("check", "validity", "w.gait", cwd=tmp_path)
    lines = p.stderr.splitlines()
    assert lines[0].startswith("w.gait:2:5: error[G102]: unexpected word `legs`")
    assert lines[2] == "     |     ^^^^"
    assert "did you mean `leg`?" in p.stderr


def test_tab_is_one_column_and_caret_follows_tabs(tmp_path):
    (tmp_path / "t.gait").write_text("robot r {\n\tleg 1\n\tleg 1\n}\n", encoding="utf-8")
    p = run_gaitc("check", "validity", "t.gait", cwd=tmp_path)
    lines = p.stderr.splitlines()
    assert lines[0].startswith("t.gait:3:6: error[G210]")
    assert lines[2] == "     | \t    ^"


def test_every_error_of_a_run_is_reported(tmp_path):
    (tmp_path / "many.gait").write_text(ROBOT + """gait g on bot {
    period 0.5 m
    offset 0 0.5 0.5 0 s
    duty 1.5
    shape knee = buehler(sweep 40 deg, center 0 deg)
}
""", encoding="utf-8")
    p = run_gaitc("check", "validity", "--format", "json", "many.gait", cwd=tmp_path)
    codes = sorted(d["code"] for d in json.loads(p.stdout)["diagnostics"])
    assert codes == ["G209", "G303", "G304", "G305", "G307"]  # G307: hip has no shape, said once


def test_import_cycle_reported_at_the_closing_import(tmp_path):
    (tmp_path / "a.gait").write_text('import "b.gait"\nrobot r { leg 1 }\n', encoding="utf-8")
    (tmp_path / "b.gait").write_text('# b\nimport "a.gait"\n', encoding="utf-8")
    p = run_gaitc("check", "validity", "a.gait", cwd=tmp_path)
    assert p.returncode == 1
    assert p.stderr.splitlines()[0].startswith("b.gait:2:8: error[G202]: import cycle: a.gait -> b.gait -> a.gait")


def test_bundled_import_from_a_user_file(tmp_path):
    (tmp_path / "wave.gait").write_text("""import "@rhex/rhex.gait"
gait wave on rhex {
    period 1.2 s
    offset 0 1/3 2/3 1/2 5/6 1/6
    duty 0.7
    shape hip = buehler(sweep 40 deg, center 0 deg)
}
""", encoding="utf-8")
    p = run_gaitc("check", "validity", "--format", "json", "wave.gait", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert [r["name"] for r in doc["reports"]] == ["wave"]  # imports are checked, not reported
    assert doc["reports"][0]["source"] == "wave.gait"
    assert doc["diagnostics"] == []


def test_unknown_library_in_import_is_a_located_error(tmp_path):
    (tmp_path / "u.gait").write_text('import "@rhx/rhex.gait"\n', encoding="utf-8")
    p = run_gaitc("check", "validity", "u.gait", cwd=tmp_path)
    assert p.returncode == 1
    assert p.stderr.startswith("u.gait:1:8: error[G212]")
    assert "@rhex" in p.stderr


# ----------------------------------------------------------------- JSON documents

def test_json_document_shape(tmp_path):
    (tmp_path / "good.gait").write_text(GOOD, encoding="utf-8")
    p = run_gaitc("check", "validity", "--format", "json", "good.gait", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert set(doc) == {"gaitc", "reports", "diagnostics"} and doc["gaitc"] == 1
    (r,) = doc["reports"]
    assert r["kind"] == "gait" and r["name"] == "trot" and r["robot"] == "bot" and r["source"] == "good.gait"
    assert r["legs"] == ["1", "2", "3", "4"] and r["validity"]["valid"] is True
    assert "table" not in r
    assert doc["diagnostics"] == []


def test_json_diagnostic_fields(tmp_path):
    (tmp_path / "bad.gait").write_text(ROBOT + "gait g on bot {\n    period 0.5\n}\n", encoding="utf-8")
    p = run_gaitc("check", "validity", "--format", "json", "bad.gait", cwd=tmp_path)
    assert p.returncode == 1
    assert p.stderr == ""  # in json mode the diagnostics are in the document
    doc = json.loads(p.stdout)
    assert doc["reports"] == []
    for d in doc["diagnostics"]:
        assert set(d) == DIAGNOSTIC_FIELDS
        assert re.fullmatch(r"G\d{3}", d["code"]) and d["severity"] in ("error", "warning")
        assert d["file"] == "bad.gait"
        assert all(isinstance(d[k], int) and d[k] >= 1 for k in ("line", "column", "end_line", "end_column"))
    g302 = [d for d in doc["diagnostics"] if d["code"] == "G302"]
    assert g302 == [{"code": "G302", "severity": "error", "message": "period needs a unit (time)",
                     "file": "bad.gait", "line": 10, "column": 12, "end_line": 10, "end_column": 15,
                     "hint": "add a unit after the value(s), e.g. `0.5 s`"}]


def test_report_json_has_the_same_document(tmp_path):
    (tmp_path / "good.gait").write_text(GOOD, encoding="utf-8")
    a = json.loads(run_gaitc("report", "--format", "json", "good.gait", cwd=tmp_path).stdout)
    b = json.loads(run_gaitc("check", "validity", "--format", "json", "good.gait", cwd=tmp_path).stdout)
    assert a == b


def test_json_mode_syntax_error_still_one_document(tmp_path):
    (tmp_path / "s.gait").write_text("robot r {", encoding="utf-8")
    p = run_gaitc("report", "--format", "json", "s.gait", cwd=tmp_path)
    assert p.returncode == 1
    doc = json.loads(p.stdout)
    assert [d["code"] for d in doc["diagnostics"]] == ["G103"]
    assert "never closed" in doc["diagnostics"][0]["hint"]


# ----------------------------------------------------------------- no tracebacks

ROBOT1 = "robot r { leg 1 joint hip rotary valid when stance >= 1 }\n"
BROKEN: dict[str, bytes] = {
    "empty": b"",
    "only_comment": b"# nothing here\n",
    "non_utf8": b"robot r { leg 1 \"\xff\xfe\" }\n",
    "latin1_comment": "# caf\u00e9\n".encode("latin-1"),
    "binary_junk": bytes(range(256)) * 4,
    "nul_bytes": b"robot r {\x00 leg 1 }\n",
    "bom": b"\xef\xbb\xbfrobot r { leg 1 valid when stance >= 1 }\n",
    "utf16": "robot r { leg 1 }\n".encode("utf-16"),
    "unclosed_brace": b"robot r {\n  leg 1\n",
    "unclosed_nested": b"robot r { leg 1 }\ngait g on r {\n period 1 s\n shape hip = keyframes linear {\n",
    "extra_close": b"robot r { leg 1 } }\n",
    "unterminated_string": b'robot r { leg 1 "left }\n',
    "nan": ROBOT1.encode() + b"gait g on r { period NaN s offset 0 duty 1 }\n",
    "infinity": ROBOT1.encode() + b"gait g on r { period 1 s offset inf duty 1 }\n",
    "huge_exponent": ROBOT1.encode() + b"gait g on r { period 1e999999 s offset 0 duty 1 }\n",
    "tiny_exponent": ROBOT1.encode() + b"gait g on r { period 1e-999999 s offset 0 duty 1 }\n",
    "overflowing_double": ROBOT1.encode() + b"gait g on r { period 1 s offset 0 duty 1 stride 1e308 m }\n",
    "long_digits": ROBOT1.encode() + b"gait g on r { period 1 s offset 0." + b"3" * 5000 + b" duty 1 }\n",
    "zero_denominator": ROBOT1.encode() + b"gait g on r { period 1/0 s offset 0 duty 1 }\n",
    "keyword_names": b"robot gait { leg stance }\ngait on on robot {}\n",
    "keyword_glued": b"robot r { legs 1 leg1 }\n",
    "folder_import": b'import "."\n',
    "parent_import": b'import ".."\n',
    "empty_import": b'import ""\n',
    "absolute_missing_import": b'import "/nonexistent/dir/x.gait"\n',
    "bundled_folder_import": b'import "@rhex"\n',
    "self_import": b'import "self.gait"\n',
    "deep_not": b"robot r { leg 1 valid when " + b"not " * 20000 + b"stance >= 1 }\n",
    "deep_parens": b"robot r { leg 1 valid when " + b"(" * 20000 + b"stance >= 1" + b")" * 20000 + b" }\n",
    "long_and_chain": b"robot r { leg 1 valid when " + b"stance >= 1 and " * 20000 + b"stance >= 1 }\n",
    "many_legs": b"robot r {\n" + b"".join(b"leg %d\n" % i for i in range(500)) + b"}\n",
    "gait_on_gait": ROBOT1.encode() + b"gait g on r { period 1 s offset 0 duty 1 }\ngait h on g {}\n",
    "shape_cycle": b"shape a = b\nshape b = a\n" + ROBOT1.encode()
                   + b"gait g on r { period 1 s offset 0 duty 0.5 shape hip = a }\n",
    "buehler_on_full_duty": ROBOT1.encode()
                            + b"gait g on r { period 1 s offset 0 duty 1 "
                              b"shape hip = buehler(sweep 1 rad, center 0 rad) }\n",
    "empty_buehler": ROBOT1.encode() + b"gait g on r { period 1 s offset 0 duty 0.5 shape hip = buehler() }\n",
    "cubic_one_key": ROBOT1.encode()
                     + b"gait g on r { period 1 s offset 0 duty 0.5 "
                       b"shape hip = keyframes cubic { stance 0: 0 deg } }\n",
    "margin_without_unit": b"robot r { leg 1 at (0, 0) m valid when margin >= 0.1 }\n",
    "transition_half_written": ROBOT1.encode() + b"gait a on r { period 1 s offset 0 duty 1 }\n"
                               + b"transition t on r { from a at 0 to zz at 0 leg 1 flight 1 s -> }\n",
    "transition_unknown_everything": b"transition t on nobody { from x at 0 to y at 0 end 1 s }\n",
    "crlf_line_endings": b"robot r {\r\n  leg 1\r\n  leg 1\r\n}\r\n",
    "lone_cr": b"robot r {\r  leg 1\r}\r",
    "unicode_name": "robot r\u00e9 { leg 1 }\n".encode(),
    "emoji_label": "robot r { leg 1 \"\U0001f9bf\" leg 1 }\n".encode(),
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_input_never_gives_a_traceback(name, tmp_path):
    f = tmp_path / ("self.gait" if name == "self_import" else "case.gait")
    f.write_bytes(BROKEN[name])
    p = run_gaitc("check", "validity", f.name, cwd=tmp_path)
    no_traceback(p)
    assert p.returncode in (0, 1), (p.returncode, p.stderr)
    for line in p.stderr.splitlines():
        if "error[" in line or "warning[" in line:
            assert re.match(r"^\S.*:\d+:\d+: (error|warning)\[G\d{3}\]: \S", line), line
    q = run_gaitc("check", "validity", "--format", "json", f.name, cwd=tmp_path)
    no_traceback(q)
    assert q.returncode == p.returncode
    doc = json.loads(q.stdout)
    for d in doc["diagnostics"]:
        assert set(d) == DIAGNOSTIC_FIELDS and d["line"] is not None and d["column"] is not None
    if p.returncode == 1:
        assert doc["diagnostics"] or any(not r["validity"]["valid"] for r in doc["reports"])


def test_broken_inputs_give_the_expected_codes(tmp_path):
    want = {"non_utf8": "G104", "binary_junk": "G104", "utf16": "G104", "unclosed_brace": "G103",
            "nan": "G105", "infinity": "G105", "huge_exponent": "G105", "tiny_exponent": "G105",
            "overflowing_double": "G105", "long_digits": "G105", "zero_denominator": "G316",
            "keyword_names": "G211", "keyword_glued": "G102", "folder_import": "G106",
            "bundled_folder_import": "G106", "self_import": "G202", "deep_not": "G504",
            "many_legs": "G502", "gait_on_gait": "G204", "shape_cycle": "G207",
            "buehler_on_full_duty": "G308", "empty_buehler": "G314", "margin_without_unit": "G302",
            "crlf_line_endings": "G210", "emoji_label": "G210"}
    import gaitdsl

    for name, code in want.items():
        f = tmp_path / name / ("self.gait" if name == "self_import" else "case.gait")
        f.parent.mkdir()
        f.write_bytes(BROKEN[name])
        codes = [d.code for d in gaitdsl.check([f.as_posix()]).diagnostics]
        assert code in codes, (name, codes)


def test_crlf_and_tab_positions(tmp_path):
    import gaitdsl

    f = tmp_path / "c.gait"
    f.write_bytes(BROKEN["crlf_line_endings"])
    (d,) = gaitdsl.check([f.as_posix()]).diagnostics
    assert (d.span.line, d.span.column) == (3, 7)


# ----------------------------------------------------------------- compile

def test_compile_refuses_invalid_gait_and_writes_nothing(tmp_path):
    (tmp_path / "hop.gait").write_text(INVALID, encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "hop.json").write_text("old", encoding="utf-8")
    p = run_gaitc("compile", "hop.gait", "-o", "out", "-f", "json", "-f", "csv", cwd=tmp_path)
    assert p.returncode == 1
    assert "error[G320]" in p.stderr and "nothing written" in p.stderr
    assert sorted(x.name for x in out.iterdir()) == ["hop.json"]
    assert (out / "hop.json").read_text(encoding="utf-8") == "old"  # the old file is untouched
    no_traceback(p)


def test_compile_with_allow_invalid_writes(tmp_path):
    (tmp_path / "hop.gait").write_text(INVALID, encoding="utf-8")
    p = run_gaitc("compile", "hop.gait", "-o", "out", "--allow-invalid", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = json.loads((tmp_path / "out" / "hop.json").read_text(encoding="utf-8"))
    assert doc["validity"]["valid"] is False and doc["validity"]["violations"]


def test_compile_source_error_writes_nothing_even_with_allow_invalid(tmp_path):
    (tmp_path / "e.gait").write_text(GOOD.replace("period 0.5 s", "period 0.5"), encoding="utf-8")
    p = run_gaitc("compile", "e.gait", "-o", "out", "--allow-invalid", cwd=tmp_path)
    assert p.returncode == 1 and "G302" in p.stderr
    assert not (tmp_path / "out").exists() or list((tmp_path / "out").iterdir()) == []


ALL_FORMATS = ["-f", "json", "-f", "csv", "-f", "npz", "-f", "c", "-f", "yaml"]


def _compile_all(tmp_path: Path, out: str, env=None) -> dict[str, str]:
    p = run_gaitc("compile", "good.gait", "@rhex/tripod.gait", "@rhex/stair.gait", "-o", out, *ALL_FORMATS,
                  "--samples", "200", cwd=tmp_path, env=env)
    assert p.returncode == 0, p.stderr
    return {f.name: hashlib.sha256(f.read_bytes()).hexdigest() for f in sorted((tmp_path / out).iterdir())}


def test_compile_all_formats_deterministic(tmp_path):
    (tmp_path / "good.gait").write_text(GOOD, encoding="utf-8")
    a = _compile_all(tmp_path, "a", env={"PYTHONHASHSEED": "0"})
    b = _compile_all(tmp_path, "b", env={"PYTHONHASHSEED": "1"})
    c = _compile_all(tmp_path, "c", env={"PYTHONHASHSEED": "1"})
    names = {f"{g}.{e}" for g in ("trot", "tripod", "stair") for e in ("json", "csv", "npz", "h", "yaml")}
    assert set(a) == names
    assert a == b == c


def test_compiled_outputs_are_readable(tmp_path):
    np = pytest.importorskip("numpy")
    (tmp_path / "good.gait").write_text(GOOD, encoding="utf-8")
    p = run_gaitc("compile", "good.gait", "-o", "o", *ALL_FORMATS, "--samples", "100", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    o = tmp_path / "o"
    doc = json.loads((o / "trot.json").read_text(encoding="utf-8"))
    assert doc["gaitc"] == 1 and doc["table"]["samples"] == 100
    rows = (o / "trot.csv").read_text(encoding="utf-8").splitlines()
    assert rows[0] == "phase,leg,joint,position_rad,velocity_rad_s,contact"
    assert len(rows) == 1 + 100 * 4
    z = np.load(o / "trot.npz")
    assert z["position"].shape == (100, 4, 1) and z["contact"].dtype == np.uint8
    assert "ros__parameters" in (o / "trot.yaml").read_text(encoding="utf-8")


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_c_header_compiles_cleanly(tmp_path):
    (tmp_path / "good.gait").write_text(GOOD, encoding="utf-8")
    p = run_gaitc("compile", "good.gait", "@rhex", "-o", "h", "-f", "c", "--samples", "50", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    main = tmp_path / "main.c"
    main.write_text("""#include <stdio.h>
#include "trot.h"
#include "tripod.h"
#include "stair.h"
int main(void) {
    printf("%d %d %d %u %g\\n", BOT_TROT_SAMPLES, BOT_TROT_LEGS, BOT_TROT_JOINTS, (unsigned)bot_trot_contact[0],
           (double)bot_trot_position[1][0][0]);
    return RHEX_TRIPOD_LEGS == 6 && RHEX_STAIR_SAMPLES == 50 && bot_trot_duty[0] > 0.59f ? 0 : 1;
}
""", encoding="utf-8")
    exe = tmp_path / "main"
    cc = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I", str(tmp_path / "h"),
                         str(main), "-o", str(exe)], capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout
    assert run.stdout.split()[:3] == ["50", "4", "1"]


# ----------------------------------------------------------------- start-up weight

def test_check_validity_does_not_import_matplotlib(tmp_path):
    from conftest import cli_imports

    status, mods = cli_imports("check", "validity", RHEX)
    assert status == 0 and "gaitdsl.check" in mods  # the measurement works
    assert not sorted(m for m in mods if m.split(".")[0] in ("matplotlib", "PIL", "scipy"))


def test_importtime_has_no_matplotlib():
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "gaitdsl.cli", "check", "validity", RHEX],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0
    imported = [line.split("|")[-1].strip() for line in p.stderr.splitlines() if line.startswith("import time:")]
    assert "gaitdsl.check" in imported  # the measurement works
    assert not [m for m in imported if m.startswith("matplotlib")]


def test_output_is_whole_and_a_closed_pipe_ends_quietly():
    """gaitc ends with os._exit once its output is flushed (no interpreter teardown): the
    output must still arrive whole, and a reader that stops early (`| head`) must not turn
    into an internal error."""
    import os
    import subprocess
    import sys

    from conftest import ROOT

    env = {k: v for k, v in os.environ.items() if k != "GAITC_DEBUG"}
    full = subprocess.run([sys.executable, "-m", "gaitdsl.cli", "report", "@rhex", "--format", "json"],
                          cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert full.returncode == 0 and json.loads(full.stdout)["reports"]  # complete, parseable
    for cmd in (["check", "validity", "@rise"], ["report", "@rise"]):  # more than a pipe buffers
        proc = subprocess.Popen([sys.executable, "-m", "gaitdsl.cli", *cmd], cwd=ROOT, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        proc.stdout.readline()
        proc.stdout.close()  # like `| head -1`
        err = proc.stderr.read().decode()
        # 141 as for SIGPIPE, or 0 where typer's echo already swallowed the broken pipe;
        # before, `check validity` reported an internal error (exit 3)
        assert proc.wait(timeout=300) in (0, 141), err
        assert "internal error" not in err and "Traceback" not in err
