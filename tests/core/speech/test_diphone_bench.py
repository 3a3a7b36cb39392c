"""The speech benchmark measures both voices in one run."""
from core.bench import speech


def test_bench_speech_reports_both_voices():
    result = speech.run(quick=True)
    assert result["espeak_x_realtime"] > 0 and result["diphone_x_realtime"] > 0
    assert abs(result["diphone_vs_espeak"] - result["diphone_x_realtime"] / result["espeak_x_realtime"]) < 1e-9
