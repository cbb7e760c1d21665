"""The checked-in stubs (telehand/_telehand.pyi) match the compiled module
(mypy's stubtest), and the package ships py.typed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import telehand

PKG = Path(telehand.__file__).resolve().parent


def test_py_typed_and_stub_present():
    assert (PKG / "py.typed").is_file()
    assert (PKG / "_telehand.pyi").is_file()


def test_stubtest():
    # mypy is a test requirement (python/requirements-test.txt); no skip.
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "telehand._telehand"],
        capture_output=True,
        text=True,
        cwd=PKG.parent,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_package_type_checks():
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", "-p", "telehand"],
        capture_output=True,
        text=True,
        cwd=PKG.parent,
    )
    assert r.returncode == 0, r.stdout + r.stderr
