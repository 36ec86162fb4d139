import os
import sys

import pytest

# CTest sets PYTHONPATH to <build>/python and names the binaries; by hand: PYTHONPATH=build/python pytest python/tests
SOURCE = os.environ.get("VILD_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


@pytest.fixture
def source_dir():
    return SOURCE


def _binary(variable, default):
    path = os.environ.get(variable, default)
    if not os.path.exists(path):
        pytest.fail(f"{path} is missing (set {variable})")
    return path


@pytest.fixture
def vild_bin():
    return _binary("VILD_BIN", os.path.join(SOURCE, "build", "tools", "vild"))


@pytest.fixture
def env_trace():
    return _binary("VILD_ENV_TRACE", os.path.join(SOURCE, "build", "python", "vild_env_trace"))
