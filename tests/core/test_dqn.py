"""The pixel DQN: targets by hand, a real short training run, saving in safetensors + JSON."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import json  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from xrl_core.agents.dqn import (  # noqa: E402
    AGENT_FILE,
    WEIGHTS_FILE,
    DQNAgent,
    DQNConfig,
    to_tensor,
    train,
)
from xrl_core.agents.networks import PaperCNN, build_network, load_weights  # noqa: E402
from xrl_core.envs.sorting import ObjectSortingEnv  # noqa: E402

TINY = DQNConfig(warmup_steps=60, batch_size=8, train_every=2, max_steps=25, threads=1)


def test_paper_cnn_shapes_and_heads():
    x = torch.rand(5, 3, 64, 64)
    q, p = PaperCNN(success_head=True).forward_both(x)
    assert q.shape == (5, 4) and p.shape == (5, 4)
    assert torch.allclose(q.sum(dim=1), torch.ones(5))  # the paper's softmax head
    assert ((p > 0) & (p < 1)).all()
    q_lin = PaperCNN(head="linear")(x)
    assert not torch.allclose(q_lin.sum(dim=1), torch.ones(5))
    convs = [m for m in PaperCNN().features if isinstance(m, torch.nn.Conv2d)]
    assert [(c.out_channels, c.kernel_size) for c in convs] == [(4, (8, 8)), (8, (4, 4)),
                                                                (16, (2, 2))]


def test_td_targets_by_hand():
    agent = DQNAgent(DQNConfig(head="linear", gamma=0.9), seed=1)
    nxt = torch.rand(2, 3, 64, 64)
    with torch.no_grad():
        q_next, p_next = agent.net.forward_both(nxt)
    y_q, y_p = agent.td_targets(nxt, torch.tensor([0.4, 1.0]), torch.tensor([0.0, 1.0]),
                                torch.tensor([0.0, 1.0]))
    assert y_q[0] == pytest.approx(0.4 + 0.9 * float(q_next[0].max()), abs=1e-6)
    assert y_q[1] == pytest.approx(1.0)  # terminal: no bootstrap
    greedy = int(q_next[0].argmax())
    assert y_p[0] == pytest.approx(float(p_next[0, greedy]), abs=1e-6)  # gamma = 1, phi = 0
    assert y_p[1] == pytest.approx(1.0)  # the success flag on the final transition
    # A cut-off: Q still bootstraps (the state is not terminal), P stops (a failure).
    y_q, y_p = agent.td_targets(nxt, torch.tensor([0.0, 0.0]), torch.tensor([0.0, 0.0]),
                                torch.tensor([0.0, 0.0]), ended=torch.tensor([1.0, 0.0]))
    assert y_q[0] == pytest.approx(0.9 * float(q_next[0].max()), abs=1e-6)
    assert y_p[0] == 0.0 and y_p[1] > 0.0


@pytest.mark.slow
def test_updates_move_q_and_p_towards_their_targets():
    agent = DQNAgent(DQNConfig(batch_size=8, lr=0.003, threads=1), seed=0)
    rng = np.random.default_rng(0)
    img = rng.integers(0, 255, (64, 64, 3), dtype=np.uint8)
    for _ in range(8):  # action 0 always succeeds at once
        agent.memory.add(img, 0, 1.0, img, True, True)
    q_before, p_before = agent.values(img[None])
    for _ in range(60):
        agent.update()
    q_after, p_after = agent.values(img[None])
    assert q_after[0, 0] > q_before[0, 0] + 0.1
    assert p_after[0, 0] > p_before[0, 0] + 0.1


@pytest.mark.slow
def test_short_training_run_end_to_end(tmp_path):
    env = ObjectSortingEnv(max_steps=TINY.max_steps)
    agent = DQNAgent(TINY, seed=3)
    before = [t.clone() for t in agent.net.parameters()]
    seen = []
    history = train(agent, env, episodes=4, seed=3, on_episode=seen.append)
    env.close()
    assert len(history) == 4 and seen == history
    assert agent.steps >= TINY.warmup_steps + 4 and agent.updates > 0
    assert agent.epsilon < 1.0
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.net.parameters(),
                                                     strict=True))
    for s in history:
        assert 1 <= s.length <= TINY.max_steps
        assert sum(s.q0) == pytest.approx(1.0, abs=1e-5) and len(s.p0) == 4

    agent.save(tmp_path)
    meta = json.loads((tmp_path / AGENT_FILE).read_text())
    assert meta["architecture"] == "paper-cnn" and meta["config"]["train_every"] == 2
    assert meta["config"]["epsilon_decay"] == 0.9995 and meta["config"]["memory_size"] == 128
    loaded = DQNAgent.load(tmp_path)
    obs = np.random.default_rng(1).integers(0, 255, (3, 64, 64, 3), dtype=np.uint8)
    assert np.allclose(loaded.q_values(obs), agent.q_values(obs))
    assert loaded.epsilon == agent.epsilon and loaded.episodes == 4
    # The service's path: build by name from the JSON spec, then load the safetensors.
    net = load_weights(build_network("paper-cnn", meta["spec"]),
                       (tmp_path / WEIGHTS_FILE).read_bytes())
    with torch.no_grad():
        q, p = net.forward_both(to_tensor(obs))
    assert np.allclose(q.numpy(), agent.q_values(obs), atol=1e-6)
    assert np.allclose(p.numpy(), agent.p_values(obs), atol=1e-6)


DEMO = Path(__file__).resolve().parents[2] / "xrl_core" / "demo" / "sorting" / "agent_00"


@pytest.mark.skipif(not DEMO.exists(), reason="no demo sorting agent shipped")
def test_the_demo_agent_loads_through_the_service_path_and_is_small():
    meta = json.loads((DEMO / AGENT_FILE).read_text())
    weights = (DEMO / WEIGHTS_FILE).read_bytes()
    assert meta["architecture"] == "paper-cnn" and len(weights) < 2_000_000
    net = load_weights(build_network("paper-cnn", meta["spec"]), weights)
    env = ObjectSortingEnv()
    obs, _ = env.reset(seed=0)
    env.close()
    with torch.no_grad():
        q, p = net.forward_both(to_tensor(obs))
    assert q.shape == (1, 4) and p is not None and torch.isfinite(q).all()
    assert DQNAgent.load(DEMO).episodes == meta["episodes"] > 0


def test_epsilon_can_decay_per_episode_instead_of_per_step():
    env = ObjectSortingEnv(max_steps=18)
    agent = DQNAgent(DQNConfig(warmup_steps=10, batch_size=4, decay_per="episode", threads=1))
    train(agent, env, episodes=2, seed=0)
    env.close()
    assert agent.epsilon == pytest.approx(0.9995**2)
    with pytest.raises(ValueError):
        DQNAgent(DQNConfig(decay_per="update"))
