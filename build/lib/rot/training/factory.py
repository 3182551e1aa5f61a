"""Builders that turn a resolved config into the run's pieces (env, demos, agent, rewarder,
discount schedule)."""

from __future__ import annotations

from pathlib import Path

from hydra.utils import get_class, instantiate
from omegaconf import DictConfig

from rot import paths
from rot.agents import DDPGAgent
from rot.agents.ddpg import acts_through_bc
from rot.agents.regularizers import BCRegularizer, NoRegularizer
from rot.data.demo_frames import with_frames
from rot.data.demos import DemoError, Demos, load_demos
from rot.envs import Env, make_env
from rot.errors import CheckpointError, ConfigError, MissingFileError
from rot.obs_spec import ObsSpec
from rot.rewarders.base import Rewarder, RewarderContext
from rot.rewarders.ot import ClosestDemoRewarder
from rot.training import checkpoint
from rot.training.discount_schedules import ConstantDiscount, ProgressDiscount


def make_train_eval_envs(cfg: DictConfig, record_eval_pixels: bool = False) -> tuple[Env, Env]:
    """Training env (seed ``cfg.seed``) and the eval env of :func:`make_eval_env`."""
    train_env = make_env(cfg.suite, cfg.task, cfg.obs_type, seed=cfg.seed)
    return train_env, make_eval_env(cfg, record_pixels=record_eval_pixels)


def make_eval_env(cfg: DictConfig, seed: int | None = None, record_pixels: bool = False) -> Env:
    """The eval env of a run: seed ``cfg.seed + cfg.eval_seed_offset`` unless ``seed`` is given.

    It draws from the run's own set of task variations (``cfg.seed``), as Meta-World's MT1
    evaluates on its training tasks; ``cfg.eval_variation_seed`` evaluates on another set
    (held-out variations).
    """
    variation = cfg.get("eval_variation_seed")
    return make_env(
        cfg.suite,
        cfg.task,
        cfg.obs_type,
        seed=cfg.seed + cfg.eval_seed_offset if seed is None else seed,
        record_pixels=record_pixels,
        variation_seed=cfg.seed if variation is None else variation,
    )


def load_task_demos(cfg: DictConfig, env: Env) -> Demos:
    """The first ``cfg.num_demos`` demos of the task, checked against the env's shapes."""
    spec = env.obs_spec
    demos = load_demos(
        paths.demo_file(cfg),
        num_demos=cfg.num_demos,
        suite=cfg.suite.name,
        task=cfg.task.name,
        require_pixels=spec.is_pixels,
    )
    where = paths.demo_file(cfg)
    if demos.actions.shape[-1] != env.action_shape[0]:
        raise DemoError(
            f"{where}: action dim {demos.actions.shape[-1]} != env's {env.action_shape}"
        )
    if spec.is_pixels:
        demos = with_frames(demos, cfg.suite, cfg.task, cfg.get("cache_dir"))
        size = spec.frame_shape[1:]
        assert demos.pixels is not None  # with_frames rendered them
        if tuple(demos.pixels.shape[-2:]) != size:
            raise DemoError(
                f"{where}: demo frames are {demos.pixels.shape[-2:]}, suite needs {size}"
            )
    if demos.features.shape[-1] != env.suite_env.features_dim:
        raise DemoError(
            f"{where}: features dim {demos.features.shape[-1]} != env's "
            f"{env.suite_env.features_dim}"
        )
    return demos


def make_regularizer(cfg: DictConfig) -> BCRegularizer | NoRegularizer:
    """The actor loss's BC term (``cfg.regularizer``); none for configs without one (BC
    pretraining, and checkpoints saved before the regularizer became a config group)."""
    if cfg.get("regularizer") is None:
        return NoRegularizer()
    return instantiate(cfg.regularizer, _convert_="all")


def make_agent(cfg: DictConfig, env: Env, device) -> DDPGAgent:
    if "bc" in cfg.agent:
        raise CheckpointError(
            "this config has agent.bc, from before the BC term moved to cfgs/regularizer; "
            "it is no longer read: retrain, or move agent.bc to regularizer=qfilter keys"
        )
    # the run's objects go to the partial's call: instantiate would turn the ObsSpec into a dict
    build = instantiate(cfg.agent, _partial_=True, _convert_="all")
    return build(
        obs_spec=env.obs_spec,
        action_shape=env.action_shape,
        device=device,
        regularizer=make_regularizer(cfg),
    )


def bc_checkpoint_file(cfg: DictConfig) -> Path:
    if cfg.get("bc_checkpoint"):
        return paths.resolve(cfg.bc_checkpoint)
    return paths.bc_checkpoint_path(
        cfg.weights_dir, cfg.suite.name, cfg.task.name, cfg.obs_type, cfg.seed
    )


def needs_bc_checkpoint(cfg: DictConfig) -> bool:
    """BC initialization (``load_bc``), the regularizer's reference policy (the soft Q-filter,
    a pull toward the BC policy) or an agent acting through it (IBRL, the residual) needs one."""
    agent = cfg.get("agent") or {}
    through_bc = acts_through_bc(
        agent.get("residual_scale", 0.0),
        agent.get("ibrl_act", "none"),
        agent.get("ibrl_bootstrap", "none"),
    )
    return bool(cfg.load_bc or make_regularizer(cfg).needs_reference_policy or through_bc)


def load_bc_into(agent: DDPGAgent, cfg: DictConfig) -> Path:
    """Load the BC checkpoint for this suite/task/obs_type/seed: always as the frozen reference
    policy, and as the starting encoder + actor when ``cfg.load_bc``."""
    path = bc_checkpoint_file(cfg)
    if not path.is_file():
        why = "load_bc=true"
        if not cfg.load_bc and agent.needs_bc_policy:
            why = "IBRL selection or the residual (agent.ibrl_*, agent.residual_scale)"
        elif not cfg.load_bc:
            why = f"the {type(make_regularizer(cfg)).__name__} regularizer (regularizer=)"
        raise MissingFileError(
            f"{why} needs the BC policy but there is no BC checkpoint at {path}. "
            f"Create it with:\n"
            f"  python scripts/pretrain_bc.py suite={cfg.suite.name} task={cfg.task.name} "
            f"obs_type={cfg.obs_type} num_demos={cfg.num_demos} seed={cfg.seed}\n"
            f"or pass bc_checkpoint=<path>."
        )
    state = checkpoint.load(path)
    expect = {k: v for k, v in checkpoint.meta(cfg, agent).items() if k != "seed"}
    checkpoint.check_meta(state, expect, f"BC checkpoint {path}")
    try:
        agent.load_bc(state["agent"], init=bool(cfg.load_bc))
    except RuntimeError as e:  # shape mismatch (e.g. another hidden_dim)
        raise CheckpointError(
            f"BC checkpoint {path} does not fit this agent's networks: {e}"
        ) from e
    return path


def needs_demos(cfg: DictConfig) -> bool:
    """Demos are needed for a demo-based reward (OT, DAC), BC init or a BC term."""
    uses = getattr(get_class(cfg.rewarder._target_), "uses_demos", True)
    return bool(uses or cfg.load_bc or make_regularizer(cfg).active)


def make_rewarder(
    cfg: DictConfig, demos: Demos | None, agent: DDPGAgent, obs_spec: ObsSpec, device
) -> Rewarder:
    """The ``cfg.rewarder`` class, built from its ``_target_`` with its settings and the run's
    context (demos, the agent's feature processor, the observations: ``rot/rewarders/base.py``)."""
    cls = get_class(cfg.rewarder._target_)
    if not (isinstance(cls, type) and issubclass(cls, Rewarder)):
        raise ConfigError(f"rewarder._target_={cfg.rewarder._target_} is not a rot Rewarder")
    context = RewarderContext(
        demo_obs=None if demos is None else demos.observations(obs_spec),
        feature_processor=agent.feature_processor(),
        obs_spec=obs_spec,
        device=device,
        action_dim=agent.action_shape[0],
    )
    build = instantiate(cfg.rewarder, _partial_=True, _convert_="all")
    return build(context)


def make_discount_schedule(
    cfg: DictConfig, rewarder: Rewarder
) -> ConstantDiscount | ProgressDiscount:
    """``cfg.discount_schedule`` (``rot/training/discount_schedules.py``), built from its
    ``_target_`` with
    the run's ``discount`` and the demos' length in the rewarder's trajectories (ADS measures
    progress along them; None for a rewarder that matches none). A config without one (a
    checkpoint's from before the schedules) is ``constant``."""
    spec = cfg.get("discount_schedule")
    if spec is None:
        return ConstantDiscount(cfg.discount)
    horizon = rewarder.demo_obs.shape[1] if isinstance(rewarder, ClosestDemoRewarder) else None
    build = instantiate(spec, _partial_=True, _convert_="all")
    return build(discount=cfg.discount, horizon=horizon)
