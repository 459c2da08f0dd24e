"""Searching a box for a goal that moved: lanes from wall to wall, on the commanded motion.

When every goal scene has been tried in vain the goal has moved, and the agent
explores to find it again (SPEC M11, paper §4.6). Wandering finds it about as
slowly as the first trial did. A world that offers its actions' nominal motions
(the efference copy homing uses) lets the agent sweep instead, as a robot
cleaner does: drive ahead until a drive is blocked (the view did not change),
turn a quarter circle, drive a short shift, turn another quarter the same way,
and drive the next lane back; the side alternates so the lanes stack, and a
blocked shift (the far wall) turns the stacking round. It needs no map and no
pose, only the commanded turns and the blocked test, so it works while the
filter is lost. Pure: no world, no randomness.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from .homing import longest_drive


@dataclass
class Sweep:
    """``lane``: most drives in one lane; ``shift``: drives between lanes (the
    default of 2 puts lanes two 6-inch drives apart, about the width a robot
    covers of a goal region 6 inches square)."""

    motions: Mapping[str, tuple[float, float]]
    lane: int = 10
    shift: int = 2
    phase: str = "lane"
    side: int = 1  # +1 left, -1 right
    turned: float = 0.0
    drives: int = 0
    actions: int = 0
    _flip: bool = True
    _last: str | None = field(default=None, repr=False)

    def _turn(self, allowed: Callable[[str], bool]) -> tuple[str, float] | None:
        """The smallest allowed turn towards ``side``, and its angle."""
        turns = [(abs(m[1]), a, m[1]) for a, m in self.motions.items()
                 if not m[0] and m[1] * self.side > 0 and allowed(a)]
        if not turns:
            return None
        _, a, t = min(turns)
        return a, t

    def next(self, blocked: bool, allowed: Callable[[str], bool]) -> str | None:
        """The next action, told whether the last one (if it was a drive) was blocked;
        None when the sweep cannot go on (advice forbids it, or no drive or turn)."""
        last_was_drive = self._last is not None and self.motions.get(self._last, (0.0, 0.0))[0] > 0
        if self.phase == "lane" and last_was_drive and (blocked or self.drives >= self.lane):
            self.phase, self.turned, self.drives = "turn1", 0.0, 0
        elif self.phase == "shift" and last_was_drive and (blocked or self.drives >= self.shift):
            if blocked:  # the far wall: stack the lanes the other way from now on
                self._flip = False
            self.phase, self.turned, self.drives = "turn2", 0.0, 0
        if self.phase in ("turn1", "turn2"):
            step = self._turn(allowed)
            if step is None:
                return None
            action, t = step
            if abs(self.turned + t) <= 90.0 + abs(t) / 2:
                self.turned += t
                self._last = action
                self.actions += 1
                return action
            # a quarter circle done: the first drive of the shift or of the lane
            if self.phase == "turn1":
                self.phase = "shift"
            else:
                self.phase = "lane"
                if self._flip:
                    self.side = -self.side
                self._flip = True
            self.turned = 0.0
        drive = longest_drive(self.motions, allowed)
        if drive is None:
            return None
        self.drives += 1
        self._last = drive
        self.actions += 1
        return drive
