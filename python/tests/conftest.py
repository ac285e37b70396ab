"""Shared fixtures: the CLI binary (for cross-checks against the C++ side) and a run root."""

import os
import shutil

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("NEUROMOD_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("NEUROMOD_CLI is not set (CTest sets it to the built `neuromod` binary)")
    return path


@pytest.fixture
def run_root(tmp_path):
    yield tmp_path
    shutil.rmtree(tmp_path, ignore_errors=True)
