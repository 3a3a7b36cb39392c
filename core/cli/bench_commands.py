"""`showface` subcommands for bench. (Filled in by the bench work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
