"""The frozen BC policy in the executed action: IBRL's selection and FISH's residual.

Both keep the BC policy ``pi_BC`` frozen and let the RL actor act *through* it, instead of (or as
well as) pulling the actor toward it with a loss term (``rot/agents/regularizers.py``).

- **IBRL** (Hu et al., RSS 2024, "Imitation Bootstrapped Reinforcement Learning", Sec. 4): the
  actor's action and ``pi_BC``'s are both proposed, and the one with the higher target value
  ``Q'(s, a) = min_i Q'_i(s, a)`` is taken: ``a* = argmax_{a in {a_RL, a_BC}} Q'(s, a)``
  (``hard``), or drawn with ``P(a_k) = softmax_k(beta * Q'(s, a_k))`` (``soft``; IBRL's
  beta = 10). For acting (the executed action) and, separately, for bootstrapping (the next
  action of the TD target, IBRL's Eq. 2). Its greedy (eval) policy is the hard choice between
  the two means.
- **FISH** (Haldar et al., RSS 2023, "Teach a Robot to FISH", Sec. 3.2): the actor outputs an
  offset, the executed action is ``a = clip(a_BC(s) + s * offset(s), -1, 1)`` with ``offset`` in
  ``[-1, 1]`` (the actor's tanh mean plus its clipped exploration noise) and a small scale ``s``
  (FISH: 0.1-0.2 of the action range). The critic scores the executed action. The clip is
  straight-through (:func:`residual_action`).
"""

from __future__ import annotations

import torch

SELECTIONS = ("none", "hard", "soft")


def selection_probs(q: torch.Tensor, beta: float) -> torch.Tensor:
    """``(B, K)`` values of ``K`` proposals -> ``(B, K)`` IBRL soft-selection probabilities
    ``softmax(beta * q)``."""
    return torch.softmax(beta * q, dim=-1)


def select(q: torch.Tensor, mode: str, beta: float = 10.0) -> torch.Tensor:
    """Which proposal to take per row: ``(B, K)`` values -> ``(B,)`` int64 indices.

    ``hard``: the argmax (ties go to the lower index: the actor, proposal 0); ``soft``: one draw
    from :func:`selection_probs` (the global torch RNG, so a resumed run draws the same)."""
    if mode == "hard":
        return q.argmax(dim=-1)
    if mode == "soft":
        return torch.multinomial(selection_probs(q, beta), 1).squeeze(-1)
    raise ValueError(f"unknown IBRL selection {mode!r}; known: hard, soft")


def take(proposals: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """``(K, B, A)`` proposals, ``(B,)`` indices -> ``(B, A)`` chosen actions."""
    rows = torch.arange(proposals.shape[1], device=proposals.device)
    return proposals[index, rows]


def residual_action(base: torch.Tensor, offset: torch.Tensor, scale: float) -> torch.Tensor:
    """FISH's executed action ``clip(base + scale * offset, -1, 1)``; all ``(B, A)``.

    The clip is straight-through, as the actor's own clipped sample is
    (``TruncatedNormal._clamp``): the value is clipped, the gradient is that of
    ``base + scale * offset`` everywhere. A plain ``torch.clamp`` gives the offset no Q gradient
    wherever the sum leaves ``[-1, 1]``, and BC means near the bounds are common."""
    raw = base + scale * offset
    return raw - raw.detach() + torch.clamp(raw, -1.0, 1.0).detach()
