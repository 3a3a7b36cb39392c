"""`showface` subcommands for face. (Filled in by the face work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
