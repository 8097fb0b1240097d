"""docs/errors.md lists every message the code can raise (regenerate: python tools/error_catalogue.py)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_error_catalogue_is_current():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "error_catalogue.py"), "--check"])
    assert r.returncode == 0, "docs/errors.md is stale: run python tools/error_catalogue.py"


def test_catalogue_contains_a_known_message():
    # a message typed here from src/subdiv/engine/validate.py, independent of the generator
    assert "no points given" in (ROOT / "docs" / "errors.md").read_text()
