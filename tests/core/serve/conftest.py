"""Serve fixtures: the demo character, a server on a free loopback port, and a check that no
test leaves a thread running."""
from __future__ import annotations


import pytest

from core.character import load_character
from core.serve.server import ShowFaceServer


@pytest.fixture(autouse=True)
def _no_thread_left(no_thread_left):
    """Every test here fails if it leaves a thread running (tests/conftest.py)."""
    yield


@pytest.fixture(scope="session")
def demo():
    return load_character("demo")


@pytest.fixture
def server(demo):
    with ShowFaceServer(demo, port=0, size=128) as running:
        assert running.host == "127.0.0.1"
        yield running
