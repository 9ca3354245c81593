"""The published JSON format: every document gaitc writes validates against the models of
`gaitdsl/document.py` (extra keys forbidden, so an undocumented field fails), and the
committed JSON Schema files in docs/schema/ are what `scripts/schema.py` generates."""

from __future__ import annotations

import copy
import importlib.util
import json
import subprocess
import sys

import pytest
from conftest import ROOT, cli_imports, run_gaitc
from pydantic import BaseModel, ValidationError

from gaitdsl.api import check, compile_paths
from gaitdsl.cli.common import document as _document
from gaitdsl.document import (
    SCHEMAS,
    CompiledGait,
    CompiledTransition,
    Diagnostic,
    Document,
    FamilyReport,
    GaitReport,
    TransitionDocument,
    TransitionReport,
)

LIBRARIES = [str(ROOT / "gaits" / "rhex"), str(ROOT / "gaits" / "rise")]

# a robot without joints (no `joints`, no table positions) with an invalid gait (violations, G320)
QUAD = """robot quad {
    leg 1 "left front"
    leg 2
    leg 3
    leg 4
    valid when stance >= 2
}
gait walk on quad { period 1 s offset 0 0.25 0.5 0.75 duty 0.75 stride 0.1 m }
gait crawl on quad { period 1.2 s offset 0 0.5 0.25 0.75 duty 0.8 stride 0.1 m }
gait hop on quad { period 1 s offset 0 0 0 0 duty 0.3 }
"""


def validate(model: type[BaseModel], doc: dict) -> None:
    """`doc` validates, and the model gives it back key for key, in the same order: every
    field of the document is described, in the documents' order."""
    parsed = model.model_validate(doc)
    back = parsed.model_dump(mode="json", by_alias=True, exclude_unset=True)
    assert json.dumps(back) == json.dumps(doc)


def report_model(report: dict) -> type[BaseModel]:
    return {"gait": GaitReport, "transition": TransitionReport, "family": FamilyReport}[report["kind"]]


@pytest.fixture(scope="module")
def bundled():
    return check(LIBRARIES)


@pytest.fixture(scope="module")
def check_document(bundled):
    return json.loads(_document(bundled.reports(), bundled.diagnostics))


# ----------------------------------------------------------------- every bundled document validates

def test_every_bundled_report_validates(bundled):
    reports = bundled.reports()
    assert {r["kind"] for r in reports} == {"gait", "transition", "family"}
    for r in reports:
        validate(report_model(r), r)


def test_the_check_document_of_both_libraries_validates(check_document):
    validate(Document, check_document)
    assert len(check_document["reports"]) > 300


@pytest.mark.parametrize("command", [["check", "validity"], ["report"]])
def test_check_and_report_documents_validate(command):
    # (the same document as `_document` above; @rhex alone keeps the subprocesses short)
    r = run_gaitc(*command, "@rhex", "--format", "json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    validate(Document, doc)
    assert {x["kind"] for x in doc["reports"]} == {"gait", "transition", "family"}


def test_a_document_with_diagnostics_and_an_invalid_gait_validates(tmp_path):
    bad = tmp_path / "bad.gait"
    bad.write_text(QUAD + "gait broken on quad { period 0.5 s offset 0 0 0 duty 0.5 }\n", encoding="utf-8")
    r = run_gaitc("check", "validity", bad, "--format", "json")
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    validate(Document, doc)
    codes = {d["code"] for d in doc["diagnostics"]}
    assert {"G301", "G320"} <= codes, codes
    hop = next(x for x in doc["reports"] if x["name"] == "hop")
    assert hop["validity"]["violations"] and "joints" not in hop


def test_the_error_document_of_simulate_json_validates(tmp_path):
    """`gaitc simulate --json` on a source with errors prints the check document (its own
    report of a run, `gaitc_sim`, is not described here)."""
    bad = tmp_path / "bad.gait"
    bad.write_text(QUAD.replace("duty 0.3", "duty 1.3"), encoding="utf-8")
    r = run_gaitc("simulate", bad, "--name", "walk", "--json")
    assert r.returncode == 1, r.stderr
    doc = json.loads(r.stdout)
    validate(Document, doc)
    assert doc["reports"] == [] and "G305" in {d["code"] for d in doc["diagnostics"]}


def test_documents_of_the_diagnostics_corpus_validate():
    """Every located and unlocated diagnostic the corpus gives fits the Diagnostic model."""
    corpus = sorted(p for p in (ROOT / "tests" / "diagnostics").iterdir() if p.suffix == ".gait" or p.is_dir())
    seen = set()
    for case in corpus:
        res = check([str(case)])
        validate(Document, json.loads(_document(res.reports(), res.diagnostics)))
        seen |= {d.code for d in res.diagnostics}
    assert len(seen) > 40


@pytest.mark.parametrize("a, b", [("@rhex/tripod.gait", "@rhex/stair.gait"),
                                  ("@rise/pentapod_down.gait", "@rise/pentapod_left.gait")])
def test_transition_documents_validate(tmp_path, a, b):
    r = run_gaitc("transition", a, b, "-o", tmp_path / "t.gait", "--format", "json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    validate(TransitionDocument, doc)
    (report,) = doc["reports"]
    assert isinstance(report["proven_optimal"], bool)


@pytest.mark.parametrize("edit, code", [(("from tripod at 0.63", "from tripod at -1.5"), "G401"),
                                        (("leg 3 flight 0.53 s", "leg 3 flight 0.5 s"), "G401"),
                                        (("end 0.883 s", "end -2 s"), "G406")])
def test_the_report_of_a_broken_transition_validates(tmp_path, edit, code):
    """A transition with errors is still reported, with the values as written."""
    text = (ROOT / "gaits" / "rhex" / "transitions" / "walk_to_stair_left.gait").read_text(encoding="utf-8")
    assert edit[0] in text
    broken = tmp_path / "t.gait"
    broken.write_text(text.replace(edit[0], edit[1]).replace('import "../', 'import "@rhex/'), encoding="utf-8")
    res = check([str(broken)])
    doc = json.loads(_document(res.reports(), res.diagnostics))
    assert doc["reports"] and code in {d["code"] for d in doc["diagnostics"]}
    validate(Document, doc)
    if code == "G401":  # a switch off the source's liftoffs: not analysed, so no stance
        assert "stance" not in doc["reports"][0] and doc["reports"][0]["validity"]["rule"] == ""


def test_a_failed_transition_document_validates(tmp_path):
    r = run_gaitc("transition", "@rhex/tripod.gait", "@rise/pentapod_left.gait", "-o", tmp_path / "t.gait",
                  "--format", "json")
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    validate(TransitionDocument, doc)
    assert doc["reports"] == [] and doc["diagnostics"][0]["code"] == "G408"


def test_compiled_json_tables_validate(tmp_path):
    quad = tmp_path / "quad.gait"
    quad.write_text(QUAD.replace("gait hop", "# gait hop"), encoding="utf-8")
    res, written = compile_paths([str(ROOT / "gaits" / "rhex")], tmp_path / "rhex", ["json"])
    assert not res.errors
    r = run_gaitc("transition", quad, quad, "--from", "walk", "--to", "crawl", "-o", tmp_path / "t.gait")
    assert r.returncode == 0, r.stderr
    quad_res, quad_written = compile_paths([str(quad), str(tmp_path / "t.gait")], tmp_path / "quad", ["json"],
                                           samples=20)
    assert not quad_res.errors
    kinds = set()
    for path in written + quad_written:
        doc = json.loads(path.read_text(encoding="utf-8"))
        validate(CompiledGait if doc["kind"] == "gait" else CompiledTransition, doc)
        kinds.add((doc["kind"], "position" in doc["table"]))
    assert kinds == {("gait", True), ("transition", True), ("gait", False), ("transition", False)}


# ----------------------------------------------------------------- the models can fail

def _gait(check_document) -> dict:
    return copy.deepcopy(next(r for r in check_document["reports"] if r["kind"] == "gait" and "joints" in r))


def _transition(check_document) -> dict:
    return copy.deepcopy(next(r for r in check_document["reports"] if r["kind"] == "transition"))


def _drop(doc: dict, key: str) -> dict:
    del doc[key]
    return doc


DIAGNOSTIC = {"code": "G320", "severity": "error", "message": "gait is invalid", "file": "a.gait", "line": 1,
              "column": 6, "end_line": 1, "end_column": 9, "hint": None}

# name -> (model, the document made bad, the key the error must name)
MUTATIONS = {
    "missing required field": lambda g, t: (GaitReport, _drop(g, "period_s"), "period_s"),
    "missing nullable field": lambda g, t: (TransitionReport, _drop(t, "proven_optimal"), "proven_optimal"),
    "wrong type": lambda g, t: (GaitReport, {**g, "duty": "0.5"}, "duty"),
    "wrong type inside": lambda g, t: (GaitReport, {**g, "stance": {**g["stance"], "min": 1.5}}, "min"),
    "extra field": lambda g, t: (GaitReport, {**g, "undocumented": 1}, "undocumented"),
    "extra nested field": lambda g, t: (TransitionReport, {**t, "validity": {**t["validity"], "x": 0}}, "x"),
    "null where absent is meant": lambda g, t: (GaitReport, {**g, "joints": None}, "joints"),
    "the Python name of a key": lambda g, t: (TransitionReport, {("from_" if k == "from" else k): v
                                                                 for k, v in t.items()}, "from"),
    "unknown switch kind": lambda g, t: (TransitionReport, {**t, "legs_schedule": [
        {**t["legs_schedule"][0], "kind": "hop"}]}, "kind"),
    "phase out of range": lambda g, t: (GaitReport, {**g, "offset": [1.5] * len(g["offset"])}, "offset"),
    "unknown version": lambda g, t: (GaitReport, {**g, "gaitc": 2}, "gaitc"),
    "report of the wrong kind": lambda g, t: (Document, {"gaitc": 1, "reports": [{**g, "kind": "transition"}],
                                                         "diagnostics": []}, "reports"),
    "bad diagnostic code": lambda g, t: (Diagnostic, {**DIAGNOSTIC, "code": "E1"}, "code"),
    "bad severity": lambda g, t: (Diagnostic, {**DIAGNOSTIC, "severity": "note"}, "severity"),
}


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_a_mutated_document_fails(check_document, mutation):
    gait, transition = _gait(check_document), _transition(check_document)
    validate(GaitReport, gait)
    validate(TransitionReport, transition)
    validate(Diagnostic, DIAGNOSTIC)
    model, bad, key = MUTATIONS[mutation](gait, transition)
    with pytest.raises(ValidationError) as e:
        model.model_validate(bad)
    assert any(key in err["loc"] for err in e.value.errors()), e.value


# ----------------------------------------------------------------- docs/schema and start-up

def test_committed_schema_files_are_generated_now():
    spec = importlib.util.spec_from_file_location("schema_script", ROOT / "scripts" / "schema.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    files = script.generate()
    assert set(files) == {f"{stem}.schema.json" for stem in SCHEMAS}
    committed = {p.name: p.read_text(encoding="utf-8") for p in (ROOT / "docs" / "schema").glob("*.schema.json")}
    assert committed == files, "docs/schema/ is stale: run python scripts/schema.py"
    for text in files.values():
        schema = json.loads(text)
        assert schema["additionalProperties"] is False and text.endswith("}\n")


def test_the_schema_names_the_keys_as_the_documents_do():
    transition = json.loads((ROOT / "docs" / "schema" / "transition_report.schema.json").read_text())
    assert list(transition["properties"])[:8] == ["gaitc", "kind", "name", "robot", "source", "legs",
                                                  "leg_labels", "from"]
    assert "class" in transition["$defs"]["Stance"]["properties"]
    assert "stance" not in transition["required"] and "proven_optimal" in transition["required"]


def test_gaitc_check_does_not_import_the_models():
    """The models are for the tests and the outside: the library builds its documents without
    pydantic (typer, from 0.2x, imports pydantic itself, so the CLI is checked for the module)."""
    for command in (["check", "validity"], ["report"]):
        code, mods = cli_imports(*command, "@rhex/tripod.gait", "--format", "json")
        assert code == 0
        assert "gaitdsl.document" not in mods
    script = ("import json, sys, gaitdsl\n"
              "json.dumps(gaitdsl.check(['@rhex']).reports())\n"
              "assert 'pydantic' not in sys.modules and 'gaitdsl.document' not in sys.modules\n")
    r = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=300,
                       check=False)
    assert r.returncode == 0, r.stderr
