"""What every generator shares: the character scaled to the output size, and a frame cache.

Frames are a pure function of the face state, and a story holds many equal states (silence,
a held expression, the same viseme over several frames), so rendered frames are kept in a small
LRU cache keyed by the state rounded to what the eye can see.
"""
from __future__ import annotations

import threading
from collections import OrderedDict

import cv2
import numpy as np

from core.face.features import FaceFeatures
from core.fml.state import FaceState


def output_size(width: int, height: int, size: int) -> tuple[int, int]:
    """(w, h) with the longer side `size`, both even (H.264 4:2:0 needs even sizes)."""
    scale = size / max(width, height)
    return (max(2, int(round(width * scale / 2)) * 2), max(2, int(round(height * scale / 2)) * 2))


# what the eye cannot tell apart: 4% of a viseme or expression, a quarter degree of head turn
STEPS = {"visemes": 0.04, "expressions": 0.04, "head": 0.25, "faps": 16.0}


def to_i420(rgb: np.ndarray) -> np.ndarray:
    """RGB (h, w, 3) -> I420 as OpenCV lays it out: (3h/2, w), Y then U then V planes."""
    return cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2YUV_I420)


def i420_planes(yuv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Views of the Y (h, w), U and V (h/2, w/2) planes of an OpenCV I420 buffer (3h/2, w)."""
    h, w = yuv.shape[0] * 2 // 3, yuv.shape[1]
    flat = yuv.reshape(-1)
    q = (h // 2) * (w // 2)
    return (flat[:h * w].reshape(h, w), flat[h * w:h * w + q].reshape(h // 2, w // 2),
            flat[h * w + q:h * w + 2 * q].reshape(h // 2, w // 2))


def state_key(state: FaceState) -> tuple:
    def q(d, step):
        return tuple(sorted((k, round(v / step)) for k, v in d.items() if round(v / step)))
    return tuple(q(getattr(state, name), step) for name, step in STEPS.items())


def snapped(state: FaceState) -> FaceState:
    """The state on the key's grid: every state with one key renders to the very same frame,
    whichever of them was rendered first (frames stay a pure function of time)."""
    def q(d, step):
        return {k: round(v / step) * step for k, v in d.items() if round(v / step)}
    return FaceState(state.t_ms, *(q(getattr(state, n), s) for n, s in STEPS.items()),
                     talks=state.talks, waiting=state.waiting)


class FrameCache:
    """A thread-safe LRU of frames, bounded by count and by bytes (a 1024 px story must not
    hold gigabytes of frames)."""

    def __init__(self, max_items: int, max_bytes: int):
        self.max_items, self.max_bytes = max_items, max_bytes
        self._items: OrderedDict = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, key):
        with self._lock:
            frame = self._items.get(key)
            if frame is not None:
                self._items.move_to_end(key)
            return frame

    def put(self, key, frame: np.ndarray) -> None:
        frame.setflags(write=False)
        with self._lock:
            old = self._items.pop(key, None)
            self._bytes += frame.nbytes - (old.nbytes if old is not None else 0)
            self._items[key] = frame
            while len(self._items) > 1 and (len(self._items) > self.max_items
                                            or self._bytes > self.max_bytes):
                self._bytes -= self._items.popitem(last=False)[1].nbytes

    def __len__(self) -> int:
        return len(self._items)


class BaseGenerator:
    """Scales the character to the output size once; subclasses implement `_render(state)`
    (RGB) and may implement `_render_yuv(state)` (I420 without the RGB frame, for H.264)."""

    name = "base"
    cache_size = 256
    cache_bytes = 96 << 20   # per cache (RGB, I420): most repeats are within a few dozen frames

    def __init__(self, character, size: int):
        self.character = character
        w, h = output_size(*character.size, size)
        self.width, self.height = w, h
        sx, sy = w / character.size[0], h / character.size[1]
        self.image = cv2.resize(character.image, (w, h), interpolation=cv2.INTER_AREA)
        self.features = character.features.transformed(lambda p: p * np.array([sx, sy]))
        self.features.size = (w, h)
        self.in_mouth = character.in_mouth_image
        self._cache = FrameCache(self.cache_size, self.cache_bytes)
        self._yuv = FrameCache(self.cache_size, self.cache_bytes)
        self._targets: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self._drawing: dict = {}   # (cache, key) -> Event set when that frame is drawn
        # hits: frames (RGB or I420) given from a cache; misses: frames drawn (a warp each)
        self.hits = self.misses = 0

    def _count(self, hit: bool) -> None:
        with self._lock:
            if hit:
                self.hits += 1
            else:
                self.misses += 1

    def _drawn(self, frame: np.ndarray) -> np.ndarray:
        self._count(False)
        return frame

    def _once(self, cache: FrameCache, key, make) -> np.ndarray:
        """The cached frame for `key`, else `make()`, made by one thread only: a worker that
        wants a frame another worker is drawing waits for it instead of drawing it again."""
        slot = (id(cache), key)
        while True:
            frame = cache.get(key)
            if frame is not None:
                self._count(True)
                return frame
            with self._lock:
                busy = self._drawing.get(slot)
                if busy is None:
                    self._drawing[slot] = done = threading.Event()
            if busy is not None:
                busy.wait()  # drawn by now (or it failed: then this thread tries)
                continue
            try:
                frame = make()
                cache.put(key, frame)
                return frame
            finally:
                with self._lock:
                    del self._drawing[slot]
                done.set()

    def render(self, state: FaceState) -> np.ndarray:
        """The frame (h, w, 3) uint8 RGB; callers must not modify it (it may be cached)."""
        return self._once(self._cache, state_key(state),
                          lambda: self._drawn(self._render(snapped(state))))

    def render_yuv(self, state: FaceState) -> np.ndarray:
        """The frame as I420 (BT.601, what H.264 takes): equal to converting `render(state)`,
        made once per distinct frame, from the RGB frame when that is cached already."""
        key = state_key(state)

        def make():
            rgb = self._cache.get(key)
            if rgb is not None:
                self._count(True)
                return to_i420(rgb)
            return self._drawn(self._render_yuv(snapped(state)))
        return self._once(self._yuv, key, make)

    def _render_yuv(self, state: FaceState) -> np.ndarray:
        return to_i420(self._render(state))

    def target_features(self, state: FaceState) -> FaceFeatures:
        """The frame's features in output pixels (cached like the frames; do not modify)."""
        key = state_key(state)
        with self._lock:
            feats = self._targets.get(key)
            if feats is not None:
                self._targets.move_to_end(key)
                return feats
        feats = self._target(snapped(state))
        with self._lock:
            self._targets[key] = feats
            if len(self._targets) > 4 * self.cache_size:
                self._targets.popitem(last=False)
        return feats

    def _target(self, state: FaceState) -> FaceFeatures:  # pragma: no cover - abstract
        raise NotImplementedError

    def _render(self, state: FaceState) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError
