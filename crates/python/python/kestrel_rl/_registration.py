"""Registration of kestrel's environments with Gymnasium."""

import gymnasium as gym

#: The ids this package registers, with the classes behind them.
ENVIRONMENTS = {
    "kestrel/HelicopterHover-v0": "HelicopterHover",
    "kestrel/QuadrupedWalk-v0": "QuadrupedWalk",
}


def register_envs() -> None:
    """Register ``kestrel/HelicopterHover-v0`` and ``kestrel/QuadrupedWalk-v0`` (once).

    Each truncates its own episodes (no ``TimeLimit`` wrapper); ``gymnasium.make_vec``
    steps them all in Rust unless asked for ``vectorization_mode="sync"`` or ``"async"``.
    """
    for env_id, name in ENVIRONMENTS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=f"kestrel_rl.envs:{name}Env",
            vector_entry_point=f"kestrel_rl.envs:{name}VecEnv",
        )
