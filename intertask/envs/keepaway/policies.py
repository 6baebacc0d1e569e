"""The keepers' benchmark policies: always hold, random, hand-coded (keepaway 0.6), compiled.

A keeper that can kick the ball decides between ``0 = hold`` and ``k =
pass(K{k+1})``.  Each keeper of a task has a policy code (``KeepawayState.policy``):
one of the three built-in policies below, played inside the compiled loop,
or :data:`POLICY_EXTERNAL`, whose decisions the caller makes (the SMDP
interface: :func:`.cycle.advance` returns ``EV_DECISION``).
"""

from __future__ import annotations

from intertask._jit import kernel
from intertask.rng import randint

POLICY_HOLD = 0
POLICY_RANDOM = 1
POLICY_HAND = 2
POLICY_EXTERNAL = 3
POLICY_CODES = {"hold": POLICY_HOLD, "random": POLICY_RANDOM, "hand": POLICY_HAND, "external": POLICY_EXTERNAL}


@kernel
def hand_coded_action(state, n_keepers, n_takers):
    """HandCodedAgent::handCoded: hold unless the nearest taker is within 5 m, then the best
    of hold (score 90) and pass(Ki) scored 4 * min_dist(Ki,T) + min_ang(Ki,K1,T)."""
    n = n_keepers
    m = n_takers
    if state[n] > 5.0:  # dist(K1,T1)
        return 0
    dist_base = 1 + (n - 1) + m + (n - 1) + m
    ang_base = dist_base + (n - 1)
    best = 0
    best_score = 90.0
    for i in range(1, n):
        score = 4.0 * state[dist_base + i - 1] + state[ang_base + i - 1]
        if score > best_score:
            best_score = score
            best = i
    return best



@kernel
def policy_action(cfg, S, b, k):
    """The action of keeper ``k``'s built-in policy in world ``b`` (``S.obs[b]`` holds its state variables)."""
    pol = S.policy[k]
    if pol == POLICY_HOLD:
        return 0
    if pol == POLICY_RANDOM:
        return randint(S.rng, b, cfg.n_keepers)
    return hand_coded_action(S.obs[b], cfg.n_keepers, cfg.n_takers)
