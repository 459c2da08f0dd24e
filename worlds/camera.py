"""The onboard camera: a first-person colour image by vectorised ray casting (numpy).

A pinhole camera at ``height`` inches above the floor, looking along the
robot's heading, tilted down by ``pitch``. The tilt is made by shifting the
image centre rather than rotating the image plane (a shift lens), so vertical
edges stay vertical and each image column is one horizontal ray: per column,
the nearest wall face is found by intersecting that ray with every wall edge;
per pixel, the ray's height where it reaches that wall says whether the pixel
shows the floor (the ray met the floor first), the wall, or the dark background
above the wall. Walls and floor are shaded by distance and walls by the angle
they are seen at; Gaussian pixel noise comes from the world's generator.

The image is RGB, ``uint8``, ``rows x width x 3``; row 0 is the top.
"""

from __future__ import annotations

import math

import numpy as np

from .colours import BACKGROUND_RGB, BY_NAME
from .spec import ArenaSpec

#: brightness falls by this fraction over this many inches (a dim room, not a fog)
DISTANCE_DIMMING = 0.15
DIMMING_RANGE = 72.0
#: a wall seen edge-on is this much darker than one seen square on
GRAZING_DIMMING = 0.1

BACKGROUND, FLOOR = 0, 1  # labels; walls are 2 + their index


class Camera:
    """Renders what the robot's camera sees from a pose. Geometry is fixed at construction."""

    def __init__(self, spec: ArenaSpec):
        cam = spec.camera
        self.spec = spec
        self.width, self.rows = cam.width, cam.rows
        self.height = cam.height
        self.mount = cam.mount
        self.noise = cam.noise
        self.wall_height = spec.wall_height
        f = cam.focal
        u = np.arange(self.width) + 0.5 - self.width / 2  # right of centre, pixels
        v = np.arange(self.rows) + 0.5 - self.rows / 2  # below centre, pixels
        #: azimuth of each column relative to the heading (left is counter-clockwise, +)
        self.column_angle = -np.arctan2(u, f)
        # downward slope of each pixel's ray per inch travelled horizontally along its column
        self.slope = (v[:, None] + f * math.tan(cam.pitch)) / np.sqrt(f * f + u * u)[None, :]

        # wall edges: every side of every wall rectangle, with its wall's label and normal
        p, q, labels, normals = [], [], [], []
        for i, wall in enumerate(spec.walls):
            x0, y0, x1, y1 = wall.rect
            corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
            for k in range(4):
                a, b = corners[k], corners[(k + 1) % 4]
                p.append(a)
                q.append(b)
                labels.append(2 + i)
                ex, ey = b[0] - a[0], b[1] - a[1]
                n = math.hypot(ex, ey)
                normals.append((ey / n, -ex / n))
        self.edge_p = np.array(p, dtype=np.float64)
        self.edge_e = np.array(q, dtype=np.float64) - self.edge_p
        self.edge_label = np.array(labels, dtype=np.int64)
        self.edge_normal = np.array(normals, dtype=np.float64)

        colours = [BACKGROUND_RGB, BY_NAME[spec.floor].rgb]
        colours += [BY_NAME[w.colour].rgb for w in spec.walls]
        self.palette = np.array(colours, dtype=np.float32)
        # the floor a pixel would show is fixed by the camera: precompute it with its shading
        with np.errstate(divide="ignore"):
            floor_dist = np.where(self.slope > 0, self.height / self.slope, np.inf)
        floor_light = 1.0 - DISTANCE_DIMMING * np.minimum(floor_dist / DIMMING_RANGE, 1.0)
        self.floor_image = (
            self.palette[FLOOR][None, None, :] * floor_light[:, :, None] + 0.5
        ).astype(np.int16)
        background = np.round(self.palette[BACKGROUND]).astype(np.int16)
        n = self.rows * self.width
        self._table = np.concatenate(
            [self.floor_image.reshape(n, 3), np.zeros((self.width, 3), np.int16), background[None]]
        )
        self._wall_rows = slice(n, n + self.width)
        self._floor_index = np.arange(n).reshape(self.rows, self.width)
        self._wall_index = np.broadcast_to(n + np.arange(self.width), (self.rows, self.width))
        self._background_index = n + self.width

    def noise_bank(self, rng: np.random.Generator) -> NoiseBank | None:
        """Pixel noise for this camera, drawn from ``rng`` (None when the camera has no noise)."""
        if self.noise <= 0:
            return None
        return NoiseBank(rng, (self.rows, self.width, 3), self.noise)

    def origin(self, x: float, y: float, heading: float) -> tuple[float, float]:
        a = math.radians(heading)
        return (x + self.mount * math.cos(a), y + self.mount * math.sin(a))

    def cast(self, x: float, y: float, heading: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per column: horizontal distance to the nearest wall, its label, the cosine of incidence."""
        ox, oy = self.origin(x, y, heading)
        ang = math.radians(heading) + self.column_angle
        dx, dy = np.cos(ang)[:, None], np.sin(ang)[:, None]  # (W, 1)
        ex, ey = self.edge_e[:, 0][None, :], self.edge_e[:, 1][None, :]  # (1, E)
        wx, wy = self.edge_p[:, 0][None, :] - ox, self.edge_p[:, 1][None, :] - oy
        denom = dx * ey - dy * ex
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (wx * ey - wy * ex) / denom
            s = (wx * dy - wy * dx) / denom
        ok = (np.abs(denom) > 1e-12) & (t > 1e-9) & (s >= 0.0) & (s <= 1.0)
        t = np.where(ok, t, np.inf)
        nearest = np.argmin(t, axis=1)
        cols = np.arange(self.width)
        dist = t[cols, nearest]
        label = self.edge_label[nearest]
        nx, ny = self.edge_normal[nearest, 0], self.edge_normal[nearest, 1]
        incidence = np.abs(nx * dx[:, 0] + ny * dy[:, 0])
        return dist, label, incidence

    def labels(self, x: float, y: float, heading: float) -> np.ndarray:
        """What each pixel shows: 0 background, 1 floor, 2 + i wall i (noise-free)."""
        dist, wall, _ = self.cast(x, y, heading)
        floor, above = self._masks(dist)
        return np.where(floor, FLOOR, np.where(above, BACKGROUND, wall[None, :]))

    def _masks(self, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        drop = dist[None, :] * self.slope  # how far each ray has fallen on reaching the wall
        floor = drop > self.height
        above = (self.height - self.wall_height) > drop
        return floor, above

    def render(
        self,
        x: float,
        y: float,
        heading: float,
        noise: np.ndarray | None = None,
        flipped: bool = False,
    ) -> np.ndarray:
        """The camera image from a pose, plus a noise frame if given, rotated 180° if flipped."""
        dist, wall, incidence = self.cast(x, y, heading)
        floor, above = self._masks(dist)
        light = (1.0 - DISTANCE_DIMMING * np.minimum(dist / DIMMING_RANGE, 1.0)) * (
            1.0 - GRAZING_DIMMING * (1.0 - incidence)
        )
        # every pixel picks its colour from one table: the floor it would show (fixed), its
        # column's wall colour (this frame's), or the background; one fancy index is faster
        # than blending three-channel images
        table = self._table
        table[self._wall_rows] = (self.palette[wall] * light[:, None] + 0.5).astype(np.int16)
        index = np.where(
            floor, self._floor_index, np.where(above, self._background_index, self._wall_index)
        )
        img = table[index]
        if noise is not None:
            img += noise
            np.clip(img, 0, 255, out=img)
        out = img.astype(np.uint8)
        if flipped:
            out = np.ascontiguousarray(out[::-1, ::-1])
        return out


class NoiseBank:
    """Gaussian pixel noise, cheaply: a bank of samples drawn once, read at a random offset.

    Drawing 57,600 fresh normals a frame costs more than the rest of the
    render; a bank of ``BANK_FRAMES`` frames drawn at reset from the world's
    generator, read from an offset the generator picks each frame, gives every
    pixel Gaussian noise of the configured deviation at a tenth of the cost.
    Frames are not independent of one another, which no percept can tell.
    """

    BANK_FRAMES = 4

    def __init__(self, rng: np.random.Generator, shape: tuple[int, int, int], sigma: float):
        self.shape = shape
        self.size = int(np.prod(shape))
        samples = rng.standard_normal(self.size * self.BANK_FRAMES) * sigma
        self.samples = np.round(samples).astype(np.int16)  # images are whole numbers anyway

    def frame(self, rng: np.random.Generator) -> np.ndarray:
        start = int(rng.integers(0, self.samples.size - self.size + 1))
        return self.samples[start : start + self.size].reshape(self.shape)
