"""Server Job Scheduling (SJS): order a server's queue of jobs to maximise their total utility.

The second domain of seed 002 (§6; the task of Whiteson & Stone, JMLR 2006).

## Description

One server, one queue.  An episode starts with 100 jobs in the queue, all of
age 0.  At each of 200 timesteps the agent chooses a bin -- a (job type, age
range) pair -- and the server removes and processes the **oldest** job of
that bin; during each of the first 100 timesteps one new job, of a type drawn
uniformly at random, joins the back of the queue after the processing.  One
job leaves per timestep and at most one arrives, so the queue empties exactly
at the 200th timestep: every job of the episode is served and scored.
Source task: job types 1 and 2; target task: types 1 to 4.

## Observation

The number of queued jobs per (job type, age range): job ages 0-200 split
into 4 equal ranges (0-49, 50-99, 100-149, 150-199 timesteps), so 8 counts
with 2 job types and 16 with 4.  Named ``job{t}_age{lo}-{hi}``, type-major
(``job1_age0-49, job1_age50-99, ..., job2_age0-49, ...``), as seed 002 §6.1
numbers them.  With it comes the **action mask**: the non-empty bins.

## Action

A bin, in the same order (8 or 16 actions, ``serve_job{t}_age{lo}-{hi}``).
Only non-empty bins can be served: the native and compiled interfaces take
the mask as given (the baselines and networks choose among non-empty bins;
:class:`~intertask.envs.sjs.env.SJSBatch` refuses an empty bin with
ValueError); the Gymnasium face documents its own rule for an empty bin.

## Reward

The served job's utility, ``u_type(completion time)``: the completion time is
the timesteps from the job's creation to the end of the timestep that
processed it (1..200).  The curves u_1..u_4 are a pluggable, named set
(:mod:`.utilities`); the default ``provisional-v1`` is ours, since seed
002's Figure 4 is lost.  The agent does not see the curves.  An episode's
**score** is the sum of its 200 rewards (the papers' "utility").

## Episode end

After 200 timesteps, when the queue is empty (nothing is ever truncated or
left in the queue).

## Modules

* :mod:`.utilities` -- curve sets: the provisional default, files, validation
* :mod:`.core` -- the compiled kernels (queue, state, serving, whole episodes)
* :mod:`.env` -- :class:`ServerJobScheduling` (names, settings) and :class:`SJSBatch` (batched step API)
* :mod:`.evaluate` -- baselines (random, fifo, greedy) and network populations
  (:class:`intertask.networks.FeedForwardNetworks`), batched and seeded
* :mod:`.training` -- the generational trainer of population learners (NEAT), seed 002 §6's protocol
* :mod:`.gym_env` -- ``intertask/ServerJobScheduling-v0``
* :mod:`.task` -- the task registry entry;  :mod:`.cli` -- ``intertask sjs eval``;  :mod:`.plot` -- the curves' figure

Importing this package imports nothing heavy; the kernels compile on first use.
"""
