"""The committed lock is the one `make lock` made from today's pyproject.toml (its sha256 is in the
lock's header), so `make install` installs what pyproject asks for."""

import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_lock_was_resolved_from_this_pyproject():
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    header = [line for line in (ROOT / "requirements.lock").read_text().splitlines()[:6] if line.startswith("#")]
    assert f"# Resolved from pyproject.toml sha256 {digest}" in header, "pyproject.toml changed: run 'make lock'"
