"""`showface` subcommands for eval. (Filled in by the eval work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
