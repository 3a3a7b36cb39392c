"""`showface bench fix` runs (quick) and reports the FIX frame against its baselines."""
from __future__ import annotations

import json
import subprocess
import sys

from core.bench import fix


def test_bench_fix_reports_times_and_ratios():
    result = fix.run(quick=True)
    for key in ("precompute_ms", "fix_frame_ms", "bare_remap_ms", "piecewise_affine_ms"):
        assert result[key] > 0
    for key in ("fix_over_remap_median", "fix_over_remap_best", "piecewise_affine_over_fix"):
        assert result[key] > 0
    assert result["landing_error_px_mean"] < 1.0


def test_showface_bench_fix_json(project_root):
    out = subprocess.run([sys.executable, "-m", "core.cli", "bench", "fix", "--json", "--quick"],
                         cwd=project_root, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "fix_over_remap_best" in json.loads(out.stdout)
