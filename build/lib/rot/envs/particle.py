"""The paper's 2D toy task (Sec. 3, Fig. 2): a point goes from the top-left to the bottom-right
around a round obstacle in the middle of the unit square."""

from __future__ import annotations

import numpy as np

from rot.envs.base import SuiteEnv


class ParticleEnv(SuiteEnv):
    """A point in ``[0, 1]^2`` moved by ``step_size * clip(action, -1, 1)``; it slides along the
    obstacle's edge instead of entering it. Features: its position ``(x, y)`` (y up).

    Reward: ``-|p - goal|``; success: ``|p - goal| < goal_radius``.

    Args:
        seed: RNG of the start noise.
        start, goal: ``(x, y)``.
        start_noise: the start is drawn uniformly within ``±start_noise`` of ``start``.
        obstacle: ``(x, y, radius)``.
        step_size: the largest move per step.
        goal_radius: success distance.
        img_size: square frame size of :meth:`render`.
    """

    features_dim = 2
    action_dim = 2

    def __init__(
        self,
        seed: int,
        start: tuple[float, float] = (0.1, 0.9),
        goal: tuple[float, float] = (0.9, 0.1),
        start_noise: float = 0.0,
        obstacle: tuple[float, float, float] = (0.5, 0.5, 0.3),
        step_size: float = 0.05,
        goal_radius: float = 0.05,
        img_size: int = 84,
    ) -> None:
        self.start = np.asarray(start, np.float64)
        self.goal = np.asarray(goal, np.float64)
        self.start_noise = start_noise
        self.centre = np.asarray(obstacle[:2], np.float64)
        self.radius = float(obstacle[2])
        self.step_size = step_size
        self.goal_radius = goal_radius
        self.img_size = img_size
        self._rng = np.random.default_rng(seed)
        self.pos = self.start.copy()

    def reset(self) -> np.ndarray:
        noise = self._rng.uniform(-self.start_noise, self.start_noise, 2)
        self.pos = self._free(np.clip(self.start + noise, 0.0, 1.0))
        return self.pos.astype(np.float32)

    def _free(self, p: np.ndarray) -> np.ndarray:
        """``p`` pushed out of the obstacle onto its edge (radially)."""
        d = p - self.centre
        dist = float(np.linalg.norm(d))
        if dist >= self.radius:
            return p
        if dist < 1e-9:
            d, dist = np.array([0.0, 1.0]), 1.0
        return self.centre + d * (self.radius / dist)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool]:
        move = self.step_size * np.clip(np.asarray(action, np.float64), -1.0, 1.0)
        self.pos = self._free(np.clip(self.pos + move, 0.0, 1.0))
        dist = float(np.linalg.norm(self.pos - self.goal))
        return self.pos.astype(np.float32), -dist, dist < self.goal_radius

    def expert_action(self) -> np.ndarray:
        """Around the obstacle's top-right: to the waypoint above the goal, then down to it."""
        waypoint = np.array([self.goal[0], self.start[1]])
        # Head for the waypoint until the straight line to the goal clears the obstacle.
        target = self.goal if self._clear(self.pos, self.goal) else waypoint
        delta = target - self.pos
        return np.clip(delta / self.step_size, -1.0, 1.0).astype(np.float32)

    def _clear(self, a: np.ndarray, b: np.ndarray, margin: float = 0.02) -> bool:
        """Whether the segment ``a -> b`` passes outside the obstacle (plus ``margin``)."""
        ab = b - a
        t = np.clip(np.dot(self.centre - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
        return float(np.linalg.norm(a + t * ab - self.centre)) > self.radius + margin

    def get_state(self) -> np.ndarray:
        return self.pos.astype(np.float64)

    def render(self) -> np.ndarray:
        """``(3, H, W)`` uint8: white square, grey obstacle, green goal, blue point."""
        return self.render_state(self.pos)

    def render_state(self, state: np.ndarray) -> np.ndarray:
        pos = np.asarray(state, np.float64)
        if pos.shape != (2,):
            raise ValueError(f"particle state is a position (2,), got {pos.shape}")
        n = self.img_size
        ys, xs = np.mgrid[0:n, 0:n]
        x = (xs + 0.5) / n
        y = 1.0 - (ys + 0.5) / n  # row 0 is the top (y = 1)
        img = np.full((n, n, 3), 255, np.uint8)
        img[(x - self.centre[0]) ** 2 + (y - self.centre[1]) ** 2 < self.radius**2] = (
            128,
            128,
            128,
        )
        img[(x - self.goal[0]) ** 2 + (y - self.goal[1]) ** 2 < self.goal_radius**2] = (40, 170, 60)
        r = max(1.5 / n, 0.025)
        img[(x - pos[0]) ** 2 + (y - pos[1]) ** 2 < r**2] = (30, 80, 220)
        return np.ascontiguousarray(img.transpose(2, 0, 1))

    def get_rng_state(self) -> dict:
        return {"start_rng": self._rng.bit_generator.state}

    def set_rng_state(self, state: dict) -> None:
        if "start_rng" in state:
            self._rng.bit_generator.state = state["start_rng"]
