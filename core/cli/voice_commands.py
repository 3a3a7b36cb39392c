"""`showface` subcommands for voice: building personalized diphone voices. Empty until filled in."""
from __future__ import annotations


def register(sub) -> None:
    pass
