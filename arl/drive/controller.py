"""The paper's affordance controller (appendix "Controller"), with our own gains.

Steering sees nothing but psi, the angle from the car's heading to the route point a
look-ahead distance L ahead (5 m; signs in docs/conventions.md: psi's is steer's).
Steering psi to zero is a pursuit of that point: an offset from the lane centre
turns up in psi (a car 0.5 m left of the centre line has psi = atan(0.5 / L)), so P
alone holds the lane on straights, and in a bend of radius R the point ahead lies
L / (2R) off the nose, which a P gain near pure pursuit's, 2 * wheelbase / L per rad
of wheel angle (steer about 1.9 per rad here), turns into the bend's own curvature.
The D term damps the swing out of a junction turn, where psi jumps as the point ahead
leaves the turn; the I term (on psi, frozen while the car stands, so waiting at a
light winds nothing up) takes out what a gain away from pure pursuit's leaves in long
bends. A biased psi makes the car settle about L * tan(bias) beside the centre line
instead of drifting off it (tools/psi_sensitivity.py measures how much bias it takes).
The reference's gains are not used: its code scaled I and D by dt twice.

Speed: the red-light label is set 10 m from the light's pole, which leaves a car about
2.3 m to its stop line; braking at full force from the paper's 20 km/h needs 2.2 m plus
one frame, so a target of 18 km/h is in the tuning grid. A lower target while turning
(a walker crossing the exit of a turn is seen late, at the edge of the hazard cone) is
an option of the tuning too (tools/tune_controller.py).
"""

from __future__ import annotations

import numpy as np

from arl.config import check_keys
from arl.words import AFFORDANCES, BINARY_AFFORDANCES

#: the affordances the controller reads, by name: the paper's four (arl's built-in plugins)
NEEDED = AFFORDANCES
PID_KEYS = ("kp", "ki", "kd", "i_limit")
STANDSTILL_MS = 0.5  # below this speed the lateral integral is held


class PID:
    """PID whose integral is clamped to ``i_limit``, so that it cannot wind up."""

    def __init__(self, kp: float, ki: float, kd: float, i_limit: float = float("inf")):
        self.kp, self.ki, self.kd, self.i_limit = kp, ki, kd, i_limit
        self.reset()

    def reset(self) -> None:
        self.integral, self.previous = 0.0, None

    def step(self, error: float, dt: float, integrand: float | None = None) -> float:
        """``integrand`` replaces the error in the integral (0 holds it)."""
        rate = error if integrand is None else integrand
        self.integral = min(self.i_limit, max(-self.i_limit, self.integral + rate * dt))
        derivative = 0.0 if self.previous is None else (error - self.previous) / dt
        self.previous = error
        return self.kp * error + self.ki * self.integral + self.kd * derivative


class AffordanceController:
    """Affordances (the contract's four) and speed in m/s -> (steer, throttle, brake).

    ``lateral``/``longitudinal``: dicts of PID gains (``kp``, ``ki``, ``kd``, and
    ``i_limit``); the lateral error is psi in rad, the longitudinal one the speed error in
    km/h. The car brakes (brake ``overspeed_brake``) once it is more than
    ``overspeed_kmh`` above the target. With ``turn_speed_kmh`` the target drops to it
    while the last steer exceeds ``turn_steer``: the controller's own output tells it
    that it is turning.
    """

    def __init__(self, lateral: dict, longitudinal: dict, target_speed_kmh: float = 20.0,
                 overspeed_kmh: float = 5.0, overspeed_brake: float = 0.3, turn_speed_kmh: float | None = None,
                 turn_steer: float = 0.2, dt: float = 0.05):
        for name, gains in (("lateral", lateral), ("longitudinal", longitudinal)):
            check_keys(gains, PID_KEYS, f"agent.{name}.")
        self.lateral, self.longitudinal = PID(**lateral), PID(**longitudinal)
        self.target_speed_kmh = target_speed_kmh
        self.overspeed_kmh, self.overspeed_brake = overspeed_kmh, overspeed_brake
        self.turn_speed_kmh, self.turn_steer = turn_speed_kmh, turn_steer
        self.dt = dt
        self.steer = 0.0

    def reset(self) -> None:
        self.lateral.reset()
        self.longitudinal.reset()
        self.steer = 0.0

    def act(self, affordances: dict, speed_ms: float) -> np.ndarray:
        psi = float(affordances["relative_angle"])
        steer = self.lateral.step(psi, self.dt, psi if speed_ms > STANDSTILL_MS else 0.0)
        self.steer = 0.0
        if max(int(affordances[k]) for k in BINARY_AFFORDANCES):
            self.longitudinal.reset()  # start again from rest once the way is clear
            return np.array([0.0, 0.0, 1.0], np.float32)
        self.steer = float(np.clip(steer, -1, 1))
        target = self.target_speed_kmh
        if self.turn_speed_kmh is not None and abs(self.steer) > self.turn_steer:
            target = min(target, self.turn_speed_kmh)
        error = target - 3.6 * speed_ms
        throttle = self.longitudinal.step(error, self.dt)
        brake = self.overspeed_brake if error < -self.overspeed_kmh else 0.0
        return np.array([self.steer, 0.0 if brake else np.clip(throttle, 0, 1), brake], np.float32)
