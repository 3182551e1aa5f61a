"""Reward-scale rules: the factor the replay multiplies the stored (raw) OT rewards by.

The OT reward ``r_t = -sum_j C_tj P_tj`` has no natural unit: its size depends on the features and
on how well an episode matches. The paper (Table 1, "reward scale factor 10"; the 2022 code's
``auto_rew_scale``) fixes ``scale = c / |sum_t r_t|`` from the *first* episode, which the BC policy
plays. When that episode happens to match a demo closely its cost is tiny and the scale huge
(1350-20500 measured, ``benchmarks/RESULTS.md`` 4c): every later episode's return is then
hundreds of times the first one and the critic's targets explode. The rules here:

- ``first_episode``: the paper's rule, bit for bit: ``c / |R(first episode)|``.
- ``null_reference``: ``c / mean_n |R(null_n vs demo_n)|``, where ``null_n`` holds demo ``n``'s
  first observation for its whole length ("do nothing"). It needs no rollout and depends only on
  the demos under the current target features: the null trajectory scores about ``-c``, the
  expert about 0 (the entropic floor), so the scale says how far "nothing happened" is from the
  demo, whatever the first rollout did. Recomputed at every target refresh (the features change).
- ``fixed``: ``scale`` as configured.

``cap`` bounds any rule (a guard: ``scale = min(rule, cap)``). The replay stores unscaled rewards
and applies the current scale when a batch is drawn, so a rule that changes the scale later keeps
the replay consistent.
"""

from __future__ import annotations

import math
import warnings

SCALE_RULES = ("first_episode", "null_reference", "fixed")
DEGENERATE_RETURN = 1e-8  # |R| at or below this cannot set a scale: the rule falls back


class RewardScale:
    """The current reward scale and the rule that sets it.

    The values come checked, from the rewarder's settings
    (:class:`~rot.rewarders.ot.MatchingSettings`).

    Args:
        rule: one of :data:`SCALE_RULES`.
        factor: ``c``, the magnitude the reference return is mapped to (paper: 10).
        scale: the ``fixed`` rule's value, and the fallback of the other rules.
        cap: upper bound on the scale, or None.
    """

    def __init__(
        self, rule: str, factor: float = 10.0, scale: float = 1.0, cap: float | None = None
    ) -> None:
        self.rule, self.factor, self.fallback_scale, self.cap = rule, float(factor), scale, cap
        self.value = self._capped(float(scale))
        self.set = rule == "fixed"  # first_episode / null_reference: not yet computed
        self.fell_back = False

    def _capped(self, value: float) -> float:
        return value if self.cap is None else min(value, float(self.cap))

    def from_return(self, reference_return: float, what: str) -> float:
        """Set ``scale = factor / |reference_return|`` (capped); a degenerate return
        (``|R| <= 1e-8``) keeps the fallback scale, warns and marks ``fell_back``."""
        total = abs(float(reference_return))
        if total <= DEGENERATE_RETURN or not math.isfinite(total):
            warnings.warn(
                f"reward scale rule {self.rule}: the {what} has |return| {total:.3g} <= "
                f"{DEGENERATE_RETURN:g}; keeping the fallback scale {self.fallback_scale}",
                RuntimeWarning,
                stacklevel=2,
            )
            self.value, self.fell_back = self._capped(float(self.fallback_scale)), True
        else:
            self.value, self.fell_back = self._capped(self.factor / total), False
        self.set = True
        return self.value

    def observe_first_episode(self, raw_return: float) -> None:
        """``first_episode``: the first relabelled episode's unscaled return sets the scale."""
        if self.rule == "first_episode" and not self.set:
            self.from_return(raw_return, "first episode")

    @property
    def needs_reference(self) -> bool:
        return self.rule == "null_reference"

    def state_dict(self) -> dict:
        return {"scale": self.value, "scale_set": self.set, "scale_fell_back": self.fell_back}

    def load_state_dict(self, state: dict) -> None:
        self.value = float(state["scale"])
        self.set = bool(state["scale_set"])
        self.fell_back = bool(state.get("scale_fell_back", False))
