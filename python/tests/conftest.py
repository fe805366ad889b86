"""Shared fixtures: the repository's test data and the relkin binary (the
command line the package must agree with)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "fixtures"
LIBPRADA = FIXTURES / "libprada"


@pytest.fixture(scope="session")
def relkin_bin():
    """The command line: $RELKIN_BIN, else release/relkin in cargo's target
    directory ($CARGO_TARGET_DIR or target/; built if missing)."""
    env = os.environ.get("RELKIN_BIN")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target")
    if not target.is_absolute():
        target = ROOT / target
    path = target / "release" / "relkin"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "relkin"], cwd=ROOT, check=True
        )
    return path


@pytest.fixture
def cli(relkin_bin):
    """Run the command line; returns the completed process (stdout text)."""

    def run(*args, check=True):
        return subprocess.run(
            [str(relkin_bin), *map(str, args)],
            capture_output=True,
            text=True,
            check=check,
        )

    return run


@pytest.fixture
def cli_json(cli):
    def run(*args):
        return json.loads(cli(*args, "--json").stdout)

    return run
