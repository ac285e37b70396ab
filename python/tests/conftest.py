"""Shared fixtures: the CLI binary (for cross-checks against the C++ side), a run root, and the
real Gymnasium when there is one.

Gymnasium is not a dependency (Debian 12 has no python3-gymnasium): its tests run when
`import gymnasium` works, or when NEUROMOD_GYMNASIUM names a checkout (the directory holding the
`gymnasium` package; several directories separated by `os.pathsep`), which is put first on
sys.path here, before neuromod is imported, so that neuromod builds on the same module. Without
it those tests are skipped, saying so.
"""

import importlib
import os
import shutil
import sys

import pytest

GYMNASIUM_PATH = os.environ.get("NEUROMOD_GYMNASIUM", "")
if GYMNASIUM_PATH:
    sys.path[:0] = [p for p in GYMNASIUM_PATH.split(os.pathsep) if p]
    # A checkout that was asked for but does not import is a broken setup, not a skip.
    importlib.import_module("gymnasium")


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("NEUROMOD_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("NEUROMOD_CLI is not set (CTest sets it to the built `neuromod` binary)")
    return path


@pytest.fixture(scope="session")
def gymnasium():
    """The real gymnasium module (with gymnasium.vector and its vector wrappers), or a skip."""
    try:
        module = importlib.import_module("gymnasium")
        importlib.import_module("gymnasium.vector")
        importlib.import_module("gymnasium.wrappers.vector")
        importlib.import_module("gymnasium.utils.env_checker")
    except ImportError:
        pytest.skip("gymnasium is not installed; set NEUROMOD_GYMNASIUM=<a Gymnasium checkout> "
                    "(see docs/python.md) to run the Gymnasium conformance tests")
    import neuromod.gym  # noqa: PLC0415

    neuromod.gym.register_all()
    return module


@pytest.fixture
def run_root(tmp_path):
    yield tmp_path
    shutil.rmtree(tmp_path, ignore_errors=True)
