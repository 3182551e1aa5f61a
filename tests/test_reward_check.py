"""scripts/check_reward.py: the closest-demo return, the pair statistics, the config, end to end."""

import csv
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tiny import TINY, feature_episode

from rot import paths
from rot.config_check import check_config
from rot.envs.base import TimeStep
from rot.errors import CheckpointError, ConfigError
from rot.obs_spec import ObsSpec
from rot.rewarders import OTRewarder
from rot.rewarders.base import RewarderContext
from rot.run_settings import CHECK_POLICIES
from rot.training.bc import pretrain_bc
from rot.training.reward_check import (
    DemoReplay,
    EpisodeScore,
    check_reward,
    closest_return,
    rank_correlation,
    read,
    sides_with_success,
    summarize,
    summary_table,
    superiority,
)

CFGS = str(Path(__file__).resolve().parents[1] / "cfgs")
REACHER = ["suite=gymnasium", "task=reacher", "num_demos=3", *TINY]


def _compose(name, overrides):
    with initialize_config_dir(config_dir=CFGS, version_base="1.3"):
        return compose(name, list(overrides))


def test_closest_return_by_hand():
    # 3 demos x (T+1 = 3) rewards; o_0's column is not a transition's and is left out
    per_demo = torch.tensor([[9.0, -1.0, -1.0], [0.0, -0.5, -0.2], [-9.0, -0.3, -0.3]])
    assert closest_return(per_demo) == pytest.approx((-0.6, 2))  # totals -2, -0.7, -0.6
    assert closest_return(per_demo, top_k=2) == pytest.approx((-0.65, 2))
    assert closest_return(per_demo, exclude=2) == pytest.approx((-0.7, 1))
    assert closest_return(per_demo, top_k=3, exclude=1) == pytest.approx((-1.3, 2))
    with pytest.raises(ValueError, match="at least 2 demos"):
        closest_return(per_demo[:1], exclude=0)


def test_closest_return_is_what_relabel_gives_an_episode():
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    demos = rng.normal(size=(4, 6, 5)).astype(np.float32)
    rewarder = OTRewarder(
        RewarderContext(demos, torch.nn.Linear(5, 8), ObsSpec.features(5), "cpu"), top_k=2
    )
    episode = feature_episode(rng.normal(size=(6, 5)).astype(np.float32))
    metrics = rewarder.relabel(episode, torch.nn.Linear(5, 8), frames=5)
    ot_return, demo = closest_return(
        rewarder.demo_rewards(rewarder.episode_features(episode)), top_k=2
    )
    assert ot_return == pytest.approx(float(episode.rewards.sum()), rel=1e-5)
    assert demo == metrics["ot/demo"]


def test_superiority_is_the_mann_whitney_u_over_the_pairs():
    from scipy.stats import mannwhitneyu

    assert superiority([1.0, 2.0, 3.0], [2.0]) == 0.5  # 0 + 1/2 + 1 over 3 pairs
    assert superiority([5.0], [1.0, 2.0]) == 1.0
    rng = np.random.default_rng(1)
    x, y = rng.integers(0, 5, 17).astype(float), rng.integers(0, 5, 11).astype(float)
    u = mannwhitneyu(x, y).statistic
    assert superiority(x, y) == pytest.approx(u / (len(x) * len(y)))
    with pytest.raises(ValueError, match="both sides"):
        superiority([], [1.0])


def test_rank_correlation():
    from scipy.stats import spearmanr

    x = np.array([1.0, 2.0, 3.0, 4.0])
    assert rank_correlation(x, x**3) == pytest.approx(1.0)
    assert rank_correlation(x, -x) == pytest.approx(-1.0)
    assert np.isnan(rank_correlation(x, np.ones(4)))
    y = np.array([0.3, 0.1, 0.4, 0.2])
    assert rank_correlation(x, y) == pytest.approx(spearmanr(x, y).statistic)  # 0.2


def test_sides_with_success_by_hand():
    def score(policy, i, ot, success):
        return EpisodeScore(policy, i, env_return=0.0, success=success, ot_return=ot, demo=0)

    bc = [score("bc", i, ot, ok) for i, (ot, ok) in enumerate([(-1, 0), (-1, 0), (-1, 1), (-2, 1),
                                                               (-1, 0), (-1, 0)])]  # fmt: skip
    expert = [
        score("expert", 0, -0.5, 1.0),  # only the expert succeeds, higher OT: sides with it
        score("expert", 1, -3.0, 1.0),  # only the expert succeeds, lower OT: against it
        score("expert", 2, -3.0, 0.0),  # only BC succeeds, BC's OT higher: sides with it
        score("expert", 3, -1.0, 0.0),  # only BC succeeds, the expert's OT higher: against
        score("expert", 4, -1.0, 1.0),  # a tie on OT: not siding
        score("expert", 5, 0.0, 0.0),  # neither succeeds: not counted
    ]
    # margins, the successful one's OT return minus the other's: 0.5, -2, 2, -1, 0
    assert sides_with_success(expert, bc) == pytest.approx((2, 5, -0.1))
    k, n, margin = sides_with_success(expert[:1], bc[1:])  # episode 0 has no BC pair there
    assert (k, n) == (0, 0) and np.isnan(margin)
    no_flags = [score("random", 0, -1.0, None)]
    assert sides_with_success(no_flags, [score("bc", 0, -1.0, None)]) is None


def test_summary_rows_and_the_table():
    def score(policy, i, ot, success=None):
        return EpisodeScore(policy, i, env_return=10.0 * ot, success=success, ot_return=ot, demo=0)

    scores = [score("bc", 0, -2.0, 0.0), score("bc", 1, -1.0, 1.0)]
    scores += [score("expert", 0, -0.5, 1.0), score("expert", 1, -1.0, 1.0)]
    scores += [score("demos", 0, -3.0, 1.0), score("demo_replay", 0, -2.5, 0.0)]
    rows = {r.policy: r for r in summarize(scores)}
    # POLICIES' order, the absent ones left out
    assert list(rows) == ["bc", "expert", "demo_replay", "demos"]
    assert rows["demo_replay"].above_bc == pytest.approx(0.0)  # -2.5 below both of bc's
    assert rows["bc"].above_bc is None and rows["bc"].success == 0.5
    assert rows["expert"].above_bc == pytest.approx(0.875)  # (1 + 1 + 1 + 1/2) / 4
    assert rows["demos"].above_bc == pytest.approx(0.0)
    assert rows["expert"].ot_return == pytest.approx(-0.75)
    table = summary_table(scores)
    assert "| expert | 2 | -7.50 | 1.00 | -0.750 | 0.88 | 1 of 1 (+1.500) |  |" in table  # ep. 0
    # P(> the expert's): bc (0 + 0 + 0 + 1/2) / 4; the expert itself blank
    assert rows["bc"].above_expert == pytest.approx(0.125) and rows["expert"].above_expert is None
    assert "| bc | 2 | -15.00 | 0.50 | -1.500 |  |  | 0.12 |" in table
    assert rows["expert"].sides_with_success == (1, 1, 1.5)
    assert rows["demos"].sides_with_success is None
    assert "| demo_replay | 1 | -25.00 | 0.00 | -2.500 | 0.00 | 0 of 0 | 0.00 |" in table
    # the 5 rollouts (not the demos): env return = 10 x OT return, a rank correlation of 1
    assert table.endswith("over the 5 rollouts: 1.00")
    no_success = summary_table([score("bc", 0, -2.0), score("random", 0, -3.0)])
    assert "| random | 1 | -30.00 |  | -3.000 | 0.00 |  |  |" in no_success  # no expert


def test_the_config_is_train_rots_with_the_check_keys():
    # check_reward.yaml repeats train_rot.yaml's defaults: the two must compose the same run
    for overrides in ([], ["method=rot_paper", "suite=dmc", "task=cartpole_swingup"]):
        run = OmegaConf.to_container(_compose("train_rot", overrides), resolve=True)
        check = OmegaConf.to_container(_compose("check_reward", overrides), resolve=True)
        assert check.pop("check_episodes") == 20 and check.pop("check_noise") == 0.3
        assert tuple(check.pop("check_policies")) == CHECK_POLICIES
        assert check.pop("check_from") is None
        assert check == run
    check_config(_compose("check_reward", []), "check_reward")
    for override, match in [
        ("check_episodes=0", "check_episodes must be an integer >= 1, got 0"),
        ("check_noise=0", "check_noise must be"),
    ]:
        with pytest.raises(ConfigError, match=match):
            check_config(_compose("check_reward", [override]), "check_reward")


@pytest.fixture
def played(monkeypatch):
    """Every episode check_reward plays, in play order."""
    from rot.training import reward_check

    episodes = []
    play = reward_check.play

    def recorded(env, act):
        episodes.append(play(env, act))
        return episodes[-1]

    monkeypatch.setattr(reward_check, "play", recorded)
    return episodes


@pytest.fixture(scope="module")
def reacher_bc(tmp_path_factory):
    root = tmp_path_factory.mktemp("bc")
    cfg = _compose("pretrain_bc", [*REACHER, "bc_steps=20", "eval_every_steps=20",
                                   f"weights_dir={root}"])  # fmt: skip
    pretrain_bc(cfg, root / "run")
    return root


def test_end_to_end_on_reacher(reacher_bc, tmp_path, played):
    # Reacher: a scripted expert, 3 shipped demos scored leave-one-out, no success flag
    cfg = _compose("check_reward", [*REACHER, f"weights_dir={reacher_bc}", "check_episodes=2"])
    scores = check_reward(cfg, tmp_path)
    starts = [episode.features[0] for episode in played]
    # every policy on the same fixed episodes: bc's two starts, again for each of the 5 policies
    assert len(starts) == 10 and not np.array_equal(starts[0], starts[1])
    for i in range(2, 10):
        np.testing.assert_array_equal(starts[i], starts[i % 2])
    counts = {p: sum(s.policy == p for s in scores) for p in {s.policy for s in scores}}
    assert counts == {"bc": 2, "bc_noise": 2, "random": 2, "expert": 2, "demo_replay": 2,
                      "demos": 3}  # fmt: skip
    assert all(s.success is None for s in scores)
    assert all(np.isfinite(s.ot_return) and s.ot_return < 0 for s in scores)  # costs >= 0
    assert all(s.demo != s.episode for s in scores if s.policy == "demos")  # left out
    demos = [s for s in scores if s.policy == "demos"]
    assert all(s.env_return < 0 for s in demos)  # the demos' own returns, Reacher's costs
    with open(tmp_path / "reward_check.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(scores) and rows[0]["policy"] == "bc"
    assert float(rows[-1]["ot_return"]) == pytest.approx(scores[-1].ot_return)
    back = read(tmp_path / "reward_check.csv")  # the file round-trips, success None included
    assert [(s.policy, s.episode, s.success, s.demo) for s in back] == [
        (s.policy, s.episode, s.success, s.demo) for s in scores
    ]
    assert [s.ot_return for s in back] == pytest.approx([s.ot_return for s in scores])
    assert (tmp_path / "reward_check.md").read_text().startswith("| policy | episodes |")


def test_refuses_what_it_cannot_score(reacher_bc, tmp_path):
    base = [*REACHER, f"weights_dir={reacher_bc}", "check_episodes=1"]
    with pytest.raises(ConfigError, match="needs load_bc=true"):
        check_reward(_compose("check_reward", [*base, "load_bc=false"]), tmp_path)
    with pytest.raises(ConfigError, match="trajectory-matching rewards"):
        check_reward(_compose("check_reward", [*base, "rewarder=dac"]), tmp_path)
    for bad in ("[random]", "[bc,bc]", "[bc,replay]"):  # bc is every comparison's reference
        with pytest.raises(ConfigError, match="^check_policies must be a list of distinct names"):
            check_reward(_compose("check_reward", [*base, f"check_policies={bad}"]), tmp_path)
    assert not (tmp_path / "reward_check.csv").exists()


def test_the_script_prints_the_table(reacher_bc, tmp_path):
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    proc = subprocess.run(
        [sys.executable, str(root / "scripts" / "check_reward.py"), *REACHER,
         f"weights_dir={reacher_bc}", "check_episodes=1", f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, cwd=root, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = proc.stdout.strip().splitlines()
    assert lines[0].startswith("| policy | episodes | env return | success | OT return |")
    assert lines[-1] == f"per episode: {tmp_path}/reward_check.csv"
    assert (tmp_path / "reward_check.csv").is_file()


def _benchmark():
    """``benchmarks/reward_checks.py`` as a module (it is a script, not a package module)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "reward_checks", Path(__file__).resolve().parents[1] / "benchmarks" / "reward_checks.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _score(policy, i, ot, success):
    """An episode whose env return is its OT return."""
    return EpisodeScore(policy, i, env_return=ot, success=success, ot_return=ot, demo=0)


def test_the_benchmarks_table_row_by_hand(tmp_path):
    reward_checks, score = _benchmark(), _score

    scores = [score("bc", 0, -2.0, 0.0), score("bc", 1, -1.0, 1.0), score("expert", 0, -0.5, 1.0)]
    scores += [score("random", 0, -3.0, 0.0), score("random", 1, -1.0, 0.0)]
    # success: bc 0.50, expert 1.00; P(> bc): expert 1, noisy BC absent, random (0 + 0 + 1 + 1/2)/4
    row = reward_checks.table_row("t", 3, scores)
    # the OT returns are the env returns here: a rank correlation of 1
    # episode 0: only the expert succeeds (-0.5 > BC's -2.0, by 1.5), 1 of 1
    assert row == "| t | 3 | 0.50 | 1.00 |  | 1.00 |  | 0.38 |  | 1 of 1 (+1.500) |  | 1.00 |"
    assert reward_checks.HEADER.splitlines()[0].count("|") == row.count("|")
    path = tmp_path / "episodes.csv"  # the committed file round-trips, and gives the same table
    reward_checks.write_episodes(path, {("t", 3): scores, ("u", 1): scores[:2]})
    groups = reward_checks.read_episodes(path)
    assert list(groups) == [("t", 3), ("u", 1)] and groups[("t", 3)] == scores
    assert reward_checks.table(groups).splitlines()[2] == row
    # BC's success (-1.0) above its failure (-2.0): P 1; the expert's paired gain on episode 0,
    # 1.5, over the std of BC's OT returns, 0.5: +3.00
    split = reward_checks.split_row("t", 3, scores)
    assert split == "| t | 3 | 1, 1 | 1.00 | -1.000 | -2.000 | -0.500 | +3.00 (1) |"


def test_pixels_end_to_end(tmp_path):
    # the pixel path runs: every policy's frames are recorded, stacked and scored (finite)
    from tiny import SMALL_PIXELS

    keys = [*REACHER, "num_demos=2", *SMALL_PIXELS, f"weights_dir={tmp_path}"]
    pretrain_bc(_compose("pretrain_bc", [*keys, "bc_steps=5", "eval_every_steps=5"]), tmp_path)
    scores = check_reward(_compose("check_reward", [*keys, "check_episodes=1"]), tmp_path / "c")
    played = [p for p in CHECK_POLICIES if p not in ("agent", "demos")]  # agent: check_from
    assert [s.policy for s in scores] == [*played, "demos", "demos"]
    assert all(np.isfinite(s.ot_return) for s in scores)


def test_the_same_seed_gives_the_same_scores(reacher_bc, tmp_path):
    # BC's acts, the noise, the random actions and the episodes all come from the run's seed
    keys = [*REACHER, f"weights_dir={reacher_bc}", "check_episodes=2"]
    first = check_reward(_compose("check_reward", keys), tmp_path / "a")
    again = check_reward(_compose("check_reward", keys), tmp_path / "b")
    assert first == again
    other = check_reward(_compose("check_reward", [*keys, "check_noise=0.9"]), tmp_path / "c")
    noisy = [s.ot_return for s in other if s.policy == "bc_noise"]
    assert noisy != [s.ot_return for s in first if s.policy == "bc_noise"]  # the key is read
    assert [s for s in other if s.policy == "bc"] == [s for s in first if s.policy == "bc"]
    # each policy draws from its own generator: random's actions without bc_noise are the same
    only = check_reward(_compose("check_reward", [*keys, "check_policies=[bc,random]"]), tmp_path)
    assert [s.policy for s in only] == ["bc", "bc", "random", "random"]
    assert only == [s for s in first if s.policy in ("bc", "random")]


def test_the_episodes_are_the_runs_first_eval_episodes(reacher_bc, tmp_path, played):
    # the check plays the eval episodes a train_rot run with these keys evaluates on, from its
    # first: the Trainer's fixed eval episodes (not shifted by the expert probe's reset)
    from rot.training.trainer import Trainer

    keys = [*REACHER, f"weights_dir={reacher_bc}"]
    check_reward(_compose("check_reward", [*keys, "check_episodes=3"]), tmp_path / "check")
    starts = [episode.features[0] for episode in played]
    trainer = Trainer(_compose("train_rot", keys), tmp_path / "run")
    try:
        env = trainer.eval_env
        env.suite_env.set_rng_state(trainer._eval_rng)  # what every eval of the run restores
        runs = [env.reset().features for _ in range(3)]
    finally:
        trainer.close()
    for i in range(3):
        np.testing.assert_array_equal(starts[i], runs[i])


def test_demo_replay_plays_the_demos_actions_open_loop():
    actions = np.arange(2 * 3 * 2, dtype=np.float32).reshape(2, 3, 2)  # 2 demos of 3 steps
    replay = DemoReplay(actions)

    def step(first: bool) -> TimeStep:
        return TimeStep(np.zeros(1), np.zeros(1), None, 0.0, False, first, False)

    played = [replay(step(t == 0)) for t in range(4)]  # episode 0, one step past demo 0's end
    played += [replay(step(t == 0)) for t in range(2)]  # episode 1: demo 1
    played += [replay(step(t == 0)) for t in range(1)]  # episode 2: demo 0 again
    expected = [actions[0, 0], actions[0, 1], actions[0, 2], actions[0, 2], actions[1, 0],
                actions[1, 1], actions[0, 0]]  # fmt: skip
    np.testing.assert_array_equal(np.stack(played), np.stack(expected))


def test_only_the_chosen_policies_and_the_replay_on_reacher(reacher_bc, tmp_path, played):
    from rot.data.demos import load_demos

    keys = [*REACHER, f"weights_dir={reacher_bc}", "check_episodes=4",
            "check_policies=[bc,demo_replay]"]  # fmt: skip
    cfg = _compose("check_reward", keys)
    scores = check_reward(cfg, tmp_path)
    assert [s.policy for s in scores] == ["bc"] * 4 + ["demo_replay"] * 4
    demos = load_demos(paths.demo_file(cfg), num_demos=3)
    for k, episode in enumerate(played[4:]):  # episode k replays demo k mod 3, all its steps
        assert len(episode) == demos.actions.shape[1]
        np.testing.assert_array_equal(episode.actions, demos.actions[k % 3])
    first = check_reward(_compose("check_reward", keys[:-1]), tmp_path / "all")
    # bc and the replay score the same whatever else is played (neither draws random numbers)
    assert [s for s in first if s.policy in ("bc", "demo_replay")] == scores


def test_the_benchmarks_table_merges_a_policy_checked_later():
    reward_checks, score = _benchmark(), _score

    bc = [score("bc", 0, -2.0, 0.0), score("bc", 1, -1.0, 1.0)]
    base = {("t", 3): [*bc, score("random", 0, -3.0, 0.0), score("random", 1, -1.0, 0.0)]}
    replay = [score("demo_replay", 0, -1.5, 0.0), score("demo_replay", 1, -0.5, 0.0)]
    merged = reward_checks.merge(base, {("t", 3): [*bc, *replay]})  # bc: the same rows
    assert merged[("t", 3)] == [*base[("t", 3)], *replay] and len(base[("t", 3)]) == 4
    # random: P (0 + 0 + 1 + 1/2) / 4; the replay: success 0.00, P (1 + 1 + 0 + 1) / 4 = 0.75;
    # Spearman still over
    # bc and random only: -2, -1, -3, -1 against themselves, 1.00
    row = reward_checks.table_row("t", 3, merged[("t", 3)])
    # where only BC succeeds (episode 1) the replay's failure is paid more (-0.5 > -1.0): 0 of 1
    assert row == "| t | 3 | 0.50 |  | 0.00 |  |  | 0.38 | 0.75 |  | 0 of 1 (-0.500) | 1.00 |"
    bc_and_replay = reward_checks.table_row("t", 3, [*bc, *replay])  # no Spearman: bc alone
    assert bc_and_replay.endswith("| 0 of 1 (-0.500) |  |")
    other = [score("bc", 0, -2.0, 0.0), score("bc", 1, -1.25, 1.0), *replay]
    with pytest.raises(SystemExit, match="t seed 3: the shared policies' episodes differ"):
        reward_checks.merge(base, {("t", 3): other})  # another BC start: unpaired
    with pytest.raises(SystemExit, match="t seed 3: the added file has no bc rows"):
        reward_checks.merge(base, {("t", 3): replay})
    with pytest.raises(SystemExit, match="u seed 1: in the added file"):
        reward_checks.merge(base, {("u", 1): replay})


@pytest.fixture(scope="module")
def reacher_run(reacher_bc, tmp_path_factory):
    # a tiny ROT run from the BC start, its target features refreshed once (at 100 frames)
    from rot.training.trainer import Trainer

    run_dir = tmp_path_factory.mktemp("run")
    keys = [*REACHER, f"weights_dir={reacher_bc}", "num_seed_frames=100", "num_train_frames=200",
            "eval_every_frames=1000", "save_every_frames=1000", "num_eval_episodes=3",
            "final_eval_episodes=3", "rewarder.target_update_frames=100"]  # fmt: skip
    trainer = Trainer(_compose("train_rot", keys), run_dir)
    metrics = trainer.train()
    assert trainer.rewarder.num_refreshes >= 1
    trainer.close()
    return keys, run_dir / "checkpoints" / "last", metrics


def test_a_check_from_a_run_scores_with_its_reward_and_plays_its_agent(reacher_run, tmp_path):
    keys, last, metrics = reacher_run
    start = check_reward(_compose("check_reward", [*keys, "check_episodes=3"]), tmp_path / "a")
    later = check_reward(
        _compose("check_reward", [*keys, "check_episodes=3", f"check_from={last}"]), tmp_path / "b"
    )
    assert [s.policy for s in later if s.policy in ("bc", "agent")] == ["bc"] * 3 + ["agent"] * 3
    assert "agent" not in {s.policy for s in start}  # only with check_from
    # the agent is the run's, not BC: on the run's fixed eval episodes it makes the run's final
    # eval, and other returns than BC's
    agent = [s.env_return for s in later if s.policy == "agent"]
    assert np.mean(agent) == pytest.approx(metrics["eval/episode_reward"], rel=1e-5)
    assert agent != [s.env_return for s in later if s.policy == "bc"]
    # the same BC episodes, scored in the refreshed target features: other OT returns
    bc_start, bc_later = ([s for s in x if s.policy == "bc"] for x in (start, later))
    assert [s.env_return for s in bc_start] == [s.env_return for s in bc_later]
    assert [s.ot_return for s in bc_start] != pytest.approx([s.ot_return for s in bc_later])
    # and those are the checkpoint's target features': its rewarder state scores them so
    from rot.training import checkpoint, factory, reward_check

    cfg = _compose("check_reward", keys)
    env = factory.make_eval_env(cfg)
    try:
        agent = factory.make_agent(cfg, env, "cpu")
        factory.load_bc_into(agent, cfg)
        rewarder = factory.make_rewarder(
            cfg, factory.load_task_demos(cfg, env), agent, env.obs_spec, "cpu"
        )
        rewarder.load_state_dict(checkpoint.load(last)["rewarder"])
        agent.train(False)
        episode = reward_check.play(env, lambda ts: agent.act(ts.observation, 0, eval_mode=True))
    finally:
        env.close()
    per_demo = rewarder.demo_rewards(rewarder.episode_features(episode))
    assert closest_return(per_demo, 1)[0] == pytest.approx(bc_later[0].ot_return, rel=1e-6)


def test_a_check_from_another_runs_checkpoint_is_one_line(reacher_run, reacher_bc, tmp_path):
    # (another suite, task or seed: checkpoint.check_meta's line, as for a BC checkpoint)
    keys, last, _ = reacher_run
    base = [*keys, "check_episodes=1", f"check_from={last}"]
    for override, match in [
        (
            "method=rot_paper",
            r"the run had rewarder\.scale_rule='null_reference', these keys "
            r"give 'first_episode' \(pass the run's own keys",
        ),
        ("rewarder.features=observation", r"the run had rewarder\.features='trunk', these keys"),
        ("num_demos=2", r"the run had num_demos 3, these keys give 2"),
        ("agent.lr=0.001", r"the run had agent\.lr=0\.0001, these keys give 0\.001"),
    ]:
        with pytest.raises(ConfigError, match=rf"^check_from=\S+: {match}") as error:
            check_reward(_compose("check_reward", [*base, override]), tmp_path)
        assert "\n" not in str(error.value)
    bc = next(Path(reacher_bc).rglob("bc.pt"))
    with pytest.raises(CheckpointError, match=r"is a 'bc' checkpoint, not a train_rot run's"):
        check_reward(_compose("check_reward", [*base[:-1], f"check_from={bc}"]), tmp_path)
    # a checkpoint saved before a key existed compares as that key's default
    import torch

    state = torch.load(last / "state.pt", weights_only=True)
    old = tmp_path / "old"
    old.mkdir()
    state["config"] = state["config"].replace("  features: trunk\n", "")
    assert "features: trunk" not in state["config"]
    torch.save(state, old / "state.pt")
    scores = check_reward(_compose("check_reward", [*base[:-1], f"check_from={old}"]), tmp_path)
    assert "agent" in {s.policy for s in scores}
