"""The README's examples run, and its first code block holds exactly the two set-up commands."""

import doctest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_doctests():
    result = doctest.testfile(str(ROOT / "README.md"), module_relative=False,
                              optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 4 and result.failed == 0


def test_readme_starts_with_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```")[1].splitlines()[1:]
    commands = [line for line in block if line.strip()]
    assert len(commands) == 2
    assert "subdiv demo" in commands[0] and "pytest" in commands[1]
    assert all(c.startswith("python3 -m venv .venv && ") for c in commands)
