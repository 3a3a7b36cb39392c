"""The big one: a voice built from real GRID s1 recordings sounds more like that speaker than
eSpeak does, on sentences it was not built from (cepstral distance, MFCC + DTW)."""
from __future__ import annotations

from core.speech.diphone.evaluate import DEFAULT_HELD_OUT, speaker_similarity

TRAIN = ["bgah1s", "bgaa9a", "bris4p", "bbbs5s", "bwwu3a", "bbwg3a", "bbaf2n", "bbbm1s", "bgan4n", "bbie8n"]


def test_grid_voice_is_closer_to_the_speaker_than_espeak(grid):
    result = speaker_similarity(grid, DEFAULT_HELD_OUT, train=TRAIN)
    print({k: result[k] for k in ("mean", "diphone_ratio", "splice_ratio", "bank")})
    for row in result["clips"]:            # every held-out sentence, not just on average
        assert row["diphone"] < row["espeak"], row
        assert row["splice_words_from_espeak"] == 0   # the baseline had all its words
    assert result["diphone_ratio"] < 0.9
    # a good diphone voice comes close to splicing the speaker's own words
    assert result["diphone_ratio"] < result["splice_ratio"] + 0.1
