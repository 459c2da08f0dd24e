"""The arena's physics in pymunk: walls, a disc robot, motors driven for a fixed duration.

Top-down, so there is no gravity: floor friction is a pivot joint and a gear
joint from a kinematic control body to the robot, with their correction
disabled (``max_bias = 0``) and their force capped (``max_force``) — the idiom
of pymunk's ``examples/tank.py``. The motors set the control body's velocity
along the robot's own heading once per control period ``dt``; pymunk steps
``substeps`` times per period. Walls stop the robot; pressing into a wall, the
capped friction slips. ``collision_slop`` is set for inches (pymunk's 0.1 is
meant for pixels), so the robot never sinks more than a hundredth of an inch
into a wall. One space, no threads.

Noise comes from the generator the world passes in, three normal draws an
action whatever the action: the magnitude, a heading drift and a sideways skid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from .spec import ArenaSpec, Pose, RobotSpec

#: collision categories: queries for the IR sensor see walls only
WALL_CATEGORY = 0b01
ROBOT_CATEGORY = 0b10

COLLISION_SLOP = 0.005  # inches
SOLVER_ITERATIONS = 10
WALL_FRICTION = 0.3
ROBOT_FRICTION = 0.3
ROBOT_MASS = 1.0
SETTLE_TIME = 0.1  # seconds of stepping after the motors stop, so the robot comes to rest
TRAJECTORY_EVERY = 0.5  # seconds between trajectory samples


@dataclass(frozen=True)
class Motion:
    """What an action asks of the motors, noise-free: inches and degrees over the duration."""

    distance: float = 0.0
    turn: float = 0.0


def motions(robot: RobotSpec) -> dict[str, Motion]:
    """The nominal motion of each motion primitive."""
    return {
        "forward": Motion(distance=robot.forward),
        "backward": Motion(distance=-robot.backward),
        "left": Motion(turn=robot.turn),
        "right": Motion(turn=-robot.turn),
        "large_left": Motion(turn=robot.large_turn),
        "large_right": Motion(turn=-robot.large_turn),
    }


class ArenaPhysics:
    """One pymunk space holding the walls and the robot; drives the robot one action at a time."""

    def __init__(self, spec: ArenaSpec):
        self.spec = spec
        self.robot_spec = spec.robot
        self.motions = motions(spec.robot)
        self.dt = spec.dt
        self.substeps = spec.substeps
        self.ticks = max(1, round(spec.robot.duration / self.dt))
        self.settle = max(1, round(SETTLE_TIME / self.dt * self.substeps))
        self.sample_every = max(1, round(TRAJECTORY_EVERY / self.dt))

        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.collision_slop = COLLISION_SLOP
        space.iterations = SOLVER_ITERATIONS
        self.space = space

        self.wall_of_shape: dict[pymunk.Shape, int] = {}
        wall_filter = pymunk.ShapeFilter(categories=WALL_CATEGORY)
        for i, wall in enumerate(spec.walls):
            x0, y0, x1, y1 = wall.rect
            shape = pymunk.Poly(space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            shape.friction = WALL_FRICTION
            shape.elasticity = 0.0
            shape.filter = wall_filter
            space.add(shape)
            self.wall_of_shape[shape] = i
        self.ray_filter = pymunk.ShapeFilter(mask=WALL_CATEGORY)

        r = spec.robot.radius
        moment = pymunk.moment_for_circle(ROBOT_MASS, 0, r)
        self.body = pymunk.Body(ROBOT_MASS, moment)
        self.shape = pymunk.Circle(self.body, r)
        self.shape.friction = ROBOT_FRICTION
        self.shape.elasticity = 0.0
        self.shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY, mask=WALL_CATEGORY)
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        space.add(self.body, self.shape, self.control)

        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0.0  # no position correction: velocity matching only, i.e. friction
        pivot.max_force = spec.robot.traction * ROBOT_MASS
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0.0
        gear.max_force = spec.robot.traction * moment
        space.add(pivot, gear)
        self.set_pose(spec.robot.start)

    # ---- pose

    @property
    def pose(self) -> Pose:
        x, y = self.body.position
        return (float(x), float(y), math.degrees(self.body.angle) % 360.0)

    @property
    def position(self) -> tuple[float, float]:
        x, y = self.body.position
        return (float(x), float(y))

    def set_pose(self, pose: Pose) -> None:
        """Put the robot at rest at a pose.

        A pymunk space remembers something of earlier contacts (the robot pressed
        into a wall before sinks differently into it after a teleport), so what
        must not depend on history uses a fresh space: worlds build one at every
        reset, the oracle one for every move it simulates.
        """
        x, y, heading = pose
        for b in (self.body, self.control):
            b.position = (x, y)
            b.velocity = (0.0, 0.0)
            b.angular_velocity = 0.0
        self.body.angle = math.radians(heading)
        self.control.angle = self.body.angle
        self.space.reindex_shapes_for_body(self.body)

    # ---- driving

    def drive(
        self,
        action: str,
        rng: np.random.Generator | None,
        trajectory: list[tuple[float, float]] | None = None,
    ) -> None:
        """Run one motion primitive for the action's duration; noise-free when ``rng`` is None."""
        m = self.motions[action]
        rs = self.robot_spec
        duration = self.ticks * self.dt
        v = m.distance / duration
        w = math.radians(m.turn) / duration
        v_side = 0.0
        if rng is not None:
            e_mag, e_turn, e_side = rng.standard_normal(3)
            scale = max(0.0, 1.0 + rs.noise * e_mag)
            v *= scale
            w *= scale
            w += rs.slip * math.radians(rs.turn) / duration * e_turn
            v_side = rs.slip * rs.forward / duration * e_side
        self.run(v, v_side, w, trajectory)

    def run(
        self,
        v: float,
        v_side: float,
        w: float,
        trajectory: list[tuple[float, float]] | None = None,
    ) -> None:
        """Command body-frame velocities (forward, leftward; inches/s) and a turn rate (rad/s)."""
        body, control, step = self.body, self.control, self.space.step
        h = self.dt / self.substeps
        substeps = self.substeps
        every = self.sample_every
        control.position = body.position
        control.angle = body.angle
        for tick in range(self.ticks):
            c, s = body.rotation_vector
            control.velocity = (c * v - s * v_side, s * v + c * v_side)
            control.angular_velocity = w
            for _ in range(substeps):
                step(h)
            if trajectory is not None and tick % every == every - 1:
                p = body.position
                trajectory.append((p[0], p[1]))
        control.velocity = (0.0, 0.0)
        control.angular_velocity = 0.0
        for _ in range(self.settle):
            step(h)
        if trajectory is not None:
            p = body.position
            trajectory.append((p[0], p[1]))

    # ---- sensing

    def ray(
        self, origin: tuple[float, float], heading_deg: float, length: float
    ) -> tuple[float, int] | None:
        """The nearest wall along a ray (pymunk segment query): distance and wall index."""
        a = math.radians(heading_deg)
        end = (origin[0] + length * math.cos(a), origin[1] + length * math.sin(a))
        hit = self.space.segment_query_first(origin, end, 0.0, self.ray_filter)
        if hit is None:
            return None
        return (hit.alpha * length, self.wall_of_shape[hit.shape])
