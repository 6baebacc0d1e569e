"""Keepaway N vs M: the task, its compiled core, and its standard faces.

* :mod:`.env` -- :class:`~.env.Keepaway`, the task object and its native
  SMDP interface (``next_event``, ``run_episodes``); start here.
* :mod:`.cycle` -- the compiled core: one cycle of a batch of worlds, the SMDP
  step (``advance``), the batch runners; built from :mod:`.state` (settings
  and arrays), :mod:`.referee`, :mod:`.beliefs` (the players' world models
  between perception and decision), :mod:`.decisions` (what the players
  think) and :mod:`.benchmark_players` (the keepers' and takers' behaviour).
* :mod:`.policies` -- the keepers' benchmark policies (hold, random, hand-coded).
* :mod:`.variables` -- the 4N + 2M - 3 state variables and the actions.
* :mod:`.gym_env`, :mod:`.pettingzoo_env` -- the Gymnasium and PettingZoo
  faces, both over :mod:`.batch`.
* :mod:`.evaluate`, :mod:`.training` -- benchmark evaluation and the
  compiled training loop of online learners.

The soccer-server client models the players are built from (world model,
predictions, skills) are :mod:`intertask.players`; the server's physics is
:mod:`intertask.sim.rcss`.
"""
