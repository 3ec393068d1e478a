"""Gymnasium environments of AUH recovery (built on :mod:`hydro`); importing this registers them.

Example::

    import gymnasium, auh_gym
    env = gymnasium.make("auh_gym/AUHRecovery-v6")
    vec = gymnasium.make_vec("auh_gym/AUHRecovery-v6", num_envs=64)   # the native batched vector env
"""

from gymnasium.envs.registration import register, registry

ENV_IDS = {
    "auh_gym/AUHRecovery-v6": "configs/env/recovery.yaml",
    "auh_gym/AUHStationKeep-v6": "configs/env/station_keep.yaml",
    "auh_gym/AUHRecoveryCalm-v6": "configs/env/recovery_calm.yaml",
}
"""Every registered id and its default config (the one place of registration)."""

for _id, _cfg in ENV_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point="auh_gym.envs.recovery:AUHRecoveryEnv",
                 vector_entry_point="auh_gym.envs.recovery:AUHRecoveryVectorEnv", kwargs={"config": _cfg})
