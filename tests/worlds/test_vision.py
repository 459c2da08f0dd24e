"""W2: perception is a pure function from an image to colour blobs."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from worlds import vision
from worlds.colours import BY_NAME, PALETTE
from worlds.spec import VisionSpec


def canvas(rgb=(45, 45, 50), shape=(120, 160)) -> np.ndarray:
    img = np.empty(shape + (3,), dtype=np.uint8)
    img[:] = rgb
    return img


def hsv_colour(h: int, s: int = 220, v: int = 200) -> tuple[int, int, int]:
    px = np.array([[[h, s, v]]], dtype=np.uint8)
    return tuple(int(c) for c in cv2.cvtColor(px, cv2.COLOR_HSV2RGB)[0, 0])


@pytest.mark.parametrize("colour", [c.name for c in PALETTE])
def test_a_painted_rectangle_is_one_blob_with_its_area_and_centroid(colour):
    img = canvas()
    img[30:70, 40:100] = BY_NAME[colour].rgb  # rows 30..69, columns 40..99
    (blob,) = vision.perceive(img)
    assert blob.name == colour
    assert blob.get("size") == pytest.approx(40 * 60, rel=0.05)
    assert blob.get("x") == pytest.approx(69.5, abs=1)
    assert blob.get("y") == pytest.approx(49.5, abs=1)


def test_blobs_of_one_colour_are_one_percept_and_colours_come_in_palette_order():
    img = canvas()
    img[10:30, 10:30] = BY_NAME["blue"].rgb
    img[80:100, 120:140] = BY_NAME["blue"].rgb
    img[50:70, 60:80] = BY_NAME["red"].rgb
    blobs = vision.perceive(img)
    assert [b.name for b in blobs] == ["red", "blue"]
    blue = blobs[1]
    assert blue.get("size") == pytest.approx(800, rel=0.05)
    assert blue.get("x") == pytest.approx(74.5, abs=1) and blue.get("y") == pytest.approx(
        54.5, abs=1
    )


def test_red_wraps_around_hue_zero():
    for hue in (2, 177):
        img = canvas()
        img[20:60, 20:60] = hsv_colour(hue)
        (blob,) = vision.perceive(img)
        assert blob.name == "red", hue


def test_hues_between_classes_and_dark_or_grey_pixels_are_no_colour():
    img = canvas()
    img[0:40, 0:40] = hsv_colour(37)  # between yellow and green
    img[40:80, 0:40] = (90, 90, 90)  # grey: too dark for white, no saturation
    img[80:120, 0:40] = hsv_colour(60, s=75)  # pale green: too pale for green, too green for white
    assert vision.perceive(img) == ()


def test_specks_smaller_than_min_blob_are_not_percepts():
    img = canvas()
    img[10:13, 10:13] = BY_NAME["green"].rgb  # 9 pixels < 0.1% of 19,200
    img[50:80, 50:80] = BY_NAME["yellow"].rgb
    assert [b.name for b in vision.perceive(img)] == ["yellow"]
    assert [b.name for b in vision.perceive(img, VisionSpec(min_blob=0.1))] == []


def test_mean_shift_flattens_noise_so_a_noisy_wall_is_one_clean_blob():
    rng = np.random.default_rng(0)
    img = canvas(BY_NAME["white"].rgb)
    img[:60] = BY_NAME["green"].rgb
    noisy = np.clip(img + rng.normal(0, 12, img.shape), 0, 255).astype(np.uint8)
    blobs = {b.name: b for b in vision.perceive(noisy)}
    assert set(blobs) == {"green", "white"}
    assert blobs["green"].get("size") == pytest.approx(9600, rel=0.02)
    assert blobs["white"].get("y") == pytest.approx(89.5, abs=1)


def test_perceive_is_pure():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (120, 160, 3), dtype=np.uint8)
    img[20:80, 30:90] = BY_NAME["cyan"].rgb
    keep = img.copy()
    assert vision.perceive(img) == vision.perceive(img)
    assert np.array_equal(img, keep)


def test_percept_values_are_whole_numbers():
    img = canvas()
    img[33:71, 41:97] = BY_NAME["magenta"].rgb
    (blob,) = vision.perceive(img)
    assert all(isinstance(v, int) for _, v in blob.attrs)
