"""Keepaway's compiled core: the cycle of a batch of worlds and the SMDP step.

The task is split by concern: :mod:`.state` (the settings and the arrays),
:mod:`.referee`, :mod:`.beliefs` (the players' world models between
perception and decision), :mod:`.decisions` (what the players think),
:mod:`.policies` (the keepers' benchmark policies); this module runs them,
and is what callers use: :func:`make_state`, :func:`advance` (the SMDP step
of one world), :func:`run_episodes` and :func:`run_cycles` (batches with the
internal policies), and the codes they report -- ``EV_*`` events and the
referee's ``ENDED_*`` endings.

One cycle of world ``b`` (:func:`advance`):

1. perception (:func:`_begin_cycle`): each player's world model predicts the
   new cycle and takes in a see or a heard pass (noisy mode);
2. every keeper thinks (:func:`.decisions.keeper_think`); a keeper that can
   kick the ball makes a *decision* -- hold or pass(k) -- unless it is
   following through a pass that needs several kicks; a keeper whose policy
   is ``POLICY_EXTERNAL`` hands that decision to the caller (:func:`advance`
   returns ``EV_DECISION``);
3. every taker thinks; in synchronous runs late sees are taken in, and a
   keeper may decide once more on one;
4. the commands are executed with the server's rules (whole-number power and
   direction, as the UvA client sends them), every object moves, collisions
   are resolved (:func:`_finish_cycle`);
5. the referee (:func:`.referee.referee`) ends the episode when the ball has
   left the region ("o") or a taker has had the ball within 1.085 m for the
   turnover count ("t"), logs it, resets the field and the next episode
   starts in the same cycle;
6. stamina is updated.

The SMDP reward of a keeper's decision is the number of cycles since that
keeper's previous ball action (follow-through kicks count as actions, as in
the benchmark); the terminal reward of an episode is the cycles from the
keeper's last action to the episode's end.
"""

from __future__ import annotations

from numba import njit

from intertask._jit import inlined, kernel
from intertask.envs.keepaway.beliefs import hear_pass, new_picture
from intertask.envs.keepaway.decisions import apply_keeper_action, ball_action_command, decide_after_think, keeper_think, takers_think
from intertask.envs.keepaway.referee import ENDED_LIMIT, ENDED_OUT, ENDED_TAKEN, referee, reset_all
from intertask.envs.keepaway.state import KeepawayConfig, KeepawayState, belief_view, new_state, world_of
from intertask.players.interception import NOT_COMPUTED, fastest_opponent
from intertask.players.perception import cycle_letter, fresh_see, late_see, predict_belief, see_update, senses_of
from intertask.players.predict import CMD_DASH, CMD_KICK, CMD_NONE, CMD_TURN, player_model
from intertask.sim.rcss.params import ServerParams
from intertask.sim.rcss.physics import collisions, dash, kick, move_objects, turn, update_stamina

__all__ = ["EV_LIMIT", "EV_DECISION", "EV_EPISODE_END", "EV_BAD_ACTION", "ENDED_OUT", "ENDED_TAKEN", "ENDED_LIMIT", "make_state", "advance", "run_episodes", "run_cycles"]

EV_LIMIT = 0  # the cycle budget of the call ran out
EV_DECISION = 1  # an external keeper must choose an action (see ``pending``, ``obs``, ``reward``)
EV_EPISODE_END = 2  # an episode ended (see ``last_duration``, ``last_taken``: one of ENDED_*, ``end_reward``)
EV_BAD_ACTION = -1


def make_state(p: ServerParams, cfg: KeepawayConfig, n_worlds: int, seed: int, policies, first_world: int = 0) -> KeepawayState:
    """A batch of Keepaway worlds, each reset to the start of its first episode (``policies``: one code per keeper)."""
    S = new_state(p, cfg, n_worlds, seed, policies, first_world)
    reset_all(p, cfg, S)
    return S


@inlined
def _begin_cycle(p, cfg, S, b):
    P = cfg.n_keepers + cfg.n_takers
    if cfg.noisy:
        Bel = belief_view(S)
        E = senses_of(S)
        k = player_model(p)
        for i in range(P):
            r = b * P + i
            fastest = -1
            see = fresh_see(E, b, i)
            if not see:
                # The opponent heuristic needs the fastest opponent of the old estimate: the
                # cache still holds last cycle's answers, computed on exactly that estimate.
                if i < cfg.n_keepers:
                    fastest = fastest_opponent(k, Bel, r, cfg.n_keepers, P, S.cyc_cache)
                else:
                    fastest = fastest_opponent(k, Bel, r, 0, cfg.n_keepers, S.cyc_cache)
            predict_belief(k, cfg, E, Bel, b, i, fastest)
            if see and i < cfg.n_keepers and _see_after_sense(cfg, E, b):
                S.kstage[b, i] = 0  # this keeper decides once on the prediction, then on the see
                hear_pass(cfg, S, Bel, b, i)  # heard with the sense_body, before that see
            elif see:
                see_update(k, cfg, E, Bel, b, i)
                new_picture(cfg, S, b, i)
            elif i < cfg.n_keepers:
                hear_pass(cfg, S, Bel, b, i)
            S.cyc_cache[r, :, :] = NOT_COMPUTED
    else:
        S.cyc_cache[b, :, :] = NOT_COMPUTED
    S.phase[b] = 0


@njit(cache=True, inline="always")
def _see_after_sense(cfg, E, b):
    """Asynchronous runs (every player in phase 4): the see of cycle B arrives 50 ms after its
    sense_body, and the UvA player decides after each message -- twice that cycle."""
    return not cfg.synch_mode and cycle_letter(E, b) == 1


@njit(cache=True, inline="always")
def _back_dash_by_v9_rule(cfg, S, b, i):
    """Diagnostic (``cfg.back_dash_paths``), never in the model: player i is a keeper whose dash has
    a negative power and comes from a skill path whose tag (``players.skills.DASH_*``) is chosen."""
    if cfg.back_dash_paths == 0 or i >= cfg.n_keepers or S.cmd_v1[b, i] >= 0.0:
        return False
    return (cfg.back_dash_paths >> int(S.cmd_v2[b, i])) & 1 == 1


@inlined
def _finish_cycle(p, cfg, S, b):
    """Commands run, the world moves, the referee judges. True at an episode end."""
    P = cfg.n_keepers + cfg.n_takers
    W = world_of(S)
    for i in range(P):
        kind = S.cmd_kind[b, i]
        if S.hold_back[b, i]:
            S.hold_back[b, i] = 0
            kind = CMD_NONE
        S.kick_failed[b, i] = 0
        S.last_kind[b, i] = kind
        S.last_v1[b, i] = S.cmd_v1[b, i]
        S.last_v2[b, i] = S.cmd_v2[b, i]
        # the UvA client prints commands with %d: power and direction truncate towards zero
        if kind == CMD_TURN:
            turn(p, W, b, i, float(int(S.cmd_v1[b, i])))
        elif kind == CMD_DASH:
            dash(p, W, b, i, float(int(S.cmd_v1[b, i])), 0.0, _back_dash_by_v9_rule(cfg, S, b, i))
        elif kind == CMD_KICK:
            if kick(p, W, b, i, float(int(S.cmd_v1[b, i])), float(int(S.cmd_v2[b, i]))):
                new_picture(cfg, S, b, i)  # a performed kick makes UvA recompute its features
            elif cfg.noisy:
                # the ball was out of reach: sense_body's kick count does not move, so the
                # client leaves the kick out of its ball prediction (and may hold back, see hold_back)
                S.kick_failed[b, i] = 1
                S.last_kind[b, i] = CMD_NONE
        S.cmd_kind[b, i] = 0
    move_objects(p, W, b)
    collisions(p, W, b)
    S.cycle[b] += 1
    ended = referee(p, cfg, S, b)
    for i in range(P):
        update_stamina(p, W, b, i)
    S.phase[b] = -1
    return ended


@kernel
def advance(p, cfg, S, b, action, max_cycles):
    """Run world ``b`` to its next event; ``action`` answers a pending decision (else ignored).

    Returns EV_DECISION, EV_EPISODE_END, EV_LIMIT (``max_cycles`` cycles
    passed) or EV_BAD_ACTION (the action is outside 0..N-1; nothing changed).
    """
    N = cfg.n_keepers
    if S.pending[b] >= 0:
        if action < 0 or action >= N:
            return EV_BAD_ACTION
        k = S.pending[b]
        S.pending[b] = -1
        if S.pre_see[b]:
            S.pre_see[b] = 0
            ball_action_command(p, cfg, S, b, k, action)  # its command would be replaced by the next decision's
        else:
            apply_keeper_action(p, cfg, S, b, k, action)
    start = S.cycle[b]
    while S.cycle[b] - start < max_cycles:
        if S.phase[b] < 0:
            _begin_cycle(p, cfg, S, b)
        while S.phase[b] < N:
            k = S.phase[b]
            S.phase[b] = k + 1
            if keeper_think(p, cfg, S, b, k):
                return EV_DECISION
        if S.phase[b] == N:
            takers_think(p, cfg, S, b)
        while S.phase[b] <= 2 * N:  # phase N + 1 + k: keeper k's decision on a see after the think
            k = S.phase[b] - N - 1
            S.phase[b] += 1
            if cfg.noisy and cfg.synch_mode and late_see(senses_of(S), b, k) and decide_after_think(p, cfg, S, b, k):
                return EV_DECISION
        if _finish_cycle(p, cfg, S, b):
            return EV_EPISODE_END
    return EV_LIMIT


@kernel
def run_episodes(p, cfg, S, n_episodes, durations, taken, max_cycles):
    """Play ``n_episodes`` more episodes in every world with the keepers' internal policies.

    Writes episode e of world b to ``durations[b, e]`` (cycles) and
    ``taken[b, e]`` (ENDED_OUT, ENDED_TAKEN or ENDED_LIMIT); stops a world early after
    ``max_cycles`` cycles.  Returns the number of cycles simulated.
    """
    total = 0
    for b in range(S.ball_pos.shape[0]):
        done = 0
        start = S.cycle[b]
        while done < n_episodes and S.cycle[b] - start < max_cycles:
            ev = advance(p, cfg, S, b, 0, max_cycles - (S.cycle[b] - start))
            if ev == EV_EPISODE_END:
                durations[b, done] = S.last_duration[b]
                taken[b, done] = S.last_taken[b]
                done += 1
            elif ev == EV_DECISION:  # an external keeper in an internal run: hold
                advance(p, cfg, S, b, 0, 0)
        total += S.cycle[b] - start
    return total


@kernel
def run_cycles(p, cfg, S, n_cycles):
    """Advance every world by ``n_cycles`` cycles with the internal policies; returns episodes ended."""
    ended = 0
    for b in range(S.ball_pos.shape[0]):
        stop = S.cycle[b] + n_cycles
        while S.cycle[b] < stop:
            ev = advance(p, cfg, S, b, 0, stop - S.cycle[b])
            if ev == EV_EPISODE_END:
                ended += 1
            elif ev == EV_DECISION:
                advance(p, cfg, S, b, 0, 0)
    return ended
