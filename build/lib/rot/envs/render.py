"""Fast offscreen MuJoCo rendering for software GL, and the simulator state a frame is drawn from.

A frame is a function of the simulator state alone: :class:`FastRenderer` copies the state
(:func:`mujoco_state`) into a private ``MjData``, brings its positions up to date and draws that.
So a state recorded during a rollout renders the same frame later (demo files ship states, not
pixels: ``rot/data/demo_frames.py``), and drawing never touches the live simulation (gymnasium's and
Meta-World's ``mj_step`` leave positions one physics substep behind ``qpos``, and Fetch's next
action reads them, so even an ``mj_forward`` on the live data would change the dynamics).
"""

from __future__ import annotations

from typing import Any

import numpy as np

STATE_FIELDS = ("qpos", "qvel", "act", "mocap_pos", "mocap_quat")


def mujoco_state(data) -> np.ndarray:
    """``(S,)`` float64: ``qpos, qvel, act, mocap_pos, mocap_quat`` of an ``MjData``, flat."""
    return np.concatenate([np.asarray(getattr(data, f), np.float64).ravel() for f in STATE_FIELDS])


def set_mujoco_state(model, data, state: np.ndarray) -> None:
    """Write a :func:`mujoco_state` vector into ``data`` (sizes checked against ``model``)."""
    state = np.asarray(state, np.float64)
    sizes = [int(np.prod(getattr(data, f).shape)) for f in STATE_FIELDS]
    if state.shape != (sum(sizes),):
        raise ValueError(f"state has shape {state.shape}, this model's is ({sum(sizes)},)")
    start = 0
    for field, size in zip(STATE_FIELDS, sizes, strict=True):
        target = getattr(data, field)
        target[...] = state[start : start + size].reshape(target.shape)
        start += size


def place_goal_site(u: Any) -> None:
    """Draw a gymnasium-robotics Fetch env's goal: move its ``target0`` site to ``u.goal``, as its
    ``_render_callback`` does inside ``render()`` (which :class:`FastRenderer` bypasses), but
    without that callback's ``mj_forward`` on the live data (module docstring). Call it after each
    reset (the goal is drawn there). Envs without a ``goal`` or a ``target0`` site: unchanged."""
    import mujoco

    goal = getattr(u, "goal", None)
    if goal is None or not hasattr(u, "model"):
        return
    site = mujoco.mj_name2id(u.model, mujoco.mjtObj.mjOBJ_SITE, "target0")
    if site < 0:
        return
    # the callback's sites_offset[0], site_xpos[0] - site_pos[0], from site 0's body (whose pose
    # no site move changes: the same value however often this runs before the next mj_forward)
    model, data = u.model, u.data
    body = model.site_bodyid[0]
    xmat = data.xmat[body].reshape(3, 3)
    offset = data.xpos[body] + xmat @ model.site_pos[0] - model.site_pos[0]
    model.site_pos[site] = np.asarray(goal, np.float64) - offset


class FastRenderer:
    """A reused ``mujoco.Renderer`` with the expensive effects switched off.

    The switches change the image, so demos and training must use the same renderer.

    Args:
        model: ``mujoco.MjModel`` (its visual quality settings are changed in place).
        img_size: square frame size.
        camera: camera name or id.
        rotate_180: rotate the frame (Meta-World's ``corner*`` cameras are upside down).
    """

    def __init__(self, model, img_size: int, camera: str | int, rotate_180: bool = False) -> None:
        import mujoco

        self._mujoco = mujoco
        self._model = model
        self.img_size = img_size
        self.camera = camera
        self.rotate_180 = rotate_180
        self._renderer: Any = None  # mujoco.Renderer, made on first use
        self._data = None  # the private MjData frames are drawn from

    def _make(self):
        mujoco = self._mujoco
        self._model.vis.quality.shadowsize = 0
        self._model.vis.quality.offsamples = 0
        r = mujoco.Renderer(self._model, self.img_size, self.img_size)
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return r

    def render(self, data) -> np.ndarray:
        """The frame of the live ``data``'s state (``data`` is not modified): ``(3, H, W)``
        uint8, upright."""
        return self.render_state(mujoco_state(data))

    def render_state(self, state: np.ndarray) -> np.ndarray:
        """The frame of a :func:`mujoco_state` vector, ``(3, H, W)`` uint8, upright."""
        mujoco = self._mujoco
        if self._renderer is None:
            self._renderer = self._make()
            self._data = mujoco.MjData(self._model)
        set_mujoco_state(self._model, self._data, state)
        mujoco.mj_fwdPosition(self._model, self._data)  # positions, cameras, lights of qpos
        self._renderer.update_scene(self._data, camera=self.camera)
        img = self._renderer.render()
        if self.rotate_180:
            img = img[::-1, ::-1]
        return np.ascontiguousarray(img.transpose(2, 0, 1))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
            self._data = None


def free_camera(settings: dict):
    """A free ``mujoco.MjvCamera`` from ``{distance, azimuth, elevation, lookat}``."""
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance = float(settings["distance"])
    cam.azimuth = float(settings["azimuth"])
    cam.elevation = float(settings["elevation"])
    cam.lookat[:] = np.asarray(settings["lookat"], dtype=np.float64)
    return cam
