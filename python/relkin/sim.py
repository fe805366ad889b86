"""The worlds of the ICRA 2014 experiments with a gymnasium-style interface,
and the experiments' agents.

``world.reset(seed)`` returns ``(observation, info)`` and ``world.step(action)``
returns ``(observation, reward, terminated, truncated, info)``; observations
are :class:`relkin.State` objects over ``world.vocabulary`` and
``info["actions"]`` lists the actions available (strings in the native
syntax, e.g. ``"push_right(31)"``).

>>> from relkin.sim import ChainWorld, Agent
>>> world = ChainWorld(3, seed=1)
>>> obs, info = world.reset(seed=1)
>>> agent = Agent(world, "ts", seed=1)
>>> a = agent.choose(obs, info["actions"])
>>> nobs, reward, terminated, truncated, info = world.step(a)
"""

from ._relkin import Agent, ChainWorld, FurnitureWorld

__all__ = ["Agent", "ChainWorld", "FurnitureWorld"]
