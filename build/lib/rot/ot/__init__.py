"""Optimal transport: the costs, the entropic plan and the OT reward (paper Eq. 2-4).

``core.py`` holds the functions the rewarders call (re-exported here: ``from rot import ot``,
``ot.sinkhorn_rewards``); ``torch_sinkhorn.py`` the log-domain Sinkhorn written as the equations
(what a GPU runs); ``cpu_sinkhorn.py`` the tuned CPU kernel of the same iterates.
"""

from rot.ot.core import (
    band_mask,
    check_sinkhorn_args,
    context_cost,
    cosine_cost,
    euclidean_cost,
    greedy_coupling_costs,
    ot_rewards,
    sinkhorn,
    sinkhorn_potentials,
    sinkhorn_rewards,
)

__all__ = [
    "band_mask",
    "check_sinkhorn_args",
    "context_cost",
    "cosine_cost",
    "euclidean_cost",
    "greedy_coupling_costs",
    "ot_rewards",
    "sinkhorn",
    "sinkhorn_potentials",
    "sinkhorn_rewards",
]
