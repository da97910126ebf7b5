"""Shared fixtures: the workspace root, the command-line binary the results are compared
with, and the shared arm models (../shared/robots beside the workspace)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
SHARED_ROBOTS = ROOT.parent / "shared" / "robots"
EXAMPLE_TASK = ROOT / "scenes" / "loading_task.toml"
LOADER6 = ROOT / "robots" / "loader6" / "loader6.urdf"
IN_CI = os.environ.get("CI") == "true"


def _missing(what: str):
    """Fails under CI=true (CI always has it), else skips with one line saying so."""
    if IN_CI:
        pytest.fail(f"CI=true but {what} is missing")
    pytest.skip(f"{what} not found")


@pytest.fixture(scope="session")
def cli():
    """Runs the `loadplan` binary (LOADPLAN_BIN, else the workspace's target/release or
    target/debug build): cli(*args) gives the CompletedProcess."""
    candidates = [os.environ.get("LOADPLAN_BIN")] + [
        str(ROOT / "target" / p / "loadplan") for p in ("release", "debug")
    ]
    binary = next((c for c in candidates if c and os.path.isfile(c)), None)
    if binary is None:
        _missing("the loadplan binary (cargo build, or set LOADPLAN_BIN)")

    def run(*args, check=True):
        done = subprocess.run(
            [binary, *map(str, args)], capture_output=True, text=True, cwd=ROOT
        )
        if check and done.returncode not in (0, 1):
            raise AssertionError(f"loadplan {' '.join(map(str, args))}: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """cli_json(*args): the JSON that `loadplan ARGS --json` prints."""
    return lambda *args: json.loads(cli(*args, "--json").stdout)


@pytest.fixture(scope="session")
def shared_urdfs():
    """Every arm of ../shared/robots, by name: its URDF path."""
    if not SHARED_ROBOTS.is_dir():
        _missing(f"{SHARED_ROBOTS}")
    urdfs = {
        d.name: d / f"{d.name}.urdf"
        for d in sorted(SHARED_ROBOTS.iterdir())
        if (d / f"{d.name}.urdf").is_file()
    }
    assert len(urdfs) >= 9, urdfs
    return urdfs
