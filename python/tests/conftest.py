"""Shared fixtures: the CLI the module is compared with, and small settings that keep each test
to about a second."""
import os
import shutil
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    """Runs the logpsm CLI (LOGPSM_CLI, set by ctest; else `logpsm` on PATH)."""
    path = os.environ.get("LOGPSM_CLI") or shutil.which("logpsm")
    if not path:
        pytest.skip("no logpsm CLI to compare with (set LOGPSM_CLI)")

    def run(*args, check=True):
        result = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"logpsm {' '.join(map(str, args))}: {result.stderr}")
        return result

    return run


# A town sweep small enough for a test: 4 lights x 2 algorithms x 2 budgets at 64x64 pixels.
SMALL_SWEEP = {
    "run.algorithms": "p,logp",
    "lights.count": 4,
    "lights.seed": 3,
    "view.image": "64x64",
}
SMALL_TEXELS = [4096, 16384]
