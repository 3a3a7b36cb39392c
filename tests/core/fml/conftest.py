"""Helpers for the FML tests: the bundled example stories and a way to catch parse problems."""
from __future__ import annotations

import pytest

import core.fml as fml
from core.errors import ValidationError
from core.paths import ASSETS

STORIES = ASSETS / "stories"


@pytest.fixture
def story():
    """Load a bundled story by its file name."""
    return lambda name: fml.load(STORIES / name)


def problems_of(text: str, source: str = "t.fml"):
    """The formatted problems of an invalid document (fails the test if it parses)."""
    with pytest.raises(ValidationError) as info:
        fml.parse(text, source=source)
    return [p.format() for p in info.value.problems]
