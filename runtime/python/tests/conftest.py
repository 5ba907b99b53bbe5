"""Shared fixtures: the release `boxfish` CLI and the `equations_at` example
that the Python results are compared with.

Both must be release builds, like the extension module that `maturin develop
--release` (or `pip install`) builds: bit-for-bit comparisons hold between
builds of the same profile. They are looked up in `$BOXFISH_TARGET_DIR`, else
`$CARGO_TARGET_DIR`, else the workspace's `target/`, and built there with
cargo when missing.
"""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def target_dir() -> Path:
    for var in ("BOXFISH_TARGET_DIR", "CARGO_TARGET_DIR"):
        if os.environ.get(var):
            return Path(os.environ[var])
    return ROOT / "target"


@pytest.fixture(scope="session")
def binaries():
    release = target_dir() / "release"
    cli = release / "boxfish"
    example = release / "examples" / "equations_at"
    if not (cli.is_file() and example.is_file()):
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "-p", "boxfish",
             "--bin", "boxfish", "--example", "equations_at"],
            cwd=ROOT, check=True,
        )
    return {"cli": cli, "equations_at": example}


@pytest.fixture(scope="session")
def cli(binaries):
    """Run the CLI: `cli(*args, cwd=...)` -> CompletedProcess (text)."""

    def run(*args, cwd=None):
        return subprocess.run(
            [str(binaries["cli"]), *map(str, args)],
            cwd=cwd, capture_output=True, text=True, timeout=600,
        )

    return run


@pytest.fixture(scope="session")
def equations_at(binaries):
    return binaries["equations_at"]
