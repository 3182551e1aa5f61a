"""Scripted experts for Gymnasium envs (``GymnasiumEnv.expert_action``): gymnasium-robotics' point
mazes (:func:`maze_action`) and gymnasium's Reacher (:func:`reacher_action`). Each maps the env's
raw observation to an action in the env's own units; other envs have none (train one:
``scripts/train_expert.py``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

REACHER_GAINS = (0.3, 0.05)
"""``(kp, kd)`` of :func:`reacher_action`'s joint PD (module docstring of the function)."""


def scripted_expert(env_id: str, env: Any) -> Callable[[Any], np.ndarray] | None:
    """The scripted expert of ``env_id`` (``env``: the unwrapped env), a function of the env's raw
    observation to an action in the env's units; None where there is none."""
    name = env_id.split(":")[-1]  # ``module:id``
    maze = getattr(env, "maze", None)
    if name.startswith("PointMaze") and maze is not None:
        return lambda obs: maze_action(maze, obs["observation"], obs["desired_goal"])
    if name.startswith("Reacher") and env.observation_space.shape == (10,):  # v4, v5
        links = reacher_links(env.model)
        return lambda obs: reacher_action(obs, *links)
    return None


def maze_path(maze_map: list[list[int | str]], start: tuple[int, int], goal: tuple[int, int]):
    """The shortest 4-connected path of free cells from ``start`` to ``goal`` (row, col), both
    included; None when there is none (breadth-first search). A wall is ``1``; every other cell
    is free (``0``, and gymnasium-robotics' ``"g"``, ``"r"`` and ``"c"``: goal, reset, both)."""
    from collections import deque

    rows, cols = len(maze_map), len(maze_map[0])
    previous: dict[tuple[int, int], tuple[int, int] | None] = {start: None}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        if cell == goal:
            path = [cell]
            while previous[path[-1]] is not None:
                path.append(previous[path[-1]])  # type: ignore[arg-type]
            return path[::-1]
        r, c = cell
        for nxt in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            inside = 0 <= nxt[0] < rows and 0 <= nxt[1] < cols
            free = inside and str(maze_map[nxt[0]][nxt[1]]) != "1"
            if free and nxt not in previous:
                previous[nxt] = cell
                queue.append(nxt)
    return None


def maze_action(maze, observation: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """A point-mass controller for gymnasium-robotics' point mazes: toward the centre of the next
    cell on the shortest path to the goal's cell, then to the goal, as a damped spring
    ``10 (target - x) - 2 v`` in the env's force units, clipped to ``[-1, 1]``."""
    pos, vel = np.asarray(observation[:2], np.float64), np.asarray(observation[2:4], np.float64)
    row, col = maze.cell_xy_to_rowcol(pos)
    goal_row, goal_col = maze.cell_xy_to_rowcol(np.asarray(goal, np.float64))
    here, there = (int(row), int(col)), (int(goal_row), int(goal_col))
    path = maze_path(maze.maze_map, here, there)  # as it is: numpy makes a map with letters str
    target = np.asarray(goal, np.float64)
    if path is not None and len(path) > 1:
        target = np.asarray(maze.cell_rowcol_to_xy(np.asarray(path[1])), np.float64)
    return np.clip(10.0 * (target - pos) - 2.0 * vel, -1.0, 1.0)


def reacher_links(model) -> tuple[float, float]:
    """Reacher's link lengths from its MuJoCo model: shoulder to elbow (``body1``'s offset) and
    elbow to fingertip (``fingertip``'s offset); 0.1 and 0.11 in gymnasium's ``reacher.xml``."""
    return float(model.body("body1").pos[0]), float(model.body("fingertip").pos[0])


def reacher_action(
    observation: np.ndarray, link1: float = 0.1, link2: float = 0.11, gains=REACHER_GAINS
) -> np.ndarray:
    """A controller for gymnasium's Reacher (v4, v5): the joint angles that put the fingertip on the
    target (two-link inverse kinematics, keeping the elbow's current side), reached by a joint PD
    ``a = kp (q* - q) - kd qdot`` clipped to the torque bounds ``[-1, 1]``.

    The observation ``(10,)``: ``cos q``, ``sin q`` (2 each), the target ``(x, y)``, ``qdot`` (2),
    fingertip minus target. A joint's inertia is its armature (1; the links weigh little), damping
    1, gear 200, so ``qddot ~ 200 a - qdot``; with ``kp, kd = 0.3, 0.05`` the loop is
    ``qddot = 60 e - 11 qdot``: 7.7 rad/s, damping ratio 0.71. Gains trade the distance against
    the control cost (``|a|^2`` a step: Reacher-v5's constructor's ``reward_control_weight=1``,
    as v4's; gymnasium's docs say 0.1). On the resets of seeds 0-49 the return is -3.8 +- 1.6 at
    (0.3, 0.05), -4.6 at (0.5, 0.095) and -11.0 at (3, 0.25), the fingertip ending within 1 mm of
    the target at each (zero torque: -11.5; uniform random torques: -43.6).
    """
    o = np.asarray(observation, np.float64)
    q = np.arctan2(o[2:4], o[0:2])
    target = o[4:6]
    c = (target @ target - link1**2 - link2**2) / (2 * link1 * link2)
    side = 1.0 if q[1] >= 0 else -1.0
    elbow = float(np.clip(side * np.arccos(np.clip(c, -1.0, 1.0)), -2.9, 2.9))  # range [-3, 3]
    shoulder = np.arctan2(target[1], target[0]) - np.arctan2(
        link2 * np.sin(elbow), link1 + link2 * np.cos(elbow)
    )
    error = np.array([(shoulder - q[0] + np.pi) % (2 * np.pi) - np.pi, elbow - q[1]])  # q0 wraps
    kp, kd = gains
    return np.clip(kp * error - kd * o[6:8], -1.0, 1.0)
