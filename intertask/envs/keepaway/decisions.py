"""What Keepaway's players think in a cycle: the keepers' decisions and the takers' commands, compiled.

``keeper()`` of the benchmark players (:func:`keeper_think`): take in the see
if one arrived (asynchronous cycle B: after a decision on the prediction,
:func:`_decide_before_see`), search for the ball after a reset, and then

* with the ball: follow a pass of several kicks through, or decide --
  ask the keeper's policy (:mod:`.policies`) or, for an external keeper,
  return to the caller (the SMDP step: ``pending``, ``obs``, ``reward``);
* without it: intercept if the keeper believes itself fastest to the ball,
  else get open (:mod:`.benchmark_players`).

The takers' ``taker()`` (:func:`takers_think`) follows; in synchronous runs
the sees that arrive after the cycle's think are then taken in, and a keeper
in see phase 1 decides once more on its late see (:func:`decide_after_think`).
A decision whose command is never sent (before a see, after the think) is
still a real SMDP step.

``KeepawayConfig.extra_ball_decision`` switches on a diagnostic, not the
model: a second, unsent ball decision in one of the cases of
``benchmarks/diagnostics/decisions_per_cycle.py`` (:data:`EXTRA_DECISIONS`).
"""

from __future__ import annotations

import math

from intertask._jit import inlined, kernel
from intertask.envs.keepaway.beliefs import new_picture, say, searching
from intertask.envs.keepaway.benchmark_players import keeper_with_ball_command, keeper_without_ball_command, taker_command
from intertask.envs.keepaway.policies import POLICY_EXTERNAL, policy_action
from intertask.envs.keepaway.state import FASTEST_TO_RECOMPUTE, UNKNOWN_TIME, belief_view, set_cmd, view_of
from intertask.envs.keepaway.variables import keeper_state_vars
from intertask.players.interception import NOT_COMPUTED, fastest_teammate
from intertask.players.perception import cycle_letter, fresh_see, late_see, see_update, senses_of
from intertask.players.predict import CMD_NONE, hypot, is_ang_in_interval, kick_dist, player_model, uva_dir
from intertask.players.skills import turn_body_to_point
from intertask.sim.rcss.geometry import DEG, normalize_angle

# KeepawayConfig.extra_ball_decision: a second ball decision, unsent, where the model has one (diagnostic)
EXTRA_NONE = 0  # the model
EXTRA_THINK_AFTER = 1  # synchronous: the cycle's decision is sent, then one more on the same picture
EXTRA_THINK_BEFORE = 2  # synchronous: an unsent decision first, then the sent one
EXTRA_SEE_RACE = 3  # synchronous: THINK_AFTER in a cycle with a see of its own, THINK_BEFORE in one without
EXTRA_ASYNC_A = 4  # asynchronous: THINK_AFTER in cycle A only
EXTRA_DECISIONS = {"think-after": EXTRA_THINK_AFTER, "think-before": EXTRA_THINK_BEFORE, "see-race": EXTRA_SEE_RACE, "async-a": EXTRA_ASYNC_A}


@kernel
def _record_action(S, b, k, action):
    S.last_action[b, k] = action
    S.t_last_action[b, k] = S.cycle[b]


@kernel
def ball_action_command(p, cfg, S, b, k, action):
    """Record keeper ``k``'s ball action, work out its command and say it; returns the command.

    Alone, for a decision before a see that arrives later in the cycle (its
    command is never sent); :func:`apply_keeper_action` also sends it.
    """
    _record_action(S, b, k, action)
    V, vb = view_of(cfg, S, b, k)
    kind, v1, v2 = keeper_with_ball_command(player_model(p), V, vb, k, action, cfg.n_keepers, cfg.n_keepers + cfg.n_takers, S.kidx[b], S.dk[b])
    say(p, cfg, S, b, k, kind, v1, v2)
    return kind, v1, v2


@kernel
def apply_keeper_action(p, cfg, S, b, k, action):
    """Record keeper ``k``'s ball action of this cycle and turn it into a command."""
    kind, v1, v2 = ball_action_command(p, cfg, S, b, k, action)
    set_cmd(S, b, k, kind, v1, v2)


@kernel
def _search_ball(p, cfg, S, b, i):
    """searchBall: turn about 60 degrees per cycle, towards the side the ball was last on."""
    V, vb = view_of(cfg, S, b, i)
    now = S.cycle[b]
    body = V.body[vb, i]
    px = V.pos[vb, i, 0]
    py = V.pos[vb, i, 1]
    if now - S.search[b, i, 0] > 3:
        a_ball = uva_dir(V.ball_pos[vb, 0] - px, V.ball_pos[vb, 1] - py)
        S.search[b, i, 1] = 1.0 if is_ang_in_interval(a_ball, body, normalize_angle(body + 180.0)) else -1.0
    S.search[b, i, 0] = now
    g = normalize_angle(body + 60.0 * S.search[b, i, 1]) * DEG
    kind, v1, v2 = turn_body_to_point(player_model(p), V, vb, i, px + math.cos(g), py + math.sin(g), 1)
    set_cmd(S, b, i, kind, v1, v2)


@kernel
def _decide_before_see(p, cfg, S, b, k):
    """The decision a keeper makes on its predicted picture, before a see that arrives later in
    the cycle (asynchronous runs, cycle B).  Its command is replaced by the next decision's, but
    it is a real SMDP step: the learner is asked, and the follow-through and the time of the last
    action are updated.  True when an external decision is needed."""
    if S.episode_start[b] == S.cycle[b]:
        say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)
        return False  # confidences were just reset: the player would only search
    return _decide_unsent(p, cfg, S, b, k, False)


@kernel
def decide_after_think(p, cfg, S, b, k):
    """The decision a keeper makes on a see that reached it after the cycle's think
    (synchronous runs, phase 1, cycle B; see ``perception.late_see``).

    The UvA client decides on every new see (``KeepawayPlayer::mainLoop``), but it has sent this
    cycle's commands with its ``(done)`` and sends at most one set a cycle, so the command is
    never sent; like the decision before a see it is a real SMDP step, and a pass chosen here is
    what the next cycle's decision follows through.  It says nothing either: the keeper said its
    message with the think's decision.  True when an external decision is needed."""
    say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)  # marks this cycle's message, if the think's decision did not
    return _decide_unsent(p, cfg, S, b, k, True)


@kernel
def _decide_unsent(p, cfg, S, b, k, keeps_fastest):
    """keeper() for a decision whose command is never sent (see the two callers): only a ball
    decision leaves a trace (the SMDP step, the follow-through, the say message) -- and, with
    ``keeps_fastest`` (a decision on a see), the answer to who is fastest, which the next cycle,
    without a see of its own, goes on with (see new_picture)."""
    V, vb = view_of(cfg, S, b, k)
    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) >= kick_dist(p):
        say(p, cfg, S, b, k, CMD_NONE, 0.0, 0.0)  # it would intercept or get open: no pass to announce
        if keeps_fastest and not searching(cfg, S, b, k):
            keeper_fastest_mate(p, cfg, S, b, k, V, vb)
        return False
    return _keeper_with_ball(p, cfg, S, b, k, False)


@kernel
def _keeper_with_ball(p, cfg, S, b, k, send):
    """keeperWithBall: follow a pass through, or ask the policy; ``send`` the command or not.

    True when an external decision is needed first (``pre_see`` marks one whose command will
    not be sent)."""
    now = S.cycle[b]
    t_last = S.t_last_action[b, k]
    if t_last != UNKNOWN_TIME and t_last == now - 1 and S.last_action[b, k] > 0:
        action = S.last_action[b, k]  # follow-through of a pass
    else:
        V, vb = view_of(cfg, S, b, k)
        keeper_state_vars(V, vb, cfg.n_keepers, cfg.n_takers, S.obs[b], S.kidx[b], S.tidx[b], S.dk[b], S.dt[b])
        if S.policy[k] == POLICY_EXTERNAL:
            S.pending[b] = k
            S.pre_see[b] = 0 if send else 1
            S.reward[b] = -1 if t_last == UNKNOWN_TIME else now - t_last
            return True
        action = policy_action(cfg, S, b, k)
    if send:
        apply_keeper_action(p, cfg, S, b, k, action)
    else:
        ball_action_command(p, cfg, S, b, k, action)
    return False


@kernel
def _keeper_with_ball_twice(p, cfg, S, b, k):
    """Diagnostic, not the model: the ball decision of :func:`keeper_think` with a second, unsent
    one in the case ``cfg.extra_ball_decision`` names (see ``EXTRA_*``).  The added decision's
    own external answer is not asked for: the diagnostic plays built-in policies."""
    variant = cfg.extra_ball_decision
    if variant == EXTRA_THINK_AFTER or (variant == EXTRA_SEE_RACE and cfg.noisy and cfg.synch_mode and fresh_see(senses_of(S), b, k)):
        ext = _keeper_with_ball(p, cfg, S, b, k, True)
        if cfg.noisy and cfg.synch_mode and not ext:
            _keeper_with_ball(p, cfg, S, b, k, False)  # decided again after the think, unsent
        return ext
    if variant == EXTRA_THINK_BEFORE or variant == EXTRA_SEE_RACE:
        if cfg.noisy and cfg.synch_mode:
            _keeper_with_ball(p, cfg, S, b, k, False)  # decided on the sense_body, unsent
        return _keeper_with_ball(p, cfg, S, b, k, True)
    ext = _keeper_with_ball(p, cfg, S, b, k, True)  # EXTRA_ASYNC_A
    if variant == EXTRA_ASYNC_A and cfg.noisy and not cfg.synch_mode and cycle_letter(senses_of(S), b) == 0 and not ext:
        _keeper_with_ball(p, cfg, S, b, k, False)  # decided again on cycle A's see, unsent
    return ext


@inlined
def keeper_think(p, cfg, S, b, k):
    """keeper() for keeper k; True when an external decision is needed first."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    now = S.cycle[b]
    if S.kstage[b, k] == 0:
        S.kstage[b, k] = 2
        if _decide_before_see(p, cfg, S, b, k):
            S.phase[b] = k  # think again for this keeper after the answer
            return True
    if S.kstage[b, k] == 2:
        see_update(player_model(p), cfg, senses_of(S), belief_view(S), b, k)
        new_picture(cfg, S, b, k)
        S.cyc_cache[b * P + k, :, :] = NOT_COMPUTED
        S.kstage[b, k] = 1
    if searching(cfg, S, b, k):
        _search_ball(p, cfg, S, b, k)
        return False
    V, vb = view_of(cfg, S, b, k)
    if hypot(V.pos[vb, k, 0] - V.ball_pos[vb, 0], V.pos[vb, k, 1] - V.ball_pos[vb, 1]) < kick_dist(p):
        if cfg.extra_ball_decision != EXTRA_NONE:
            return _keeper_with_ball_twice(p, cfg, S, b, k)
        return _keeper_with_ball(p, cfg, S, b, k, True)
    fastest = keeper_fastest_mate(p, cfg, S, b, k, V, vb)
    kind, v1, v2 = keeper_without_ball_command(player_model(p), V, vb, k, fastest, N, P, cfg.length, cfg.width, now, S.cyc_cache, S.icpt_mem[b], k)
    set_cmd(S, b, k, kind, v1, v2)
    return False


@kernel
def keeper_fastest_mate(p, cfg, S, b, k, V, vb):
    """The keeper that keeper k, without the ball, takes as fastest to it in picture ``V[vb]``.

    Noisy mode answers from the kept answer while it is fresh and keeps a new one (see
    :func:`new_picture`); full state computes it afresh every time."""
    fastest = S.fastest_mate[b, k]
    if fastest == FASTEST_TO_RECOMPUTE:
        fastest = fastest_teammate(player_model(p), V, vb, k, cfg.n_keepers, cfg.n_keepers + cfg.n_takers, S.cyc_cache)
        if cfg.noisy:
            S.fastest_mate[b, k] = fastest
    return fastest


@inlined
def takers_think(p, cfg, S, b):
    """Takers think; then the sees that arrive after this cycle's think are taken in."""
    N = cfg.n_keepers
    P = N + cfg.n_takers
    now = S.cycle[b]
    for i in range(N, P):
        if searching(cfg, S, b, i):
            _search_ball(p, cfg, S, b, i)
            continue
        V, vb = view_of(cfg, S, b, i)
        kind, v1, v2 = taker_command(player_model(p), V, vb, i, N, P, now, S.cyc_cache, S.icpt_mem[b], i, S.tidx[b], S.dt[b])
        set_cmd(S, b, i, kind, v1, v2)
    if cfg.noisy and cfg.synch_mode:
        Bel = belief_view(S)
        E = senses_of(S)
        for i in range(P):  # sees that arrive after this cycle's think (applied before the next one)
            if late_see(E, b, i):
                see_update(player_model(p), cfg, E, Bel, b, i)
                new_picture(cfg, S, b, i)
                S.cyc_cache[b * P + i, :, :] = NOT_COMPUTED  # answers of the estimate before this see
    S.phase[b] = N + 1
