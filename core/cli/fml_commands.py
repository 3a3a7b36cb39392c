"""`showface` subcommands for fml. (Filled in by the fml work; empty until then.)"""
from __future__ import annotations


def register(sub) -> None:
    pass
