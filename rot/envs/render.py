"""Fast offscreen MuJoCo rendering for software GL (shadows, reflections and MSAA off)."""

from __future__ import annotations

import numpy as np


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
        self._renderer = None

    def _make(self):
        mujoco = self._mujoco
        self._model.vis.quality.shadowsize = 0
        self._model.vis.quality.offsamples = 0
        r = mujoco.Renderer(self._model, self.img_size, self.img_size)
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return r

    def render(self, data) -> np.ndarray:
        """Returns ``(3, H, W)`` uint8, upright."""
        if self._renderer is None:
            self._renderer = self._make()
        self._renderer.update_scene(data, camera=self.camera)
        img = self._renderer.render()
        if self.rotate_180:
            img = img[::-1, ::-1]
        return np.ascontiguousarray(img.transpose(2, 0, 1))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
