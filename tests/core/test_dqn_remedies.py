"""The DQN remedies (docs/sorting.md, "Remedies"): each one's defining property, with real torch,
and each run for a few steps of the real training loop."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from dataclasses import replace  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from xrl_core.agents.dqn import (  # noqa: E402
    CountBonus,
    DQNAgent,
    DQNConfig,
    NStepBuffer,
    PrioritizedReplayMemory,
    SumTree,
    Transition,
    double_q_bootstrap,
    linear_schedule,
    max_q_bootstrap,
    n_step_return,
    to_tensor,
    train,
)
from xrl_core.agents.networks import PaperCNN, build_network  # noqa: E402
from xrl_core.envs.sorting import ObjectSortingEnv  # noqa: E402

TINY = DQNConfig(head="linear", warmup_steps=40, batch_size=4, train_every=2, max_steps=20,
                 memory_size=500, target_sync=5, threads=1)


def images(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 255, (n, 64, 64, 3), dtype=np.uint8)


# -- Double DQN -------------------------------------------------------------------------------
def test_double_q_uses_the_online_argmax_and_the_target_value():
    online = torch.tensor([[1.0, 5.0, 2.0], [3.0, 0.0, 1.0]])
    target = torch.tensor([[4.0, 0.5, 9.0], [2.0, 7.0, 1.0]])
    assert double_q_bootstrap(online, target).tolist() == [0.5, 2.0]  # target at argmax online
    assert max_q_bootstrap(online, target).tolist() == [9.0, 7.0]  # DQN: the target's own max


def test_an_agent_with_double_targets_bootstraps_from_the_target_net_at_the_online_argmax():
    agent = DQNAgent(replace(TINY, double=True, gamma=0.9), seed=1)
    assert agent.target is not None
    with torch.no_grad():  # make the two networks disagree
        for t in agent.target.parameters():
            t.add_(torch.randn_like(t) * 0.5)
    nxt = to_tensor(images(6))
    with torch.no_grad():
        q_online, q_target = agent.net(nxt), agent.target(nxt)
    y, _ = agent.td_targets(nxt, torch.zeros(6), torch.zeros(6), torch.zeros(6))
    pick = q_online.argmax(dim=1)
    assert torch.allclose(y, 0.9 * q_target[torch.arange(6), pick])
    plain = DQNAgent(replace(TINY, gamma=0.9), seed=1)
    plain.target.load_state_dict(agent.target.state_dict())
    y_plain, _ = plain.td_targets(nxt, torch.zeros(6), torch.zeros(6), torch.zeros(6))
    assert torch.allclose(y_plain, 0.9 * q_target.max(dim=1).values)


# -- n-step returns ---------------------------------------------------------------------------
def test_n_step_return_sums_discounted_rewards():
    assert n_step_return([1.0, 2.0, 3.0], 0.5) == pytest.approx(1 + 0.5 * 2 + 0.25 * 3)


def test_n_step_windows_bootstrap_at_n_and_stop_at_the_episode_end():
    obs = images(6)
    buf = NStepBuffer(3, 0.9)
    out = []
    for t in range(5):  # rewards 1..5, the 5th step ends the episode
        out.append(buf.push(Transition(obs[t], t, float(t + 1), obs[t + 1], t == 4, t == 4)))
    assert [len(o) for o in out] == [0, 0, 1, 1, 3]
    first = out[2][0]
    assert first.reward == pytest.approx(1 + 0.9 * 2 + 0.81 * 3) and first.steps == 3
    assert np.array_equal(first.obs, obs[0]) and np.array_equal(first.next_obs, obs[3])
    assert not first.terminated
    tail = out[4]  # from s2, s3, s4: windows of 3, 2 and 1 steps, all ending in the terminal s5
    assert [w.steps for w in tail] == [3, 2, 1]
    assert tail[1].reward == pytest.approx(4 + 0.9 * 5)
    assert all(w.terminated and w.success and np.array_equal(w.next_obs, obs[5]) for w in tail)
    assert buf.pending == type(buf.pending)()


def test_the_td_target_discounts_the_bootstrap_by_gamma_to_the_steps():
    agent = DQNAgent(replace(TINY, gamma=0.9, n_step=3), seed=2)
    nxt = to_tensor(images(2))
    with torch.no_grad():
        boot = agent.target(nxt).max(dim=1).values
    y, _ = agent.td_targets(nxt, torch.tensor([1.0, 1.0]), torch.zeros(2), torch.zeros(2),
                            steps=torch.tensor([3, 1]))
    assert torch.allclose(y, torch.tensor([1.0, 1.0]) + torch.tensor([0.729, 0.9]) * boot)


# -- prioritised replay -----------------------------------------------------------------------
def test_the_sum_tree_keeps_sums_and_finds_by_mass():
    tree = SumTree(5)  # not a power of two
    for slot, p in enumerate([1.0, 2.0, 3.0, 4.0, 0.5]):
        tree.set(slot, p)
    assert tree.total() == pytest.approx(10.5)
    assert [tree.find(m) for m in (0.0, 0.99, 1.0, 2.99, 3.0, 5.99, 6.0, 9.99, 10.0, 10.49)] == [
        0, 0, 1, 1, 2, 2, 3, 3, 4, 4]


def test_prioritised_replay_samples_in_proportion_to_priority_with_normalised_weights():
    mem = PrioritizedReplayMemory(4, (64, 64, 3), alpha=1.0, eps=0.0)
    img = images(1)[0]
    for a in range(4):
        mem.add(img, a, 0.0, img, False, False)
    mem.update_priorities(np.arange(4), np.array([1.0, 2.0, 3.0, 4.0], dtype=np.float32))
    rng = np.random.default_rng(0)
    counts = np.zeros(4)
    for _ in range(500):
        idx, w = mem.sample(8, rng, beta=0.5)
        counts += np.bincount(idx, minlength=4)
        assert w.max() == pytest.approx(1.0) and (w > 0).all()
        prob = np.array([1.0, 2.0, 3.0, 4.0])[idx] / 10.0
        expected = (4 * prob) ** -0.5
        assert np.allclose(w, expected / expected.max())  # rarer draws weigh more
    assert np.allclose(counts / counts.sum(), [0.1, 0.2, 0.3, 0.4], atol=0.02)


def test_new_transitions_get_the_largest_priority_so_far():
    mem = PrioritizedReplayMemory(8, (64, 64, 3), alpha=1.0, eps=0.0)
    img = images(1)[0]
    mem.add(img, 0, 0.0, img, False, False)
    mem.update_priorities(np.array([0]), np.array([5.0], dtype=np.float32))
    slot = mem.add(img, 1, 0.0, img, False, False)
    assert mem.tree.get(slot) == 5.0


def test_an_update_with_prioritised_replay_rewrites_the_sampled_priorities():
    agent = DQNAgent(replace(TINY, prioritized=True, batch_size=4), seed=3)
    obs = images(5)
    for k in range(4):
        agent.memory.add(obs[k], k % 4, float(k), obs[k + 1], k == 3, k == 3)
    before = [agent.memory.tree.get(k) for k in range(4)]
    assert before == [1.0] * 4
    agent.update()
    after = [agent.memory.tree.get(k) for k in range(4)]
    assert after != before and all(p > 0 for p in after)


# -- dueling head -----------------------------------------------------------------------------
def test_the_dueling_heads_advantages_have_zero_mean():
    net = PaperCNN(head="linear", dueling=True, success_head=True)
    x = to_tensor(images(5))
    with torch.no_grad():
        z = net.dense(net.features(x))
        value, q = net.v_out(z).squeeze(1), net(x)
    assert torch.allclose(q.mean(dim=1), value, atol=1e-6)  # Q - V = A - mean(A) sums to 0
    assert not torch.allclose(q, q.mean(dim=1, keepdim=True).expand_as(q))  # yet Q varies by a


def test_a_dueling_agent_saves_its_head_in_the_spec_and_loads_by_name(tmp_path):
    agent = DQNAgent(replace(TINY, dueling=True), seed=4)
    assert agent.spec()["dueling"] is True
    assert "dueling" not in DQNAgent(TINY).spec()  # agents from before keep their spec
    agent.save(tmp_path)
    loaded = DQNAgent.load(tmp_path)
    obs = images(3)
    assert np.allclose(loaded.q_values(obs), agent.q_values(obs))
    assert "v_out.weight" in build_network("paper-cnn", agent.spec()).state_dict()


# -- exploration ------------------------------------------------------------------------------
def test_linear_schedule_runs_from_start_to_end_then_stays():
    assert [linear_schedule(1.0, 0.1, 10, t) for t in (0, 5, 10, 50)] == pytest.approx(
        [1.0, 0.55, 0.1, 0.1])
    assert linear_schedule(0.4, 1.0, 4, 2) == pytest.approx(0.7)  # rising, as PER's beta


def test_epsilon_over_episodes_falls_linearly_to_its_floor_and_not_per_step():
    env = ObjectSortingEnv(max_steps=18)
    config = replace(TINY, exploration_episodes=2, epsilon_min=0.2, warmup_steps=10)
    agent = DQNAgent(config, seed=0)
    seen = []
    train(agent, env, episodes=3, seed=0, on_episode=lambda s: seen.append(s.epsilon))
    env.close()
    assert seen == pytest.approx([0.6, 0.2, 0.2])


def test_the_count_bonus_shrinks_on_repeated_images():
    bonus = CountBonus(0.1)
    a, b = images(2)
    assert [bonus(a), bonus(a), bonus(a), bonus(a)] == pytest.approx([0.1, 0.1 / 2**0.5,
                                                                     0.1 / 3**0.5, 0.05])
    assert bonus(b) == pytest.approx(0.1)  # another image: counted apart


def test_the_count_bonus_is_added_to_the_stored_reward():
    agent = DQNAgent(replace(TINY, count_bonus=0.1), seed=0)
    a, b = images(2)
    agent.observe(a, 0, 0.5, b, False, False, learn=False)
    agent.observe(b, 1, 0.5, b, False, False, learn=False)  # a step that changed nothing
    assert agent.memory.reward[:2] == pytest.approx([0.6, 0.5 + 0.1 / 2**0.5])


def test_a_longer_warm_up_fills_the_memory_with_random_actions_before_any_update():
    env = ObjectSortingEnv(max_steps=18)
    agent = DQNAgent(replace(TINY, warmup_steps=120, memory_size=200), seed=5)
    train(agent, env, episodes=0, seed=5)
    env.close()
    assert agent.steps == 120 and agent.memory.size == 120 and agent.updates == 0
    assert agent.epsilon == 1.0 and len(set(agent.memory.action[:120].tolist())) == 4


# -- each remedy in the real training loop ----------------------------------------------------
@pytest.mark.parametrize("remedy", [
    {"double": True}, {"n_step": 3}, {"dueling": True}, {"prioritized": True},
    {"exploration_episodes": 2, "epsilon_min": 0.05}, {"count_bonus": 0.05},
    {"double": True, "n_step": 3, "dueling": True, "prioritized": True,
     "exploration_episodes": 2, "count_bonus": 0.05},
], ids=lambda r: "+".join(r))
def test_each_remedy_trains_for_a_few_episodes(remedy):
    env = ObjectSortingEnv(max_steps=TINY.max_steps)
    agent = DQNAgent(replace(TINY, **remedy), seed=6)
    before = [t.clone() for t in agent.net.parameters()]
    history = train(agent, env, episodes=2, seed=6)
    env.close()
    assert len(history) == 2 and agent.updates > 0
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.net.parameters(),
                                                     strict=True))
    q = agent.q_values(images(2))
    assert np.isfinite(q).all()
