"""Shared fixtures. Real data comes from ../shared/data (never copied into the project)."""
from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from core.paths import ASSETS, PROJECT_ROOT, shared_data  # noqa: E402


@pytest.fixture(scope="session")
def shared() -> Path:
    """../shared/data; tests that need it skip, naming the folder, where it is absent."""
    path = shared_data()
    if not path.is_dir():
        pytest.skip(f"real test data not found: {path} (../shared/data beside the project)")
    return path


@pytest.fixture(scope="session")
def imm(shared: Path) -> Path:
    path = shared / "imm_face_db"
    if not path.is_dir():
        pytest.skip(f"IMM face database not found in {path}")
    return path


@pytest.fixture(scope="session")
def grid(shared: Path) -> Path:
    path = shared / "grid_s1"
    if not path.is_dir():
        pytest.skip(f"GRID corpus not found in {path}")
    return path


@pytest.fixture(scope="session")
def assets() -> Path:
    return ASSETS


@pytest.fixture(scope="session")
def project_root() -> Path:
    return PROJECT_ROOT


@pytest.fixture
def no_thread_left(request):
    """Fails the test if it leaves a thread running (napari's check; autouse in the folders
    whose code starts threads: tests/studio, tests/core/serve)."""
    before = set(threading.enumerate())
    yield
    left = [t for t in threading.enumerate() if t not in before and t.is_alive()]
    for t in left:
        t.join(timeout=5)
    left = [t.name for t in left if t.is_alive()]
    assert not left, f"{request.node.name} left threads running: {left}"
