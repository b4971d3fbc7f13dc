"""`hybridtree --help` and `hybridtree COMMAND --help` describe every command and option."""

from __future__ import annotations

import argparse
import importlib

import pytest

from executive.bench import TARGETS
from executive.cli import build_parser, main
from executive.commands import COMMAND_MODULES


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_every_command_module_registers_a_command():
    assert len(_commands()) == len(COMMAND_MODULES)
    for name in COMMAND_MODULES:
        module = importlib.import_module(name)
        assert callable(module.add_parser) and callable(module.run)


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    for command in _commands():
        assert command in out


@pytest.mark.parametrize("command", sorted(_commands()))
def test_command_help_describes_every_option(command, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([command, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    parser = _commands()[command]
    assert parser.description and len(parser.description) > 20
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{command}: option {action.dest} has no help text"
        for flag in action.option_strings:
            assert flag in out


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "usage:" in capsys.readouterr().out


def test_bench_targets_dispatch_with_clear_messages(capsys):
    assert "executive" in TARGETS
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", "executive", "--help"])
    assert exit_info.value.code == 0
    assert "--sizes" in capsys.readouterr().out
