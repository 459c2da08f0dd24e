"""Perception: an image in, colour blobs out. A pure function; it knows nothing of the arena.

Mean-shift segmentation (``cv2.pyrMeanShiftFiltering``, the paper's [43])
flattens noise and shading into regions; each pixel is then classified by its
HSV colour (:mod:`worlds.colours`; red wraps around hue 0) and every colour
gives at most one blob, as the paper assumes one object per colour: all the
pixels of that colour, if they cover at least ``min_blob`` of the image.

A blob is the percept ``colour(size=AREA, x=X, y=Y)``: its area in pixels and
its centroid in pixel coordinates (origin at the top-left pixel, x to the
right, y down), all three rounded to whole numbers.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from sbl_lang.terms import Percept

from .colours import (
    MIN_SATURATION,
    MIN_VALUE,
    PALETTE,
    WHITE_MAX_SATURATION,
    WHITE_MIN_VALUE,
)
from .spec import VisionSpec

NONE = len(PALETTE)  # the class of pixels that are no colour


def _hue_table() -> np.ndarray:
    table = np.full(256, NONE, dtype=np.uint8)
    for i, colour in enumerate(PALETTE):
        for lo, hi in colour.hues:
            table[lo:hi] = i
    return table


_HUE_CLASS = _hue_table()
_WHITE = next(i for i, c in enumerate(PALETTE) if not c.hues)


DEFAULT = VisionSpec()


def segment(image: np.ndarray, spec: VisionSpec = DEFAULT) -> np.ndarray:
    """Mean-shift filter an RGB image (the result is RGB too)."""
    return cv2.pyrMeanShiftFiltering(
        image, spec.spatial_radius, spec.colour_radius, maxLevel=spec.levels
    )


def classify(image: np.ndarray) -> np.ndarray:
    """The colour class of each pixel of an RGB image: an index into PALETTE, or NONE."""
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    h, s, v = hsv[:, :, 0], hsv[:, :, 1], hsv[:, :, 2]
    classes = _HUE_CLASS[h]
    chromatic = (s >= MIN_SATURATION) & (v >= MIN_VALUE)
    white = (s <= WHITE_MAX_SATURATION) & (v >= WHITE_MIN_VALUE)
    return np.where(chromatic, classes, np.where(white, _WHITE, NONE)).astype(np.uint8)


@lru_cache(maxsize=8)
def _coordinates(rows: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel's column and row, flattened, for the centroid sums."""
    cols = np.tile(np.arange(width, dtype=np.float64), rows)
    rws = np.repeat(np.arange(rows, dtype=np.float64), width)
    cols.flags.writeable = False
    rws.flags.writeable = False
    return cols, rws


def blobs(classes: np.ndarray, min_blob: float = VisionSpec.min_blob) -> tuple[Percept, ...]:
    """One blob per colour class present in at least ``min_blob`` of the image."""
    rows, width = classes.shape
    flat = classes.ravel().astype(np.intp)
    k = len(PALETTE) + 1
    count = np.bincount(flat, minlength=k)
    cols, rws = _coordinates(rows, width)
    sx = np.bincount(flat, weights=cols, minlength=k)
    sy = np.bincount(flat, weights=rws, minlength=k)
    least = max(1, int(np.ceil(min_blob * rows * width)))
    out = []
    for i, colour in enumerate(PALETTE):
        n = int(count[i])
        if n >= least:
            out.append(
                Percept(
                    colour.name,
                    (("size", n), ("x", round(sx[i] / n)), ("y", round(sy[i] / n))),
                )
            )
    return tuple(out)


def perceive(image: np.ndarray, spec: VisionSpec = DEFAULT) -> tuple[Percept, ...]:
    """The colour blobs of an RGB image: segment, classify, one blob per colour."""
    return blobs(classify(segment(image, spec)), spec.min_blob)
