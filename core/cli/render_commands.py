"""`showface` subcommands for render. (Filled in by the render work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
