"""The fml benchmark runs and reports its baseline and ratio (speed itself is not asserted)."""
from __future__ import annotations

import pytest

from core.bench import fml as bench


def test_generated_story_has_ten_thousand_moves_and_the_bench_reports_a_ratio():
    result = bench.run(quick=True)
    assert result["moves_resolved"] >= 10_000
    assert result["baseline_lxml_parse_ms"] > 0
    assert result["parse_plus_resolve_over_lxml_parse"] == pytest.approx(
        result["fml_parse_plus_resolve_ms"] / result["baseline_lxml_parse_ms"])
