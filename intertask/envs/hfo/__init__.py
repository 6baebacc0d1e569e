"""Half Field Offense (HFO) on the rcssserver world: one striker, an empty goal or a goalie (seed 004).

* :mod:`.phases` -- the start positions of seed 004's curriculum (Table 2);
* :mod:`.core` -- the compiled referee, low-level features and built-in strikers;
* :mod:`.env` -- :class:`~.env.HalfFieldOffense`, the batched native interface, and
  :data:`~.env.ACTION_SET`, the four parameterized actions;
* :mod:`.gym_env` -- the Gymnasium face ``intertask/HalfFieldOffense-v0``;
* :mod:`.curriculum` -- a P-DDPG striker trained through phases, weights and replay carried;
* :mod:`.cli` -- ``intertask hfo eval`` and ``intertask hfo curriculum``.
"""
