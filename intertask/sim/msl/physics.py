"""The compiled step of the Middle Size League world: many independent worlds at once.

One call advances every world of a batch by one 33 ms control cycle, in
``substeps`` integration steps.  Per step, for a robot given the command
``(v_x, v_y, omega)`` in its own frame (y forward, x to its right, seed 003
§4.6.2):

1. **acceleration clip** (CAMBADA's slope filter): the change of the linear
   velocity vector is clipped to ``linear_accel * dt`` keeping its
   direction, the change of omega to ``angular_accel * dt``;
2. **wheel saturation**: wheel i's setpoint is
   ``gain * (2 (v_x cos a_i + v_y sin a_i) + r omega)``; when the largest
   exceeds ``setpoint_limit`` the whole velocity is scaled down by the same
   factor (direction and curvature kept), as the CAMBADA motion code does;
3. the robot moves with that velocity (the heading advanced by omega, the
   position by the robot-frame velocity turned by the mid-step heading);
4. the **ball**: a free ball rolls and loses ``ball_damping`` of its speed
   per 0.01 s; it is engaged when it lies within ``grab_distance`` of the
   robot's centre, within ``grab_angle`` of its front, and moves at most
   ``grab_speed`` relative to the robot.  An engaged ball rides at
   ``hold_distance`` in front of the robot.  It is lost when the
   acceleration it needs to stay there, less what the robot's body can push
   (forward only), exceeds ``grip_accel``; it then rolls on with the
   velocity it had.  The grabber takes only a ball that comes towards
   the robot or rests against it, not one moving away (just bounced off);
   a taken ball moves with the hold point (the robot's velocity and turn);
5. the robot's **body**: a free ball the grabber does not take and that
   comes closer than ``hold_distance`` (centre to centre) is put back on
   that circle, and the part of its velocity towards the robot, relative
   to the robot, is reversed and scaled by ``body_restitution`` (0.9, the
   CAMBADA simulator's ODE ``bounce``); the sideways part is kept (no
   friction).  Without it a ball passed through the robot.

Arrays (B worlds): ``robot (B, 6)`` = x, y, heading (world angle of the
robot's forward axis), v_x, v_y (robot frame, m/s), omega (rad/s);
``ball (B, 4)`` = x, y, v_x, v_y (world frame); ``engaged (B,)`` 0/1.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from intertask.sim.msl.params import MSLParams

# robot state columns
X, Y, HEADING, VX, VY, OMEGA = range(6)
# ball state columns
BX, BY, BVX, BVY = range(4)


@njit(cache=True, inline="always")
def wrap_angle(a):
    """``a`` wrapped to (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


@njit(cache=True)
def saturate(vx, vy, omega, wheel_angles, gain, radius, limit):
    """The velocity after wheel saturation: scaled down whole when a wheel's setpoint exceeds ``limit``."""
    largest = 0.0
    for k in range(wheel_angles.size):
        a = wheel_angles[k]
        s = abs(gain * (2.0 * (vx * math.cos(a) + vy * math.sin(a)) + radius * omega))
        if s > largest:
            largest = s
    if largest > limit:
        f = limit / largest
        return vx * f, vy * f, omega * f
    return vx, vy, omega


@njit(cache=True)
def step_cycle(robot, ball, engaged, command, wheel_angles, consts):
    """Advance every world by one control cycle under ``command (B, 3)`` (see the module docstring)."""
    substeps = int(consts[0])
    dt = consts[1]
    gain, radius, limit = consts[2], consts[3], consts[4]
    dv_max, dw_max = consts[5] * dt, consts[6] * dt
    decay = consts[7]
    grab_d, grab_a, grab_v, hold_d, grip = consts[8], consts[9], consts[10], consts[11], consts[12]
    bounce = consts[13]
    for b in range(robot.shape[0]):
        for _ in range(substeps):
            # 1. acceleration clip towards the command
            dvx = command[b, 0] - robot[b, VX]
            dvy = command[b, 1] - robot[b, VY]
            n = math.sqrt(dvx * dvx + dvy * dvy)
            if n > dv_max:
                dvx *= dv_max / n
                dvy *= dv_max / n
            dw = min(max(command[b, 2] - robot[b, OMEGA], -dw_max), dw_max)
            # 2. wheel saturation
            vx, vy, w = saturate(robot[b, VX] + dvx, robot[b, VY] + dvy, robot[b, OMEGA] + dw, wheel_angles, gain, radius, limit)
            # 3. move: the robot frame's y axis points along the heading, its x axis to the right
            h_mid = robot[b, HEADING] + 0.5 * w * dt
            ch, sh = math.cos(h_mid), math.sin(h_mid)
            robot[b, X] += (vy * ch + vx * sh) * dt
            robot[b, Y] += (vy * sh - vx * ch) * dt
            robot[b, HEADING] = wrap_angle(robot[b, HEADING] + w * dt)
            robot[b, VX], robot[b, VY], robot[b, OMEGA] = vx, vy, w
            # 4. the ball
            h = robot[b, HEADING]
            fx, fy = math.cos(h), math.sin(h)  # the robot's forward axis in the world
            rvx, rvy = vy * fx + vx * fy, vy * fy - vx * fx  # the robot's world velocity
            if engaged[b]:
                hx, hy = robot[b, X] + hold_d * fx, robot[b, Y] + hold_d * fy
                nvx, nvy = (hx - ball[b, BX]) / dt, (hy - ball[b, BY]) / dt
                ax, ay = (nvx - ball[b, BVX]) / dt, (nvy - ball[b, BVY]) / dt
                # the needed acceleration in the robot frame; the body pushes forward, the grabber pulls the rest
                a_fwd = ax * fx + ay * fy
                a_side = ax * fy - ay * fx
                pull_fwd = min(a_fwd, 0.0)
                if math.sqrt(pull_fwd * pull_fwd + a_side * a_side) > grip:
                    engaged[b] = 0  # lost: it rolls on with the velocity it had
                    ball[b, BX] += ball[b, BVX] * dt
                    ball[b, BY] += ball[b, BVY] * dt
                    _body_contact(robot, ball, b, rvx, rvy, fx, fy, hold_d, bounce)
                else:
                    ball[b, BX], ball[b, BY], ball[b, BVX], ball[b, BVY] = hx, hy, nvx, nvy
            else:
                ball[b, BVX] *= decay
                ball[b, BVY] *= decay
                ball[b, BX] += ball[b, BVX] * dt
                ball[b, BY] += ball[b, BVY] * dt
                ex, ey = ball[b, BX] - robot[b, X], ball[b, BY] - robot[b, Y]
                d = math.sqrt(ex * ex + ey * ey)
                ux, uy = ball[b, BVX] - rvx, ball[b, BVY] - rvy  # the ball's velocity relative to the robot
                # a ball moving away from the robot (one just bounced off it) is not taken
                if d < grab_d and abs(wrap_angle(math.atan2(ey, ex) - h)) < grab_a and math.sqrt(ux * ux + uy * uy) <= grab_v \
                        and ux * ex + uy * ey <= 0.0:
                    engaged[b] = 1
                    ball[b, BX], ball[b, BY] = robot[b, X] + hold_d * fx, robot[b, Y] + hold_d * fy
                    # the velocity of the hold point: the robot's, plus its turn (omega x r)
                    ball[b, BVX], ball[b, BVY] = rvx - w * hold_d * fy, rvy + w * hold_d * fx
                else:
                    _body_contact(robot, ball, b, rvx, rvy, fx, fy, hold_d, bounce)


@njit(cache=True, inline="always")
def _body_contact(robot, ball, b, rvx, rvy, fx, fy, hold_d, bounce):
    """Step 5: a free ball inside the body's circle is put back on it, its approach reversed (x bounce)."""
    ex, ey = ball[b, BX] - robot[b, X], ball[b, BY] - robot[b, Y]
    d = math.sqrt(ex * ex + ey * ey)
    if d >= hold_d:
        return
    nx, ny = (ex / d, ey / d) if d > 0.0 else (fx, fy)  # a ball at the very centre is put in front
    ball[b, BX], ball[b, BY] = robot[b, X] + hold_d * nx, robot[b, Y] + hold_d * ny
    approach = (ball[b, BVX] - rvx) * nx + (ball[b, BVY] - rvy) * ny
    if approach < 0.0:
        ball[b, BVX] -= (1.0 + bounce) * approach * nx
        ball[b, BVY] -= (1.0 + bounce) * approach * ny


def kernel_constants(p: MSLParams) -> tuple[np.ndarray, np.ndarray]:
    """The wheel angles and the scalar constants in the order :func:`step_cycle` reads them."""
    consts = np.array(
        [p.substeps, p.dt, p.setpoint_gain, p.robot_radius, p.setpoint_limit, p.linear_accel, p.angular_accel,
         p.ball_decay, p.grab_distance, p.grab_angle, p.grab_speed, p.hold_distance, p.grip_accel, p.body_restitution],
        dtype=np.float64,
    )
    return np.asarray(p.wheel_angles, dtype=np.float64), consts
