"""The colours of the arena: how the renderer paints them and how vision names them.

One table for both sides keeps them honest: the renderer paints a wall in its
palette colour (shaded by distance and angle), and vision classifies pixels by
hue ranges in OpenCV's HSV space (hue 0-179, red wrapping around 0), never by
looking the colour up. Order matters: scenes list blobs in this order.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Colour:
    """A colour class: its painted RGB and the HSV region vision reads as it."""

    name: str
    rgb: tuple[int, int, int]
    hues: tuple[tuple[int, int], ...]  # half-open OpenCV hue ranges; () for the achromatic class


#: hue classes need this much saturation and value; the achromatic class (white)
#: needs little saturation and much value. Everything else (the dark background
#: above the walls, mixed pixels at edges) is no colour at all.
MIN_SATURATION = 100
MIN_VALUE = 50
WHITE_MAX_SATURATION = 50
WHITE_MIN_VALUE = 110

PALETTE: tuple[Colour, ...] = (
    Colour("red", (205, 35, 35), ((0, 10), (165, 180))),
    Colour("yellow", (220, 200, 30), ((20, 35),)),
    Colour("green", (40, 160, 60), ((40, 80),)),
    Colour("cyan", (30, 180, 190), ((80, 100),)),
    Colour("blue", (40, 70, 200), ((100, 135),)),
    Colour("magenta", (180, 40, 170), ((140, 165),)),
    Colour("white", (235, 235, 235), ()),
)

COLOUR_NAMES: tuple[str, ...] = tuple(c.name for c in PALETTE)
BY_NAME: dict[str, Colour] = {c.name: c for c in PALETTE}

#: what the camera sees above the walls: dark, unsaturated, no colour class
BACKGROUND_RGB = (45, 45, 50)

#: what people see in the overhead view for the hidden platform (not a colour class)
PLATFORM_RGB = (150, 150, 150)
