"""What an arena is made of: frozen settings, read from an arena script or built in code.

Units are inches, degrees and simulated seconds. The pose frame: origin at the
south-west corner of the box, x grows east, y grows north, heading 0 faces east
(+x) and grows counter-clockwise (90 faces north). The defaults are the paper's
box (§3): 48 x 48 inches, red, green, blue and yellow walls, a white floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sbl_lang.terms import Event

Pose = tuple[float, float, float]  # x, y (inches), heading (degrees, counter-clockwise from east)

#: the motion primitives an arena robot knows; scripts make a subset available
MOTIONS = ("forward", "backward", "left", "right", "large_left", "large_right")
DEFAULT_ACTIONS = ("forward", "backward", "left", "right")

#: the four sides of the box, in the order walls are listed by default
SIDES = ("north", "east", "south", "west")
DEFAULT_SIDE_COLOURS = {"north": "red", "east": "green", "south": "blue", "west": "yellow"}
DEFAULT_SIDE_REFLECTANCE = {"north": 1.0, "east": 0.9, "south": 0.8, "west": 0.7}

#: how thick the box walls are in the physics (outside the box; only their inner faces matter)
BOX_WALL_THICKNESS = 4.0


@dataclass(frozen=True)
class Wall:
    """A wall: an axis-aligned rectangle ``(x0, y0, x1, y1)`` with a colour and an IR reflectance.

    The four box walls lie outside the box with their inner faces on its edges;
    other walls (pillars, partitions) stand inside it.
    """

    name: str
    colour: str
    reflectance: float
    rect: tuple[float, float, float, float]
    side: str | None = None


@dataclass(frozen=True)
class RobotSpec:
    """The robot: a disc driven by two motors for a fixed duration per action.

    ``forward``/``backward`` are inches and ``turn``/``large_turn`` degrees per
    action when there is no noise. ``noise`` is the relative standard deviation
    of an action's magnitude; ``slip`` the relative standard deviation of its
    unwanted parts (a heading drift, as a fraction of ``turn``, and a sideways
    skid, as a fraction of ``forward``). ``traction`` is the largest friction
    acceleration the floor gives the wheels (inches/s²).
    """

    start: Pose = (10.0, 10.0, 90.0)
    radius: float = 2.5
    forward: float = 6.0
    backward: float = 4.0
    turn: float = 30.0
    large_turn: float = 60.0
    duration: float = 5.0
    noise: float = 0.05
    slip: float = 0.05
    traction: float = 200.0


@dataclass(frozen=True)
class CameraSpec:
    """The onboard camera: a pinhole looking along the heading, tilted down.

    The tilt is given by ``floor_edge``: the distance from a wall the camera
    faces at which the floor leaves the bottom of the image (the paper's 6"),
    or directly by ``pitch`` (degrees down). ``noise`` is the standard deviation
    of Gaussian pixel noise (0-255 scale). ``mount`` is how far ahead of the
    robot's centre the camera (and the IR sensor beside it) sits.
    """

    resolution: tuple[int, int] = (160, 120)
    fov: float = 60.0
    height: float = 3.0
    floor_edge: float | None = 6.0
    pitch_deg: float | None = None
    noise: float = 3.0
    mount: float = 0.0
    enabled: bool = True

    @property
    def width(self) -> int:
        return self.resolution[0]

    @property
    def rows(self) -> int:
        return self.resolution[1]

    @property
    def focal(self) -> float:
        """Focal length in pixels, from the horizontal field of view."""
        return (self.width / 2) / math.tan(math.radians(self.fov) / 2)

    @property
    def pitch(self) -> float:
        """Downward tilt of the optical axis, in radians."""
        if self.pitch_deg is not None:
            return math.radians(self.pitch_deg)
        assert self.floor_edge is not None
        lowest = self.rows / 2 - 0.5  # the centre of the bottom row, below the image centre
        return math.atan(self.height / self.floor_edge - lowest / self.focal)


@dataclass(frozen=True)
class VisionSpec:
    """Mean-shift settings (``cv2.pyrMeanShiftFiltering`` sp, sr, maxLevel) and the smallest blob.

    ``levels`` is the number of pyramid levels mean shift works through
    (OpenCV's ``maxLevel``). ``min_blob`` is a fraction of the image: smaller
    colour regions are noise.
    """

    spatial_radius: float = 10.0
    colour_radius: float = 20.0
    levels: int = 2
    min_blob: float = 0.001


@dataclass(frozen=True)
class SensorSpec:
    """A scalar sensor: ``ir`` (range along the camera axis), ``constant`` or ``random``.

    IR: the reading is ``base`` beyond ``max_range`` inches and grows as
    ``base + gain * reflectance * (1/(d+1) - 1/(max_range+1))`` closer in, plus
    Gaussian noise of ``noise``; readings are whole numbers. Constant: always
    ``value``. Random: uniform in ``[low, high]`` (whole numbers when both
    bounds are whole).
    """

    name: str
    kind: str
    value: float = 0.0
    low: float = 0.0
    high: float = 100.0
    max_range: float = 10.0
    noise: float = 2.0
    base: float = 150.0
    gain: float = 1000.0
    enabled: bool = True


@dataclass(frozen=True)
class PlatformSpec:
    """The hidden platform: a rectangle of floor, by its centre and size."""

    centre: tuple[float, float]
    size: tuple[float, float] = (6.0, 6.0)

    @property
    def rect(self) -> tuple[float, float, float, float]:
        (cx, cy), (w, h) = self.centre, self.size
        return (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)


def box_walls(
    width: float,
    depth: float,
    colours: dict[str, str] | None = None,
    reflectance: dict[str, float] | None = None,
) -> tuple[Wall, ...]:
    """The four walls of a ``width`` x ``depth`` box, outside it, inner faces on its edges."""
    t = BOX_WALL_THICKNESS
    rects = {
        "north": (-t, depth, width + t, depth + t),
        "east": (width, -t, width + t, depth + t),
        "south": (-t, -t, width + t, 0.0),
        "west": (-t, -t, 0.0, depth + t),
    }
    colours = {**DEFAULT_SIDE_COLOURS, **(colours or {})}
    reflectance = {**DEFAULT_SIDE_REFLECTANCE, **(reflectance or {})}
    return tuple(Wall(s, colours[s], reflectance[s], rects[s], s) for s in SIDES)


def _default_walls() -> tuple[Wall, ...]:
    return box_walls(48.0, 48.0)


def _default_sensors() -> tuple[SensorSpec, ...]:
    return (SensorSpec("range", "ir"),)


@dataclass(frozen=True)
class ArenaSpec:
    """Everything about an arena world. ``ArenaSpec()`` is the paper's box, no platform."""

    name: str = "arena"
    title: str = ""
    size: tuple[float, float] = (48.0, 48.0)
    floor: str = "white"
    wall_height: float = 12.0
    rate: int = 30
    substeps: int = 2
    walls: tuple[Wall, ...] = field(default_factory=_default_walls)
    robot: RobotSpec = field(default_factory=RobotSpec)
    camera: CameraSpec = field(default_factory=CameraSpec)
    vision: VisionSpec = field(default_factory=VisionSpec)
    sensors: tuple[SensorSpec, ...] = field(default_factory=_default_sensors)
    platform: PlatformSpec | None = None
    actions: tuple[str, ...] = DEFAULT_ACTIONS
    events: tuple[Event, ...] = ()

    @property
    def dt(self) -> float:
        """The control period: motors are commanded once per ``dt``, physics steps ``substeps`` times."""
        return 1.0 / self.rate


def disc_inside(spec: ArenaSpec, x: float, y: float, radius: float) -> str | None:
    """Why a disc at (x, y) does not fit in the arena (outside the box, in a wall), or None."""
    w, d = spec.size
    if not (radius <= x <= w - radius and radius <= y <= d - radius):
        return (
            f"({x:g}, {y:g}) is not inside the box: the robot's centre must stay "
            f"{radius:g} inches (its radius) from the walls, within x {radius:g}..{w - radius:g} "
            f"and y {radius:g}..{d - radius:g}"
        )
    for wall in spec.walls:
        if wall.side is None and _disc_hits_rect(x, y, radius, wall.rect):
            return f"({x:g}, {y:g}) puts the robot inside wall '{wall.name}'"
    return None


def rect_inside(spec: ArenaSpec, rect: tuple[float, float, float, float]) -> str | None:
    """Why a rectangle is not inside the box, or None."""
    w, d = spec.size
    x0, y0, x1, y1 = rect
    if x0 < 0 or y0 < 0 or x1 > w or y1 > d:
        return (
            f"the rectangle from ({x0:g}, {y0:g}) to ({x1:g}, {y1:g}) is not inside the "
            f"{w:g} x {d:g} box"
        )
    return None


def _disc_hits_rect(x: float, y: float, r: float, rect: tuple[float, float, float, float]) -> bool:
    x0, y0, x1, y1 = rect
    nx, ny = min(max(x, x0), x1), min(max(y, y0), y1)
    return (x - nx) ** 2 + (y - ny) ** 2 < r * r
