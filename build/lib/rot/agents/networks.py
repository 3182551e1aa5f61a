"""DrQ-v2 networks: pixel encoder, actor, twin critic, random-shift augmentation."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from rot.obs_spec import ObsSpec


def weight_init(m: nn.Module) -> None:
    """DrQ-v2 init: orthogonal weights, zero biases (ReLU gain for convolutions)."""
    if isinstance(m, nn.Linear):
        nn.init.orthogonal_(m.weight.data)
        if m.bias is not None:
            m.bias.data.fill_(0.0)
    elif isinstance(m, nn.Conv2d):
        nn.init.orthogonal_(m.weight.data, nn.init.calculate_gain("relu"))
        if m.bias is not None:
            m.bias.data.fill_(0.0)


class PixelEncoder(nn.Module):
    """4 conv layers (3x3, first stride 2), ReLU, flattened.

    Input ``(B, C, H, W)`` float in [0, 255]; output ``(B, repr_dim)`` (32*35*35 for 84x84).
    """

    def __init__(self, obs_shape: tuple[int, ...], num_filters: int = 32) -> None:
        super().__init__()
        if len(obs_shape) != 3:
            raise ValueError(f"PixelEncoder expects (C, H, W) observations, got {obs_shape}")
        c, h, w = obs_shape
        self.convnet = nn.Sequential(
            nn.Conv2d(c, num_filters, 3, stride=2),
            nn.ReLU(),
            nn.Conv2d(num_filters, num_filters, 3, stride=1),
            nn.ReLU(),
            nn.Conv2d(num_filters, num_filters, 3, stride=1),
            nn.ReLU(),
            nn.Conv2d(num_filters, num_filters, 3, stride=1),
            nn.ReLU(),
        )
        side_h, side_w = (h - 3) // 2 + 1 - 6, (w - 3) // 2 + 1 - 6
        self.repr_dim: int = num_filters * side_h * side_w
        self.apply(weight_init)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.convnet(obs / 255.0 - 0.5).flatten(1)


class IdentityEncoder(nn.Module):
    """State features pass through unchanged: ``(B, d) -> (B, d)``."""

    def __init__(self, obs_shape: tuple[int, ...]) -> None:
        super().__init__()
        if len(obs_shape) != 1:
            raise ValueError(f"IdentityEncoder expects (d,) observations, got {obs_shape}")
        self.repr_dim: int = obs_shape[0]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs


def make_encoder(obs_spec: ObsSpec) -> PixelEncoder | IdentityEncoder:
    """The DrQ-v2 conv encoder for pixels, the identity for features (``obs_spec.shape``)."""
    return PixelEncoder(obs_spec.shape) if obs_spec.is_pixels else IdentityEncoder(obs_spec.shape)


def trunk(repr_dim: int, feature_dim: int) -> nn.Sequential:
    """Linear -> LayerNorm -> Tanh: ``(B, repr_dim) -> (B, feature_dim)``."""
    return nn.Sequential(nn.Linear(repr_dim, feature_dim), nn.LayerNorm(feature_dim), nn.Tanh())


def mlp(in_dim: int, hidden_dim: int, out_dim: int, layer_norm: bool = False) -> nn.Sequential:
    """Two hidden ReLU layers; ``layer_norm``: Linear -> LayerNorm -> ReLU (RLPD's critic,
    Ball et al. 2023), which bounds the features a Q head extrapolates from."""

    def hidden(i: int) -> list[nn.Module]:
        norm = [nn.LayerNorm(hidden_dim)] if layer_norm else []
        return [nn.Linear(i, hidden_dim), *norm, nn.ReLU(inplace=True)]

    return nn.Sequential(*hidden(in_dim), *hidden(hidden_dim), nn.Linear(hidden_dim, out_dim))


class TruncatedNormal(torch.distributions.Normal):
    """Normal whose samples are clipped to ``[low+eps, high-eps]`` (straight-through), as DrQ-v2."""

    def __init__(self, loc, scale, low=-1.0, high=1.0, eps=1e-6):
        super().__init__(loc, scale, validate_args=False)
        self.low, self.high, self.eps = low, high, eps

    def _clamp(self, x: torch.Tensor) -> torch.Tensor:
        clamped = torch.clamp(x, self.low + self.eps, self.high - self.eps)
        return x - x.detach() + clamped.detach()

    def sample(  # type: ignore[override]  # DrQ-v2's clipped sample: clip first
        self, clip: float | None = None, sample_shape=()
    ) -> torch.Tensor:
        eps = (
            torch.randn(
                self._extended_shape(torch.Size(sample_shape)),
                dtype=self.loc.dtype,
                device=self.loc.device,
            )
            * self.scale
        )
        if clip is not None:
            eps = torch.clamp(eps, -clip, clip)
        return self._clamp(self.loc + eps)


class Actor(nn.Module):
    """Trunk -> MLP -> tanh mean; ``(B, repr_dim) -> TruncatedNormal over (B, action_dim)``."""

    def __init__(self, repr_dim: int, action_dim: int, feature_dim: int, hidden_dim: int) -> None:
        super().__init__()
        self.trunk = trunk(repr_dim, feature_dim)
        self.policy = mlp(feature_dim, hidden_dim, action_dim)
        self.apply(weight_init)

    def mean(self, h: torch.Tensor) -> torch.Tensor:
        """Deterministic action ``(B, action_dim)`` in (-1, 1)."""
        return torch.tanh(self.policy(self.trunk(h)))

    def forward(self, h: torch.Tensor, std: float) -> TruncatedNormal:
        mu = self.mean(h)
        return TruncatedNormal(mu, torch.full_like(mu, std))


class Critic(nn.Module):
    """``num_q`` Q heads on a shared trunk: ``(B, repr_dim), (B, A) -> num_q x (B, 1)``.

    Two heads is DrQ-v2's twin critic; more is an ensemble (REDQ, Chen et al. 2021; RLPD). The
    heads are ``q1 .. q<num_q>``, so a twin critic's weights keep their names.
    """

    def __init__(
        self,
        repr_dim: int,
        action_dim: int,
        feature_dim: int,
        hidden_dim: int,
        num_q: int = 2,
        layer_norm: bool = False,
    ) -> None:
        super().__init__()
        if num_q < 2:
            raise ValueError(f"a critic needs at least 2 Q heads, got {num_q}")
        self.trunk = trunk(repr_dim, feature_dim)
        for i in range(num_q):
            setattr(self, f"q{i + 1}", mlp(feature_dim + action_dim, hidden_dim, 1, layer_norm))
        self.num_q = num_q
        self.apply(weight_init)

    def forward(self, h: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, ...]:
        ha = torch.cat([self.trunk(h), action], dim=-1)
        return tuple(getattr(self, f"q{i + 1}")(ha) for i in range(self.num_q))


class RandomShiftsAug(nn.Module):
    """DrQ random shift: replicate-pad by ``pad`` and crop back at a random offset (bilinear grid).

    ``(B, C, H, W) float -> (B, C, H, W)``; identity when ``pad == 0``.
    """

    def __init__(self, pad: int) -> None:
        super().__init__()
        self.pad = pad

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.pad == 0:
            return x
        n, _, h, w = x.shape
        if h != w:
            raise ValueError(f"RandomShiftsAug expects square frames, got {h}x{w}")
        x = F.pad(x, (self.pad,) * 4, mode="replicate")
        eps = 1.0 / (h + 2 * self.pad)
        arange = torch.linspace(
            -1.0 + eps, 1.0 - eps, h + 2 * self.pad, device=x.device, dtype=x.dtype
        )[:h]
        arange = arange.unsqueeze(0).repeat(h, 1).unsqueeze(2)
        base_grid = torch.cat([arange, arange.transpose(1, 0)], dim=2).unsqueeze(0)
        base_grid = base_grid.repeat(n, 1, 1, 1)
        shift = torch.randint(
            0, 2 * self.pad + 1, size=(n, 1, 1, 2), device=x.device, dtype=x.dtype
        )
        shift *= 2.0 / (h + 2 * self.pad)
        return F.grid_sample(x, base_grid + shift, padding_mode="zeros", align_corners=False)
