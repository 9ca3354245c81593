"""Every output gaitc writes for its bundled libraries is byte-identical to the recorded one
(scripts/golden.py; re-record with `python scripts/golden.py --write` after a deliberate
change of output, and say why in the commit)."""

import importlib.util
import json

import pytest
from conftest import ROOT

pytestmark = pytest.mark.slow


def _golden():
    spec = importlib.util.spec_from_file_location("golden", ROOT / "scripts" / "golden.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_outputs_are_byte_identical_to_the_recorded_ones():
    golden = _golden()
    expected = json.loads(golden.GOLDEN.read_text(encoding="utf-8"))
    assert len(expected) > 1000  # compile, transitions, figures, reports of both libraries
    diff = golden.differences(expected, golden.compute())
    assert not diff, "\n".join(diff[:50])


def test_the_comparison_sees_a_change():
    golden = _golden()
    assert golden.differences({"a": "1", "b": "2"}, {"a": "1", "b": "3", "c": "4"}) == ["changed: b", "new:     c"]
    assert golden.differences({"a": "1", "b": "2"}, {"a": "1"}) == ["missing: b"]
    assert golden.differences({"a": "1", "b": "2"}, {"a": "1"}, partial=True) == []
