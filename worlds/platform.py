"""The hidden platform (W6): a rectangle of floor the robot cannot see, only feel.

The goal signal is on when the robot covers any of the platform, as in the
paper ("whenever the robot partially or fully covered the view of the floor in
this area"). It is a signal for the experimenter and the agent's goal logic,
never a percept.
"""

from __future__ import annotations

from .spec import ArenaSpec, PlatformSpec, rect_inside

DEFAULT_SIZE = (6.0, 6.0)


def covers(x: float, y: float, radius: float, platform: PlatformSpec | None) -> bool:
    """Does a disc robot at (x, y) cover any of the platform (touching counts)?"""
    if platform is None:
        return False
    x0, y0, x1, y1 = platform.rect
    nx, ny = min(max(x, x0), x1), min(max(y, y0), y1)
    return (x - nx) ** 2 + (y - ny) ** 2 <= radius * radius


def moved(
    spec: ArenaSpec, platform: PlatformSpec | None, centre: tuple[float, float]
) -> PlatformSpec:
    """The platform at a new centre, keeping its size; ValueError if it leaves the box."""
    size = (
        platform.size
        if platform is not None
        else (spec.platform.size if spec.platform else DEFAULT_SIZE)
    )
    new = PlatformSpec((float(centre[0]), float(centre[1])), size)
    why = rect_inside(spec, new.rect)
    if why:
        raise ValueError(f"the platform would be outside the box: {why}")
    return new
