"""Soccer-server client models: what the benchmark players (UvA Trilearn, keepaway 0.6) believe and do.

Shared by the tasks on the 2D soccer world (Keepaway; Half Field Offense to
come), compiled, and written for batches: every function reads a player's
*view* of the field (:class:`~intertask.players.predict.View`, row ``vb``)
rather than the true state, so the same code plays on the truth (full-state
observation) or on each player's emulated world model.

* :mod:`~intertask.players.predict` -- the client's own predictions: ball and
  player motion, commands that reach a point, cycles to a point, kicks;
* :mod:`~intertask.players.interception` -- who reaches the ball first
  (UvA's ``getFastestInSetTo``, ``predictNrCyclesToObject``);
* :mod:`~intertask.players.skills` -- the basic skills (``BasicPlayer.cc``):
  intercept, hold, kick to, get open, mark;
* :mod:`~intertask.players.perception` -- the UvA world model fed by what the
  server sends: see schedule, quantized vision, predictions between sees,
  heard messages.

What a task's players *decide* (Keepaway's keepers and takers, its
benchmark policies and state variables) belongs to the task, under
:mod:`intertask.envs`.  The server itself is :mod:`intertask.sim.rcss`.
"""
