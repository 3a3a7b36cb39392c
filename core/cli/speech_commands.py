"""`showface` subcommands for speech. (Filled in by the speech work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
