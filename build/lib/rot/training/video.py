"""Eval videos as mp4 (OpenCV)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


class VideoRecorder:
    """Collects ``(3, H, W)`` frames and writes ``<dir>/<name>.mp4`` (upscaled for viewing)."""

    def __init__(self, directory: str | Path, upscale: int = 3, fps: int = 20) -> None:
        self.directory = Path(directory)
        self.upscale, self.fps = upscale, fps
        self.frames: list[np.ndarray] = []

    def reset(self) -> None:
        self.frames = []

    def record(self, frame: np.ndarray) -> None:
        self.frames.append(frame.transpose(1, 2, 0))

    def save(self, name: str) -> Path | None:
        if not self.frames:
            return None
        import cv2

        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.directory / f"{name}.mp4"
        h, w = self.frames[0].shape[:2]
        size = (w * self.upscale, h * self.upscale)
        fourcc = cv2.VideoWriter_fourcc(*"mp4v")  # type: ignore[attr-defined]
        writer = cv2.VideoWriter(str(path), fourcc, self.fps, size)
        for f in self.frames:
            writer.write(cv2.resize(f[:, :, ::-1], size, interpolation=cv2.INTER_NEAREST))
        writer.release()
        return path
