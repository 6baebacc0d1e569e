"""The Keepaway players' world models in the batch state: the parts between perception and decision.

:mod:`intertask.players.perception` emulates one UvA world model (predict,
see, hear); this module keeps the bookkeeping of Keepaway's players around
it, per world ``b`` and player ``i``:

* :func:`searching` -- after an episode's reset, a player whose first cycle
  brings no see searches for the ball (its confidences were reset);
* :func:`new_picture` -- a see, a heard ball or the player's own performed
  kick makes the answers the client keeps between sees stale
  (``KeepawayState.fastest_mate``);
* :func:`say` / :func:`hear_pass` -- the keepers' say messages of a pass and
  a teammate's hearing of one, the only message that moves an estimate.
"""

from __future__ import annotations

from intertask._jit import kernel
from intertask.envs.keepaway.state import FASTEST_TO_RECOMPUTE, view_of
from intertask.players.perception import SAY_VEL, SAY_X, SAY_Y, fresh_see, pass_message, say_decode, takes_heard_ball
from intertask.players.predict import CMD_KICK
from intertask.rng import randint


@kernel
def searching(cfg, S, b, i):
    """Noisy mode: player i's confidences were reset and this first cycle brought it no see."""
    return cfg.noisy and S.episode_start[b] == S.cycle[b] and not fresh_see(S, b, i)


@kernel
def new_picture(cfg, S, b, i):
    """Keeper i's world model changed beyond its own prediction: a see, a heard ball, its own kick.

    UvA's ``getFastestInSetTo`` keeps its answer as a *feature* stamped with
    the times of the last see and of the last heard information it used, and
    answers from it again until either is newer or the client's own kick was
    performed (``WorldModel::isFeatureRelevant``).  So in a cycle with none of
    these -- one cycle in three, without a see -- a keeper without the ball
    goes on with the teammate it found fastest last cycle: a receiver that did
    not hear the pass gets open for one more cycle before it runs for the ball.
    """
    if i < cfg.n_keepers:
        S.fastest_mate[b, i] = FASTEST_TO_RECOMPUTE


@kernel
def say(p, cfg, S, b, k, kind, v1, v2):
    """Keeper k's say message of this cycle, made after its first decision of the cycle.

    The benchmark players say something every cycle (``shallISaySomething``
    with hear_decay 1), once: a second decision in the same cycle (before and
    after a see) says nothing new.  Only a pass is kept -- the ball after the
    kick, as the keeper predicts it -- because it is the only message a
    teammate's world model takes (see ``hear_pass``).  Noisy mode only.
    Called by the ball decisions (the only ones that kick) and, to mark the
    cycle as said, by a decision before a see that did not kick and by a
    decision after the think; a keeper that does not say in a cycle is not
    heard the next.
    """
    now = S.cycle[b]
    if not cfg.noisy or S.said_cycle[b, k] == now:
        return
    S.said_cycle[b, k] = now
    S.said_pass[b, k] = 0
    if kind != CMD_KICK or S.hold_back[b, k]:
        return  # no kick, or the client holds this cycle's commands back, its say message with them
    V, r = view_of(cfg, S, b, k)
    is_pass, x, y, vx, vy = pass_message(p, V, r, k, v1, v2)
    if is_pass:  # kept as the listeners will read it
        S.said_pass[b, k] = 1
        S.said_ball[b, k, 0] = say_decode(x, SAY_X[0], SAY_X[1])
        S.said_ball[b, k, 1] = say_decode(y, SAY_Y[0], SAY_Y[1])
        S.said_ball[b, k, 2] = say_decode(vx, SAY_VEL[0], SAY_VEL[1])
        S.said_ball[b, k, 3] = say_decode(vy, SAY_VEL[0], SAY_VEL[1])


@kernel
def hear_pass(cfg, S, Bel, b, i):
    """Keeper i, with no see of this cycle yet, hears last cycle's messages of its teammates.

    rcssserver delivers a player one teammate message a cycle in full
    (hear_max 1), chosen at random among those said (``AudioSenderPlayerv8``),
    and every teammate says one, so a given teammate is heard with
    probability 1 / (keepers - 1).  UvA's ``WMBallInfo::process`` takes a
    heard pass if the observer has no change information of the ball this
    cycle (here: no see yet; a see that loses that information beyond 20 m
    is not counted), its estimate of the ball's velocity is more than
    0.3 m/cycle off and the ball is more than 3 m away; the estimate then
    becomes the announced ball.  The random draw is made only when some teammate's pass
    would be taken, so the rest of the run does not depend on it.
    """
    N = cfg.n_keepers
    r = b * (N + cfg.n_takers) + i
    then = S.cycle[b] - 1
    wanted = 0  # bit j: teammate j's pass of last cycle would be taken
    for j in range(N):
        if j != i and S.said_cycle[b, j] == then and S.said_pass[b, j] == 1 and takes_heard_ball(Bel, r, i, S.said_ball[b, j, 2], S.said_ball[b, j, 3]):
            wanted |= 1 << j
    if wanted == 0:
        return
    h = randint(S.rng, b, N - 1)
    j = h if h < i else h + 1  # the teammate whose message came through
    if (wanted >> j) & 1:
        new_picture(cfg, S, b, i)
        Bel.ball_pos[r, 0] = S.said_ball[b, j, 0]
        Bel.ball_pos[r, 1] = S.said_ball[b, j, 1]
        Bel.ball_vel[r, 0] = S.said_ball[b, j, 2]
        Bel.ball_vel[r, 1] = S.said_ball[b, j, 3]
