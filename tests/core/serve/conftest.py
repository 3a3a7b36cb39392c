"""Serve fixtures: the demo character, a server on a free loopback port, and a check that no
test leaves a thread running."""
from __future__ import annotations

import threading

import pytest

from core.character import load_character
from core.serve.server import ShowFaceServer


@pytest.fixture(autouse=True)
def no_thread_left(request):
    before = set(threading.enumerate())
    yield
    left = [t for t in threading.enumerate() if t not in before and t.is_alive()]
    for t in left:
        t.join(timeout=5)
    left = [t.name for t in left if t.is_alive()]
    assert not left, f"{request.node.name} left threads running: {left}"


@pytest.fixture(scope="session")
def demo():
    return load_character("demo")


@pytest.fixture
def server(demo):
    with ShowFaceServer(demo, port=0, size=128) as running:
        assert running.host == "127.0.0.1"
        yield running
