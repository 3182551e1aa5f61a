"""Config composition for every script and task; unknown choices fail clearly."""

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import MissingConfigException
from omegaconf import OmegaConf

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")
TASKS = sorted(p.stem for p in Path(CFGS, "task").glob("*.yaml"))


def _compose(name, overrides=()):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose(config_name=name, overrides=list(overrides))


def _suite_of(task):
    import yaml

    return yaml.safe_load(Path(CFGS, "task", f"{task}.yaml").read_text())["suite"]


PAPER_METAWORLD = (  # the paper's seven Meta-World tasks: its episode lengths (Appendix D)
    "bin_picking",
    "button_press_topdown",
    "door_open",
    "door_unlock",
    "drawer_close",
    "drawer_open",
    "hammer",
)
# suite: (physics steps per episode, the paper's frame budget, action repeat)
SUITE_FACTS = {
    "metaworld": (125, 1_000_000, 2),
    "dmc": (1000, 2_000_000, 2),
    "fetch": (50, 1_500_000, 2),
    "particle": (60, 20_000, 1),
}
GYMNASIUM_FACTS = {  # task: (physics steps per episode, frame budget); action repeat 1
    "hopper": (1000, 1_000_000),
    "point_maze": (300, 500_000),
    "reacher": (50, 100_000),
    "gymnasium": (None, 1_000_000),  # any env id: the spec's episode length
}


@pytest.mark.parametrize("task", TASKS)
def test_train_config_per_task(task):
    suite = _suite_of(task)
    any_env = ["task.env_id=Hopper-v5"] if task == "gymnasium" else []
    cfg = _compose("train_rot", [f"suite={suite}", f"task={task}", *any_env])
    assert cfg.task.name == ("Hopper-v5" if any_env else task)
    assert cfg.task.suite == cfg.suite.name == suite
    # paper Table 1 defaults
    assert cfg.agent.lr == 1e-4 and cfg.agent.hidden_dim == 1024 and cfg.agent.feature_dim == 50
    assert cfg.agent.critic_target_tau == 0.01 and cfg.agent.stddev_schedule == 0.1
    assert cfg.agent.num_expl_steps == 0 and cfg.agent.stddev_clip == 0.3
    walker = task.startswith("walker_")  # the paper's exception: batch 512, 1-step returns
    assert (cfg.nstep, cfg.batch_size) == ((1, 512) if walker else (3, 256))
    assert cfg.discount == 0.99 and cfg.expert_batch_size == cfg.batch_size
    assert cfg.num_seed_frames == 12000 and cfg.agent_update_every_steps == 2
    assert cfg.replay_buffer_size == 150000
    assert cfg.rewarder.epsilon == 0.01 and cfg.rewarder.num_iters == 100
    # the null-reference scale's c: 10, on DMC's 500-step episodes 25 (RESULTS 7.11)
    assert cfg.rewarder.scale_factor == (25 if suite == "dmc" else 10)
    assert cfg.rewarder.target_update_frames == 20000
    assert cfg.regularizer.alpha == 0.03 and cfg.regularizer._target_.endswith("QFilter")
    if suite == "gymnasium":
        frames, budget, repeat = (*GYMNASIUM_FACTS[task], 1)
    else:
        frames, budget, repeat = SUITE_FACTS[suite]
    if suite == "metaworld" and task not in PAPER_METAWORLD:  # from the scripted expert
        assert cfg.task.episode_frames in (125, 150, 175, 200, 250, 300, 400, 500)
    else:
        assert cfg.task.episode_frames == (175 if task == "bin_picking" else frames)
    assert cfg.num_train_frames == budget and cfg.suite.action_repeat == repeat
    assert cfg.suite.frame_stack == 3 and cfg.suite.img_size == 84
    if suite == "dmc":
        assert cfg.task.camera == (2 if task == "quadruped_run" else 0)


def test_the_fixed_schedule_is_the_same_on_every_task():
    """The preset's schedule comes from cfgs/regularizer/linear.yaml, which no task file
    overrides: composed once per suite, and every task file read for a regularizer key."""
    import yaml

    for task in TASKS:
        assert "regularizer" not in yaml.safe_load(Path(CFGS, "task", f"{task}.yaml").read_text())
    for task in {_suite_of(t): t for t in TASKS}.values():
        linear = _compose("train_rot", [f"suite={_suite_of(task)}", f"task={task}",
                                        "method=fixed_schedule"])  # fmt: skip
        assert linear.regularizer.schedule == "linear(1.0,0.1,20000)"


def test_task_and_suite_must_match():
    from rot.envs import make_env

    cfg = _compose("train_rot", ["task=cartpole_swingup"])  # suite left at metaworld
    with pytest.raises(ValueError, match="pass suite=dmc task=cartpole_swingup"):
        make_env(cfg.suite, cfg.task, "features", seed=0)


def test_the_regularizer_is_a_config_group():
    from rot.agents.regularizers import FixedWeight, LinearSchedule, NoRegularizer, QFilter
    from rot.training import factory

    kinds = {"none": NoRegularizer, "qfilter": QFilter, "linear": LinearSchedule}
    kinds["fixed"] = FixedWeight
    for choice, cls in kinds.items():
        reg = factory.make_regularizer(_compose("train_rot", [f"regularizer={choice}"]))
        assert type(reg) is cls
    # the shared keys reach every BC term; a weighting's own keys only its own
    reg = factory.make_regularizer(
        _compose("train_rot", ["regularizer=linear", "regularizer.alpha=0.5"])
    )
    assert reg.settings.alpha == 0.5 and reg.settings.schedule == "linear(1.0,0.1,20000)"
    with pytest.raises(Exception, match="margin"):
        _compose("train_rot", ["regularizer=linear", "regularizer.margin=0.1"])


def test_other_scripts_compose():
    bc = _compose("pretrain_bc", ["task=hammer", "bc_steps=7"])
    assert (bc.task.name, bc.suite.name, bc.bc_steps) == ("hammer", "metaworld", 7)
    assert bc.agent._target_ == "rot.agents.DDPGAgent" and bc.agent.hidden_dim == 1024
    collect = _compose("collect_demos", ["suite=dmc", "task=cartpole_swingup", "num_demos=3"])
    assert (collect.suite.name, collect.task.name, collect.num_demos) == (
        "dmc",
        "cartpole_swingup",
        3,
    )
    assert collect.expert_path == "weights/experts/dmc_cartpole_swingup/expert.pt"
    ev = _compose("eval", ["checkpoint=x"])
    assert (ev.checkpoint, ev.num_eval_episodes, ev.save_video) == ("x", 20, False)
    with pytest.raises(Exception, match="checkpoint"):  # required: ??? is missing
        _ = _compose("eval").checkpoint


def test_unknown_task_or_rewarder():
    with pytest.raises(MissingConfigException, match="task"):
        _compose("train_rot", ["task=flip_pancake"])
    with pytest.raises(MissingConfigException, match="rewarder"):
        _compose("train_rot", ["rewarder=gail"])


# DrQ-v2's exploration per task, as the 2022 code's easy/medium task files (cfgs/task)
EASY_DRQ = {"cartpole_swingup", "finger_spin", "walker_stand", "walker_walk", "hopper_stand"}


@pytest.mark.parametrize("task", TASKS)
def test_drqv2_exploration_schedule_per_task(task):
    suite = _suite_of(task)
    cfg = _compose("train_rot", [f"suite={suite}", f"task={task}", "method=drqv2"])
    steps = 100000 if task in EASY_DRQ | {"fetch_reach", "reacher"} else 500000
    assert cfg.agent.stddev_schedule == f"linear(1.0,0.1,{steps})"
    # ROT's own exploration stays 0.1 on every task: test_train_config_per_task


def test_handoff_keys_and_their_defaults():
    cfg = _compose("train_rot")
    assert cfg.rewarder.scale_rule == "null_reference" and cfg.rewarder.scale_cap is None
    assert cfg.regularizer.policy_reg == 0.0 and cfg.agent.normalize_q is False
    assert cfg.regularizer.schedule_clock == "first_update" and cfg.trace_updates == 0


def test_a_checkpoint_config_from_before_the_regularizer_group_is_refused_in_one_line():
    # checkpoints keep their run's config; eval.py rebuilds the agent from it. The agent.bc
    # shim is gone (no shipped file needs it): such a config gets a clear error, not a TypeError.
    from omegaconf import OmegaConf

    from rot.envs import make_env
    from rot.errors import CheckpointError
    from rot.training import factory

    cfg = OmegaConf.to_container(_compose("train_rot", ["agent.hidden_dim=32"]), resolve=True)
    del cfg["regularizer"]
    cfg["agent"]["bc"] = {"regularize": True, "weight_type": "qfilter", "alpha": 0.03}
    cfg = OmegaConf.create(cfg)
    env = make_env(cfg.suite, cfg.task, "features", seed=0)
    try:
        with pytest.raises(CheckpointError, match="agent.bc"):
            factory.make_agent(cfg, env, "cpu")
    finally:
        env.close()


def test_agent_settings_have_one_home_with_a_doc_and_a_bound():
    # cfgs/agent/ddpg.yaml holds no value of its own: the composed agent is AgentSettings' defaults
    import dataclasses

    from rot.agents.settings import AgentSettings
    from rot.settings import docs, rules

    agent = OmegaConf.to_container(_compose("train_rot", ["~method"]).agent, resolve=True)
    assert agent.pop("_target_") == "rot.agents.DDPGAgent"
    assert agent == dataclasses.asdict(AgentSettings())
    assert all(len(doc) > 10 for doc in docs(AgentSettings).values())
    assert set(rules(AgentSettings, "agent")) == {f"agent.{k}" for k in agent}


def test_agent_settings_are_checked_once_in_one_format():
    from rot.agents import DDPGAgent
    from rot.agents.settings import AgentSettings
    from rot.errors import ConfigError
    from rot.obs_spec import ObsSpec

    with pytest.raises(ConfigError, match=r"^agent.hidden_dim must be an integer >= 1, got 0$"):
        AgentSettings.of(hidden_dim=0)
    with pytest.raises(ConfigError, match=r"unknown agent setting\(s\) \['hiden_dim'\]; known"):
        DDPGAgent(ObsSpec.features(3), (2,), "cpu", hiden_dim=8)
    base = AgentSettings.of(hidden_dim=16, feature_dim=4)
    agent = DDPGAgent(ObsSpec.features(3), (2,), "cpu", settings=base, num_critics=4)
    assert agent.settings == AgentSettings.of(base, num_critics=4)
    assert agent.actor.policy[0].out_features == 16 and agent.critic.num_q == 4


@pytest.mark.parametrize("name", ["qfilter", "linear", "fixed"])
def test_regularizer_settings_have_one_home_with_a_doc_and_a_bound(name):
    # cfgs/regularizer/<name>.yaml holds no value of its own: its schema's defaults are the config
    import dataclasses

    from hydra.utils import get_class

    from rot.agents.regularizers import SCHEMAS
    from rot.settings import docs, rules
    from rot.training import factory

    node = OmegaConf.to_container(
        _compose("train_rot", ["~method", f"regularizer={name}"]).regularizer
    )
    settings_class = get_class(node.pop("_target_")).settings_class
    assert SCHEMAS[name].__mro__[1] is settings_class
    assert node == dataclasses.asdict(settings_class())
    assert all(len(doc) > 10 for doc in docs(settings_class).values())
    assert set(rules(settings_class, "regularizer")) == {f"regularizer.{k}" for k in node}
    reg = factory.make_regularizer(_compose("train_rot", [f"regularizer={name}"]))
    assert reg.settings == settings_class()


def test_regularizer_settings_are_checked_once_in_one_format():
    from rot.agents.regularizers import QFilter, QFilterSettings
    from rot.config_check import check_config
    from rot.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^regularizer.sigma must be a number > 0, got 0.0$"):
        QFilter(sigma=0.0)
    with pytest.raises(ConfigError, match=r"unknown regularizer setting\(s\) \['schedule'\]"):
        QFilter(schedule="linear(1,0,10)")  # linear's key, not the Q-filter's
    base = QFilterSettings.of(alpha=0.5)
    assert QFilter(base, margin=0.2).settings == QFilterSettings(alpha=0.5, margin=0.2)
    cfg = _compose("train_rot", ["regularizer.spread=-1"])  # the YAML's value, checked at start
    with pytest.raises(ConfigError, match=r"^regularizer.spread must be a number >= 0, got -1"):
        check_config(cfg, "train_rot")


@pytest.mark.parametrize(
    "name",
    [
        "sinkhorn_cosine",
        "sinkhorn_euclidean",
        "cosine",
        "euclidean",
        "pwil",
        "dac",
        "otr",
        "temporal_ot",
    ],
)
def test_rewarder_settings_have_one_home_with_a_doc_and_a_bound(name):
    # a rewarder's YAML sets only what differs from its class's settings (and the interpolations)
    import dataclasses

    from hydra.utils import get_class

    from rot.settings import docs, rules

    node = OmegaConf.to_container(_compose("train_rot", ["~method", f"rewarder={name}"]).rewarder)
    settings_class = get_class(node.pop("_target_")).settings_class
    defaults = dataclasses.asdict(settings_class())
    assert set(node) == set(defaults)
    assert all(len(doc) > 10 for doc in docs(settings_class).values())
    assert set(rules(settings_class, "rewarder")) == {f"rewarder.{k}" for k in node}
    differ = {k for k in node if node[k] != defaults[k]}
    allowed = {"cost", "scale_factor", "hidden_dim", "lr", "augmentation_pad"}
    allowed |= {"otr": {"squash"}, "temporal_ot": {"mask_k", "context_window"}}.get(name, set())
    assert differ <= allowed, differ


def test_rewarder_settings_are_checked_once_in_one_format():
    import numpy as np
    from torch import nn

    from rot.config_check import check_config
    from rot.errors import ConfigError
    from rot.obs_spec import ObsSpec
    from rot.rewarders import OTRewarder, RewarderContext
    from rot.rewarders.ot import OTSettings

    context = RewarderContext(
        np.zeros((1, 5, 3), np.float32), nn.Identity(), ObsSpec.features(3), "cpu"
    )
    with pytest.raises(ConfigError, match=r"^rewarder.num_iters must be an integer >= 1, got 0$"):
        OTRewarder(context, num_iters=0)
    with pytest.raises(ConfigError, match=r"unknown rewarder setting\(s\) \['alpha'\]"):
        OTRewarder(context, alpha=5.0)  # PWIL's key, not OT's
    base = OTSettings.of(epsilon=0.05)
    assert OTRewarder(context, base, mask_k=3).settings == OTSettings(epsilon=0.05, mask_k=3)
    cfg = _compose("train_rot", ["rewarder.precision=float16"])
    with pytest.raises(ConfigError, match=r"^rewarder.precision must be one of .*'float16'$"):
        check_config(cfg, "train_rot")
    with pytest.raises(ConfigError, match="scores against demos: the run loaded none"):
        OTRewarder(RewarderContext(None, nn.Identity(), ObsSpec.features(3), "cpu"))


@pytest.mark.parametrize("suite", ["metaworld", "dmc", "fetch", "particle"])
def test_suite_settings_have_one_home_with_a_doc_and_a_bound(suite):
    # each suite's YAML fills SuiteSettings (its values differ by suite) and names its class
    import dataclasses

    from hydra.utils import get_class

    from rot.envs.suites import SuiteSettings
    from rot.settings import docs, rules

    node = OmegaConf.to_container(_compose("train_rot", [f"suite={suite}"]).suite, resolve=True)
    cls = get_class(node.pop("_target_"))
    assert cls.name == node["name"] == suite and cls.settings_class is SuiteSettings
    assert set(node) == {f.name for f in dataclasses.fields(SuiteSettings)}
    assert all(len(doc) > 10 for doc in docs(SuiteSettings).values())
    ruled = set(rules(SuiteSettings, "suite"))
    assert ruled == {f"suite.{k}" for k in node} - {"suite.name"}  # the class checks the name
    assert cls(**node).settings == SuiteSettings(**node)


@pytest.mark.parametrize(
    "script,name,overrides,differ",
    [
        # each YAML keeps only its interpolations; train_expert is the one preset of run keys
        ("train_rot", "train_rot", ["~method"], {"num_train_frames"}),
        ("pretrain_bc", "pretrain_bc", [], set()),
        ("collect_demos", "collect_demos", [], {"expert_path"}),
        ("eval", "eval", ["checkpoint=x"], {"checkpoint"}),
        ("minari", "minari", ["dataset=x"], {"dataset"}),
        (
            "train_rot",
            "train_expert",
            ["~method"],
            {"num_train_frames", "num_seed_frames", "eval_every_frames", "num_eval_episodes"}
            | {"expert_path"},
        ),
    ],
)
def test_run_settings_have_one_home_with_a_doc_and_a_bound(script, name, overrides, differ):
    # a script's top-level keys are its settings class's fields (rot/run_settings.py), the
    # schema its YAML starts from; the groups it composes are their own classes'
    import dataclasses

    from rot.config_check import run_settings
    from rot.run_settings import NODES, SCRIPTS
    from rot.settings import docs

    cfg = _compose(name, overrides)
    settings_class = SCRIPTS[script]
    fields = {f.name for f in dataclasses.fields(settings_class)}
    groups = {f.name for f in dataclasses.fields(NODES[script])} - fields
    assert set(cfg.keys()) - {"hydra"} == fields | groups
    assert all(len(doc) > 10 for doc in docs(settings_class).values())
    settings = run_settings(cfg, script)
    assert isinstance(settings, settings_class)
    defaults = {
        f.name: f.default
        if f.default_factory is dataclasses.MISSING
        else dataclasses.asdict(f.default_factory())
        for f in dataclasses.fields(settings_class)
    }
    values = OmegaConf.to_container(cfg, resolve=True)
    changed = {k for k in fields if values[k] != defaults[k]}
    # batch_size, expert_batch_size and nstep are interpolations that resolve to the default here
    assert changed == differ, changed


def test_the_key_reference_is_generated_from_the_settings_classes():
    # docs/keys.md is `python -m rot.launch.keys`'s output: a new field shows there once it is
    # regenerated, and a stale file fails here
    from rot.launch import keys

    text = keys.render()
    assert (Path(CFGS).parent / "docs" / "keys.md").read_text() == text, (
        "docs/keys.md is stale: python -m rot.launch.keys > docs/keys.md"
    )
    assert "| `agent.residual_scale` | `0.0` | a number >= 0 and <= 2 | > 0: FISH" in text
    assert "| `num_seed_frames` | `12000` | an integer >= 0 |" in text
    assert "| `num_train_frames` | required |" in text
    # each table lists what its class adds: TrainSettings repeats none of RunSettings' keys but
    # the one whose default it changes
    train = text.split("### train_rot and train_expert")[1].split("###")[0]
    assert "| `num_eval_episodes` | `50` |" in train and "| `seed` |" not in train
    assert keys.describe(None) == "" and keys.describe(keys.OneOf((True, False))) == "true or false"
    names = keys.Names(("a", "b", "c"), required=("a",))
    assert keys.describe(names) == "a list of distinct names from a, b, c, that includes a"
    assert (
        "| `check_policies` | `[bc, agent, bc_noise, random, expert, demo_replay, demos]` |" in text
    )


def test_a_list_of_names_by_hand():
    from omegaconf import ListConfig

    from rot.settings import Names

    rule = Names(("a", "b", "c"), required=("a",))
    for ok in (["a"], ("c", "a"), ListConfig(["a", "b", "c"])):
        assert rule.problem(ok) is None, ok
    for bad in ([], ["b"], ["a", "a"], ["a", "d"], "a", None, 1):
        assert rule.problem(bad) == (
            "a list of distinct names from ['a', 'b', 'c'] that includes ['a']"
        ), bad
