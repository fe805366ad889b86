"""A world episode through relkin.sim: gymnasium-style reset/step with
relational observations, an agent that chooses and learns, determinism by
seed."""

import relkin
from relkin.sim import Agent, ChainWorld, FurnitureWorld


def _episode(world, agent, seed, steps=25):
    obs, info = world.reset(seed=seed)
    trace = []
    for _ in range(steps):
        assert info["actions"], "a world always offers actions"
        a = agent.choose(obs, info["actions"])
        assert a in info["actions"]
        nobs, reward, terminated, truncated, info = world.step(a)
        assert isinstance(nobs, relkin.State) and isinstance(reward, float)
        assert truncated is False
        agent.learn(obs, a, nobs, reward)
        trace.append((a, str(nobs), reward, tuple(info["new_joints"])))
        obs = nobs
        if terminated:
            break
    return trace


def test_a_chain_episode_finds_joints_and_the_agent_learns_rules():
    world = ChainWorld(3, seed=7)
    obs, info = world.reset(seed=7)
    assert obs.vocabulary is world.vocabulary
    assert info["joints"] >= 1 and info["parts"] == 3
    agent = Agent(world, "ts", seed=1)
    trace = _episode(world, agent, seed=7)
    assert trace
    assert any(t[3] for t in trace), "pushing boxes reveals joints"
    assert sum(t[2] for t in trace) > 0
    assert agent.model_size >= 1
    # Same seeds, same episode.
    world2 = ChainWorld(3, seed=7)
    again = _episode(world2, Agent(world2, "ts", seed=1), seed=7)
    assert again == trace
    # An agent works on states of its own world's vocabulary only.
    try:
        Agent(world2, "ts").choose(obs, info["actions"])
    except ValueError as e:
        assert "another vocabulary" in str(e)
    else:
        raise AssertionError("a state of another world was accepted")


def test_a_furniture_episode_with_a_random_agent():
    world = FurnitureWorld(seed=3)
    trace = _episode(world, Agent(world, "random", seed=2), seed=3, steps=10)
    assert 1 <= len(trace) <= 10
