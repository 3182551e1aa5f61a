"""The scripts' own keys (a run config's top level), one home each: a typed field with its
default, doc and bound.

Each script's YAML (``cfgs/train_rot.yaml``, ``pretrain_bc.yaml``, ``collect_demos.yaml``,
``eval.yaml``, ``minari.yaml``) starts from its node below as its Hydra schema
(:func:`rot.schemas.register_configs`), so a top-level key exists, has its type and its default
here and nowhere else; the YAML keeps only its interpolations (``num_train_frames:
${task.num_train_frames}``). :func:`rot.config_check.check_config` checks a config by these
fields. A new run setting is one field below; a key a method preset or a sweep misspells
fails when the config is composed.

The nodes add the config groups each script composes (``suite``, ``task``, ``agent``, ...): their
settings are their own classes' (``rot/agents/settings.py``, ``rot/envs/suites.py``, ...).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

from omegaconf import MISSING

from rot.envs.base import OBS_TYPES
from rot.settings import (
    Names,
    Number,
    OneOf,
    Pattern,
    Settings,
    check_at_most,
    integer,
    positive,
    setting,
)

_BOOL = OneOf((True, False))
DEVICE = Pattern(
    re.compile(r"^(auto|cpu|mps|cuda(:\d+)?)$"), "auto, cpu, cuda, cuda:<index> or mps"
)
_DEBUG = "true: a user error raises with its traceback (default: one line)"
_DEMO_DIR = "demos live in <demo_dir>/<suite>/<task>/demos.npz (relative: the repository root)"
_DEMO_PATH = "a demo file instead of <demo_dir>/<suite>/<task>/demos.npz"


@dataclass
class SlurmResources:
    """One SLURM job's resources (``hydra/launcher=slurm`` reads them by the run's obs_type)."""

    cpus_per_task: int = 1
    gpus_per_node: int = 0
    mem_gb: int = 4


@dataclass
class SlurmSettings:
    """``hydra/launcher=slurm``'s per-job resources by obs_type, and its limits
    (``cfgs/hydra/launcher/slurm.yaml``, docs/cluster.md)."""

    features: SlurmResources = field(default_factory=SlurmResources)  # small MLPs: one core
    pixels: SlurmResources = field(  # CNN updates and rendering
        default_factory=lambda: SlurmResources(cpus_per_task=4, gpus_per_node=1, mem_gb=32)
    )
    timeout_min: int = 1440  # a job is killed after this; rerun the sweep to resume it
    array_parallelism: int = 256  # at most this many of a sweep's jobs at once (the array's %)


@dataclass
class RunSettings(Settings):
    """The keys pretrain_bc and train_rot share (``cfgs/common.yaml`` sets the interpolations)."""

    seed: int = setting(1, "the run's seed: networks, replay, exploration, env", integer())
    device: str = setting(
        "auto", "auto (cuda if available, else cpu), cpu, cuda[:i] or mps", DEVICE
    )
    obs_type: str = setting("features", "what the agent sees: features or pixels", OneOf(OBS_TYPES))
    num_demos: int = setting(1, "expert demos to imitate (the first this-many)", integer(1))
    demo_dir: str = setting("expert_demos", _DEMO_DIR)
    demo_path: str | None = setting(None, _DEMO_PATH)
    cache_dir: str | None = setting(
        None,
        "demo pixels rendered from states; null: $ROT_CACHE_DIR, $XDG_CACHE_HOME/rot or "
        "~/.cache/rot",
    )
    weights_dir: str = setting("weights", "where BC checkpoints and trained experts are kept")
    bc_checkpoint: str | None = setting(
        None, "the BC checkpoint; null: <weights_dir>/<suite>_<obs_type>/<task>/seed<seed>/bc.pt"
    )
    eval_seed_offset: int = setting(
        1000, "eval env seed = seed + this (a run's eval episodes are fixed)", integer()
    )
    eval_variation_seed: int | None = setting(
        None,
        "null: evaluate on the run's task variations (MT1); an int: a held-out set",
        integer(nullable=True),
    )
    num_eval_episodes: int = setting(
        10, "episodes per eval (fixed: the same ones each time)", integer(1)
    )
    final_eval_episodes: int | None = setting(
        None,
        "train_rot's last eval; null: num_eval_episodes, as every other eval",
        integer(1, nullable=True),
    )
    save_video: bool = setting(False, "an mp4 of each eval's first episode", _BOOL)
    use_tensorboard: bool = setting(True, "tensorboard events beside the CSV logs", _BOOL)
    batch_size: int = setting(256, "replay (and BC) batch size (Walker: 512, paper)", integer(1))
    debug: bool = setting(False, _DEBUG, _BOOL)
    tune_malloc: bool = setting(
        True, "glibc keeps freed memory for reuse (benchmarks/perf/update_step.py)", _BOOL
    )
    slurm: SlurmSettings = dataclasses.field(
        default_factory=SlurmSettings,
        metadata={"doc": "hydra/launcher=slurm's per-job resources by obs_type, and its limits"},
    )

    prefix: ClassVar[str] = ""


@dataclass
class BCRunSettings(RunSettings):
    """``scripts/pretrain_bc.py``: phase 1, behaviour cloning on the demos."""

    bc_steps: int = setting(2000, "BC gradient steps", integer(1))
    eval_every_steps: int = setting(
        1000, "an eval every this many steps (and at the end)", integer(1)
    )
    log_every_steps: int = setting(100, "a log line every this many steps", integer(1))


@dataclass
class TrainSettings(RunSettings):
    """``scripts/train_rot.py``: phase 2, ROT finetuning (paper Algorithm 1; Table 1's values)."""

    load_bc: bool = setting(
        True, "start from the BC checkpoint (ROT, BC+OT); false: from scratch", _BOOL
    )
    num_train_frames: int = setting(
        MISSING, "env frames to train for (the YAML: the task's, the paper's budget)", integer(1)
    )
    num_seed_frames: int = setting(
        12000, "no updates before this (the BC policy acts, with exploration noise)", integer(0)
    )
    critic_warmup_frames: int = setting(
        0, "critic-only updates over the last this-many seed frames", integer(0)
    )
    agent_update_every_steps: int = setting(
        2, "an update is due every this many agent steps", integer(1)
    )
    update_repeat: int = setting(
        1,
        "updates each time one is due (update-to-data ratio: this / agent_update_every_steps); "
        "each is a whole update, critic, actor and target, on fresh batches",
        integer(1),
    )
    expert_batch_size: int = setting(
        256, "expert (obs, action) pairs per BC term (the YAML: batch_size)", integer(1)
    )
    eval_every_frames: int = setting(5000, "an eval every this many frames", integer(1))
    num_eval_episodes: int = setting(
        50,
        "episodes per eval: the same fixed ones each time, flat until the first update",
        integer(1),
    )
    dense_eval_every_frames: int = setting(
        0,
        "> 0: also an eval every this many frames for dense_eval_frames after the seed frames",
        integer(0),
    )
    dense_eval_frames: int = setting(
        8000, "how long the dense evals last after the seed frames", integer(0)
    )
    early_stop_threshold: float | None = setting(
        None,
        "stop once early_stop_evals evals in a row reach this (null: never)",
        Number(nullable=True),
    )
    early_stop_metric: str = setting(
        "eval/success_rate",
        "the metric early stopping reads",
        Pattern(re.compile(r"^eval/\w+$"), "an eval metric, eval/<name>"),
    )
    early_stop_evals: int = setting(
        3, "consecutive evals at the threshold (the first: frames to target)", integer(1)
    )
    save_every_frames: int = setting(
        10000, "a resumable checkpoint every this many frames", integer(1)
    )
    log_every_frames: int = setting(2000, "a train log line every this many frames", integer(1))
    trace_updates: int = setting(
        0, "> 0: every metric of the first this-many updates in trace.csv", integer(0)
    )
    replay_buffer_size: int = setting(150000, "replay capacity in transitions", integer(1))
    resume: Any = setting(
        "auto",
        "auto: continue from a checkpoint in hydra.run.dir; true: also the newest earlier run of "
        "this method/seed beside it; false: never (a used run dir is refused)",
        OneOf((True, False, "auto")),
    )
    keep_episodes: bool = setting(True, "replay episodes on disk, so resume is exact", _BOOL)
    nstep: int = setting(3, "the n-step return's n (the YAML: the task's; Walker 1)", integer(1))
    discount: float = setting(
        0.99,
        "the n-step discount (discount_schedule=ads sets its own)",
        Number(low=0.0, high=1.0, open_low=True),
    )
    pretrain_missing_bc: bool = setting(
        False,
        "multirun: pretrain the BC checkpoints the jobs need first (BC keys: +bc_steps=500)",
        _BOOL,
    )
    expert_path: str | None = setting(
        None, "scripts/train_expert.py: where the trained expert goes (collect_demos reads it)"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        check_at_most(self, "critic_warmup_frames", "num_seed_frames")


CHECK_POLICIES = ("bc", "agent", "bc_noise", "random", "expert", "demo_replay", "demos")
"""``scripts/check_reward.py``'s policies (``bc``, the reference of every comparison, first)."""


@dataclass
class RewardCheckSettings(TrainSettings):
    """``scripts/check_reward.py``: a run's reward at its start, on a few policies' episodes."""

    check_episodes: int = setting(
        20, "episodes per policy (every policy on the same fixed eval episodes)", integer(1)
    )
    check_noise: float = setting(
        0.3, "the bc_noise policy: the std of the Gaussian added to BC's mean action", positive()
    )
    check_policies: tuple[str, ...] = setting(
        CHECK_POLICIES,
        "the policies to play and score (rot/training/reward_check.py); agent only with "
        "check_from, expert and demos only where the suite and demos allow",
        Names(CHECK_POLICIES, required=("bc",)),
    )
    check_from: str | None = setting(
        None,
        "a train_rot checkpoint (<run>/checkpoints/last or /<frame>) of a run with these keys: "
        "score with its reward as at that frame (refreshed target features) and play its agent "
        "as the agent policy; null: ROT's start",
    )


@dataclass
class CollectSettings(Settings):
    """``scripts/collect_demos.py``: expert demos, states always (pixels rendered from them)."""

    num_demos: int = setting(10, "demos to collect", integer(1))
    seed: int = setting(0, "episode i is collected with env seed (seed + i)", integer())
    max_attempts: int = setting(100, "episodes tried before giving up", integer(1))
    expert: str = setting(
        "scripted", "scripted, trained (the train_expert default path) or an expert.pt path"
    )
    min_return: float | None = setting(
        None,
        "keep only demos with at least this return (DMC: the expert's quality)",
        Number(nullable=True),
    )
    weights_dir: str = setting("weights", "where trained experts are kept")
    expert_path: str = setting(MISSING, "expert=trained: the trained expert")
    record_pixels: bool = setting(
        False, "also store pixels (they are rendered from states on use)", _BOOL
    )
    demo_dir: str = setting("expert_demos", _DEMO_DIR)
    demo_path: str | None = setting(None, _DEMO_PATH)
    debug: bool = setting(False, _DEBUG, _BOOL)

    prefix: ClassVar[str] = ""


@dataclass
class EvalSettings(Settings):
    """``scripts/eval.py``: a checkpoint's policy on fresh episodes."""

    checkpoint: str = setting(
        MISSING, "what to evaluate: a bc.pt, or a run's checkpoints/<frame> or checkpoints/last"
    )
    num_eval_episodes: int = setting(20, "episodes to play", integer(1))
    device: str = setting("auto", "auto, cpu, cuda[:i] or mps", DEVICE)
    seed: int | None = setting(
        None,
        "the eval env seed; null: the checkpoint's (seed + eval_seed_offset)",
        integer(nullable=True),
    )
    save_video: bool = setting(False, "an mp4 of the first episode", _BOOL)
    debug: bool = setting(False, _DEBUG, _BOOL)

    prefix: ClassVar[str] = ""


@dataclass
class MinariSettings(Settings):
    """``scripts/import_minari.py`` and ``export_minari.py``: demos in and out of Minari."""

    dataset: str = setting(MISSING, "import: a local dataset id or path; export: the new id")
    demo_dir: str = setting("expert_demos", _DEMO_DIR)
    demo_path: str | None = setting(None, _DEMO_PATH + " (import writes it, export reads it)")
    overwrite: bool = setting(
        False, "import: replace a demo file that exists (else refused)", _BOOL
    )
    debug: bool = setting(False, _DEBUG, _BOOL)

    prefix: ClassVar[str] = ""


SCRIPTS: dict[str, type[Settings]] = {
    "train_rot": TrainSettings,
    "pretrain_bc": BCRunSettings,
    "collect_demos": CollectSettings,
    "eval": EvalSettings,
    "minari": MinariSettings,
    "check_reward": RewardCheckSettings,
}
"""Each script's settings, by its config name."""


# The Hydra schemas: each script's settings and a field for each config group it composes (the
# group's own settings class checks it). Module-level classes, so a config pickles (submitit).


@dataclass
class _Components:
    suite: Any = None
    task: Any = None


@dataclass
class TrainNode(TrainSettings, _Components):
    """The schema of ``cfgs/train_rot.yaml`` (and ``train_expert.yaml``, which extends it)."""

    agent: Any = None
    rewarder: Any = None
    regularizer: Any = None
    discount_schedule: Any = None


@dataclass
class RewardCheckNode(RewardCheckSettings, TrainNode):
    """The schema of ``cfgs/check_reward.yaml`` (which extends ``train_rot.yaml``)."""


@dataclass
class BCNode(BCRunSettings, _Components):
    """The schema of ``cfgs/pretrain_bc.yaml``."""

    agent: Any = None


@dataclass
class CollectNode(CollectSettings, _Components):
    """The schema of ``cfgs/collect_demos.yaml``."""


@dataclass
class MinariNode(MinariSettings, _Components):
    """The schema of ``cfgs/minari.yaml``."""


NODES: dict[str, type] = {
    "train_rot": TrainNode,
    "pretrain_bc": BCNode,
    "collect_demos": CollectNode,
    "eval": EvalSettings,
    "minari": MinariNode,
    "check_reward": RewardCheckNode,
}
"""Each script's Hydra schema, ``<script>_schema`` (:func:`rot.schemas.register_configs`)."""
