# The module under test is the build's (PYTHONPATH set by CTest); the CLI beside it is STAIRCASE_CLI.
import os

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("STAIRCASE_CLI")
    if not path:
        pytest.skip("STAIRCASE_CLI is not set (run through ctest)")
    return path
