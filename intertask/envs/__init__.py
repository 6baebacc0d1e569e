"""Tasks built on the soccer world (Keepaway N vs M).

Importing this package registers the Gymnasium id ``intertask/Keepaway-v0``
(single env :class:`~intertask.envs.keepaway.gym_env.KeepawayEnv`, native
vector env :class:`~intertask.envs.keepaway.gym_env.KeepawayVectorEnv`) when
gymnasium is installed.  Registration only records entry-point strings:
nothing is imported or compiled until an env is made.  Without importing
this package first, use ``gymnasium.make("intertask.envs:intertask/Keepaway-v0")``.
"""

GYMNASIUM_ID = "intertask/Keepaway-v0"


def _register_gymnasium() -> None:
    try:
        import gymnasium
    except ImportError:  # gymnasium is optional (the 'gym' extra)
        return
    if GYMNASIUM_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=GYMNASIUM_ID,
        entry_point="intertask.envs.keepaway.gym_env:KeepawayEnv",
        vector_entry_point="intertask.envs.keepaway.gym_env:KeepawayVectorEnv",
        nondeterministic=False,
    )


_register_gymnasium()

# Server Job Scheduling (intertask.envs.sjs): job_types=2|4, the action mask in info["action_mask"]
SJS_GYMNASIUM_ID = "intertask/ServerJobScheduling-v0"


def _register_sjs_gymnasium() -> None:
    try:
        import gymnasium
    except ImportError:
        return
    if SJS_GYMNASIUM_ID not in gymnasium.registry:
        gymnasium.register(id=SJS_GYMNASIUM_ID, entry_point="intertask.envs.sjs.gym_env:ServerJobSchedulingEnv", nondeterministic=False)


_register_sjs_gymnasium()

# Half Field Offense (intertask.envs.hfo): one striker, Tuple(Discrete(4), Box(6)) actions
HFO_GYMNASIUM_ID = "intertask/HalfFieldOffense-v0"


def _register_hfo_gymnasium() -> None:
    try:
        import gymnasium
    except ImportError:
        return
    if HFO_GYMNASIUM_ID not in gymnasium.registry:
        gymnasium.register(id=HFO_GYMNASIUM_ID, entry_point="intertask.envs.hfo.gym_env:HalfFieldOffenseEnv", nondeterministic=False)


_register_hfo_gymnasium()

# Middle Size League skills (intertask.envs.msl, seed 003): Discrete actions, reward = -cost
MSL_GYMNASIUM_IDS = {
    "intertask/MSLRotate-v0": "intertask.envs.msl.gym_env:MSLRotateEnv",
    "intertask/MSLDribble-v0": "intertask.envs.msl.gym_env:MSLDribbleEnv",
    "intertask/MSLReceive-v0": "intertask.envs.msl.gym_env:MSLReceiveEnv",
}


def _register_msl_gymnasium() -> None:
    try:
        import gymnasium
    except ImportError:
        return
    for env_id, entry_point in MSL_GYMNASIUM_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, nondeterministic=False)


_register_msl_gymnasium()
