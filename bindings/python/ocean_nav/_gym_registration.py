"""The gymnasium registration of the environment, without importing it (``ocean_nav.env``
loads only when ``gymnasium.make`` makes one)."""

from __future__ import annotations

ENV_ID = "OceanNav-v0"
# At the default mission (6000 s at 20 s steps: 300 steps) an episode ends by the mission's own
# time limit first; this cap holds when a longer mission is passed (1000 steps).
MAX_EPISODE_STEPS = 1000


def register() -> None:
    """Registers ``OceanNav-v0`` (idempotent)."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="ocean_nav.env:OceanNavEnv", max_episode_steps=MAX_EPISODE_STEPS)
