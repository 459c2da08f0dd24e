"""Beyond the paper: agents given more than SPEC §3.1 allows, opt-in and reported apart.

The SBL agent (engine/agent/) meets its world through a body: action names,
scenes, the goal signal, trial boundaries. The agents here are also handed parts
of the world that the paper's robot never had:

- :class:`~.odometry.OdometryAgent` (``sbl run --given odometry``): an *efference
  copy*, the nominal motion each action commands (``world.motions``), and the
  camera's geometry (``world.lens``). With them it integrates its path in a
  particle filter, keeps a metric map of the walls' corners (GraphSLAM,
  assuming a closed box), and heads straight for where the goal signal came
  (engine/given/homing.py, localise.py, corners.py, slam.py, sweep.py).

Its figures are a row of their own, "beyond the paper: given an efference copy
and the camera's geometry", never the SBL agent's; ``sbl demo`` never uses it.
"""

from __future__ import annotations

from .odometry import GIVEN, OdometryAgent, OdometryConfig, given_agent

__all__ = ["GIVEN", "OdometryAgent", "OdometryConfig", "given_agent"]
