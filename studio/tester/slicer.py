"""The FTF tester's live transform: an immutable request (base photo, its features, FTFs with
amounts) built on the GUI thread, through the newest-only worker (studio.newest_worker)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PySide6.QtCore import QObject

from core.face import ftf as ftf_module
from core.face.features import FaceFeatures
from core.face.warp import FixWarper
from studio.newest_worker import NewestOnlyWorker


@dataclass(frozen=True)
class TransformRequest:
    id: int
    base_key: tuple            # identifies the base photo and the version of its features
    image: np.ndarray
    features: FaceFeatures
    terms: tuple               # ((ftf, amount), ...)


@dataclass(frozen=True)
class TransformResult:
    id: int
    image: np.ndarray
    features: FaceFeatures


def transform(request: TransformRequest, warpers: dict) -> TransformResult:
    """Apply the FTFs to the base features (eq. 4.10-4.12) and warp the base photo to them."""
    warper = warpers.get(request.base_key)
    if warper is None:
        warpers.clear()  # one base at a time: its precomputed weights are large
        warper = warpers[request.base_key] = FixWarper(request.image, request.features)
    heads = [(f, a) for f, a in request.terms if f.state.startswith("head:") and a != 0]
    mix = [(f, a) for f, a in request.terms if not f.state.startswith("head:")]
    target = ftf_module.apply_mix(request.features, mix, heads[0] if heads else None)
    return TransformResult(request.id, warper.warp(target), target)


class FtfSlicer(NewestOnlyWorker):
    """ready(TransformResult) for the newest slider positions only."""

    def __init__(self, parent: QObject | None = None):
        super().__init__("showface-ftf", parent)
        self._warpers: dict = {}  # touched only on the worker

    def request(self, base_key: tuple, image: np.ndarray, features: FaceFeatures, terms) -> int:
        req = TransformRequest(self._new_id(), base_key, image, features.copy(), tuple(terms))
        return self._submit(req.id, transform, req, self._warpers)
