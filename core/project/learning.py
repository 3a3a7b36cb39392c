"""Learning the project's FTFs from its tagged model photos, as one cancellable task.

Runs on a worker: it gets copies of the features (never the document) and returns the FTFs;
the studio adds them to the project with undoable commands on the GUI thread.
"""
from __future__ import annotations

from typing import Callable

from core.errors import ShowFaceError
from core.face import ftf as ftf_module
from core.face.features import FaceFeatures
from core.project.model import Project
from core.project.states import ftf_name

Pairs = list[tuple[FaceFeatures, FaceFeatures]]


def learning_jobs(project: Project, transitions: list[tuple[str, str]]) -> list[tuple[str, str, Pairs, list[str]]]:
    """(src state, dst state, feature pairs copied, model names) for each transition."""
    jobs = []
    for src, dst in transitions:
        pairs = project.pairs(src, dst)
        usable = [(a, b) for a, b in pairs if a.features.lines and b.features.lines]
        if not usable:
            raise ShowFaceError(f"no model person has marked photos in both {src!r} and {dst!r}",
                                hint="tag two photos of one person with these states and mark them")
        jobs.append((src, dst, [(a.features.copy(), b.features.copy()) for a, b in usable],
                     [project.set_of(a.id).name for a, _ in usable]))
    return jobs


def learn_jobs(jobs, *, progress: Callable[[float], None] = lambda f: None,
               cancelled: Callable[[], bool] = lambda: False) -> dict[str, object]:
    """Learn one FTF per job; returns {} if cancelled part way."""
    out: dict[str, object] = {}
    for k, (src, dst, pairs, models) in enumerate(jobs):
        if cancelled():
            return {}
        out[ftf_name(src, dst)] = ftf_module.learn(pairs, dst, from_state=src, models=models)
        progress((k + 1) / len(jobs))
    return out


def default_transitions(project: Project) -> list[tuple[str, str]]:
    """neutral -> every other state some model person has with a neutral photo too."""
    return [("neutral", s) for s in project.states()
            if s != "neutral" and project.pairs("neutral", s)]
