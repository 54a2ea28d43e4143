"""Shared fixtures: the repository's examples and the ``lpvev`` binary
(``LPVEV_BIN``, default ``target/release/lpvev``) that the package must
agree with."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli():
    exe = Path(os.environ.get("LPVEV_BIN", ROOT / "target" / "release" / "lpvev"))
    if not exe.exists():
        pytest.fail(f"the lpvev binary {exe} is missing: cargo build --release -p lpvev, or set LPVEV_BIN")

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"lpvev {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
        return p

    return run
