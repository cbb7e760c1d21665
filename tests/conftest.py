"""Shared helpers of the end-to-end tests: where the repository and the
`teleopd` binary are (the debug build `cargo test` leaves; built if missing)."""

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def teleopd_debug() -> Path:
    exe = ROOT / "target" / "debug" / "teleopd"
    if not exe.exists():
        subprocess.run(["cargo", "build", "-p", "teleopd"], cwd=ROOT, check=True)
    return exe


@pytest.fixture(scope="session")
def teleopd() -> Path:
    """The teleopd executable."""
    return teleopd_debug()
