"""Where the project's own files are: bundled assets and the shared test data."""
from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[1]
ASSETS = PROJECT_ROOT / "assets"


def shared_data() -> Path:
    """The read-only real data (IMM photos, GRID video) beside the project: ../shared/data.

    SHOWFACE_SHARED_DATA overrides it. The data is never copied into the project.
    """
    env = os.environ.get("SHOWFACE_SHARED_DATA")
    return Path(env) if env else PROJECT_ROOT.parent / "shared" / "data"
