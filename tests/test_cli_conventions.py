"""Command-line conventions (issue 18, items 13 and 14): --version/-V, -h as --help, shell
completion, and help that renders cleanly: flags without a value, a readable name for what
each option takes, nothing split across lines at usual terminal widths."""

from __future__ import annotations

import re

import pytest
import typer
from conftest import cli_imports, run_gaitc

from gaitdsl import __version__
from gaitdsl.cli import app

COMMANDS = [[], ["check"], ["check", "validity"], ["report"], ["compile"], ["transition"], ["plot"], ["simulate"],
            ["fmt"], ["lsp"], ["import"], ["import", "ocs2"], ["import", "champ"], ["import", "syropod"]]
WIDTHS = (80, 120)


def _click_command(path):
    cmd = typer.main.get_command(app)
    for name in path:
        cmd = cmd.commands[name]
    return cmd


def _help(path, width, flag="--help"):
    r = run_gaitc(*path, flag, env={"COLUMNS": str(width)})
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    return r.stdout


def test_every_command_is_covered():
    def walk(cmd, path):
        yield path
        for name, sub in getattr(cmd, "commands", {}).items():
            yield from walk(sub, [*path, name])

    assert sorted(walk(typer.main.get_command(app), [])) == sorted(COMMANDS)


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("path", COMMANDS, ids=lambda p: " ".join(p) or "gaitc")
def test_help_renders_without_artefacts(path, width):
    text = _help(path, width)
    assert text.startswith(f"Usage: gaitc {' '.join(path)}".rstrip())
    # no python-type metavars (`<bool>` after a flag, `<list[json|csv|npz|c|yaml]>`, `<str>`)
    assert not re.search(r"<(bool|str|int|float|path|list\[)", text), text
    assert all(len(line) <= width for line in text.splitlines()), text
    # an option's line: "  -o, --out DIR   help", the names and value in the first column
    columns = [re.split(r"\s{2,}", ln.strip())[0] for ln in text.splitlines() if ln.startswith("  -")]
    cmd = _click_command(path)
    for param in cmd.params:
        if param.param_type_name != "option" or param.hidden:
            continue
        opt = max(param.opts, key=len)
        (column,) = [c for c in columns if opt in re.split(r"[ ,]+", c)]
        if param.is_flag:  # a flag takes no value: nothing follows its name
            assert column.endswith(opt), column
        else:  # the value's name follows, whole, on the option's line
            assert param.metavar and column.endswith(f"{opt} {param.metavar}"), column
    for param in cmd.params:
        if param.param_type_name == "argument":
            assert param.metavar and re.search(rf"^  {re.escape(param.metavar)}\s", text, re.MULTILINE), text


@pytest.mark.parametrize("path", COMMANDS, ids=lambda p: " ".join(p) or "gaitc")
def test_h_is_help(path):
    assert _help(path, 100, "-h") == _help(path, 100, "--help")
    assert "-h, --help" in _help(path, 100, "-h")


def test_help_words_are_not_split_at_80_columns():
    """Every word of an option's help (as written in the source) appears whole in the help."""
    for path in COMMANDS:
        text = _help(path, 80)
        words = set(text.split())
        for param in _click_command(path).params:
            for word in (param.help or "").split():
                assert word in words, (path, word)


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version(flag):
    r = run_gaitc(flag)
    assert (r.returncode, r.stdout, r.stderr) == (0, f"gaitc {__version__}\n", "")


def test_version_is_light():
    status, mods = cli_imports("--version")
    assert status == 0 and "gaitdsl.cli" in mods
    assert not sorted(m for m in mods if m.split(".")[0] in ("matplotlib", "PIL", "scipy", "mujoco", "rich"))
    # the command modules (gaitdsl.cli.*) are light; the search they call is not imported
    assert "gaitdsl.transition" not in mods and "gaitdsl.transition.run" not in mods


def test_shell_completion():
    r = run_gaitc("--show-completion", "bash")
    assert r.returncode == 0, r.stderr
    assert "_GAITC_COMPLETE" in r.stdout and "gaitc" in r.stdout
    r = run_gaitc(env={"_GAITC_COMPLETE": "complete_bash", "COMP_WORDS": "gaitc tra", "COMP_CWORD": "1"})
    assert r.returncode == 0 and r.stdout.split() == ["transition"], (r.stdout, r.stderr)
    r = run_gaitc(env={"_GAITC_COMPLETE": "complete_bash", "COMP_WORDS": "gaitc transition --no-p",
                       "COMP_CWORD": "2"})
    assert r.returncode == 0 and r.stdout.split() == ["--no-pause"], (r.stdout, r.stderr)


def test_a_flag_takes_no_value(tmp_path):
    """The help no longer suggests `--no-pause <bool>`; a value after a flag is a usage error."""
    r = run_gaitc("transition", "@rhex/tripod.gait", "@rhex/stair.gait", "--no-pause", "true", "-o",
                  tmp_path / "t.gait")
    assert r.returncode == 2 and "true" in r.stderr
