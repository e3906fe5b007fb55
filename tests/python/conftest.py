import os
import subprocess
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("PILQR_CLI", str(ROOT / "build" / "pilqr"))
    if not os.path.exists(path):
        pytest.fail(f"pilqr executable not found at {path}; build first (scripts/build.sh)")
    return path


def run(cli, *args):
    return subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
