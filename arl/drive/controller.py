"""The paper's affordance controller (appendix "Controller"), with our own gains.

Steering sees nothing but psi, the heading of the car relative to its lane, and the
speed. psi alone cannot hold the lane centre: a heading error that has been corrected
leaves the car offset, and in a turn the car's centre slides towards the inside (the
bicycle model's slip angle), so a car whose nose follows the lane ends a turn half a
lane to the inside and can pick the wrong connector at the next junction. So the I term
integrates the car's course relative to the lane (psi plus the slip angle that the
controller's own last steer causes) times the speed: that integral is the lateral drift
in metres, and the I term steers it back. The P and D terms act on psi, as in the paper.
Nothing is integrated while the car stands, so waiting at a light winds nothing up. The
reference's gains are not used: its code scaled I and D by dt twice.

Speed: the red-light label is set 10 m from the light's pole, which leaves a car about
2.3 m to its stop line; braking at full force from the paper's 20 km/h needs 2.2 m plus
one frame, so the tuned target is 18 km/h. A lower target while turning (a walker crossing
the exit of a turn is seen late, at the edge of the hazard cone) is an option that the
tuning (tools/tune_controller.py) found no longer needed once walkers stopped walking
into cars.
"""

from __future__ import annotations

import math

import numpy as np

from arl.config import check_keys

HAZARDS = ("pedestrian_hazard", "vehicle_hazard", "red_light")
PID_KEYS = ("kp", "ki", "kd", "i_limit")


class PID:
    """PID whose integral is clamped to ``i_limit``, so that it cannot wind up."""

    def __init__(self, kp: float, ki: float, kd: float, i_limit: float = float("inf")):
        self.kp, self.ki, self.kd, self.i_limit = kp, ki, kd, i_limit
        self.reset()

    def reset(self) -> None:
        self.integral, self.previous = 0.0, None

    def step(self, error: float, dt: float, integrand: float | None = None) -> float:
        """``integrand`` replaces the error in the integral (the lateral drift rate)."""
        rate = error if integrand is None else integrand
        self.integral = min(self.i_limit, max(-self.i_limit, self.integral + rate * dt))
        derivative = 0.0 if self.previous is None else (error - self.previous) / dt
        self.previous = error
        return self.kp * error + self.ki * self.integral + self.kd * derivative


class AffordanceController:
    """Affordances (the contract's four) and speed in m/s -> (steer, throttle, brake).

    ``lateral``/``longitudinal``: dicts of PID gains (``kp``, ``ki``, ``kd``, and
    ``i_limit``); the longitudinal error is in km/h. The car brakes (brake
    ``overspeed_brake``) once it is more than ``overspeed_kmh`` above the target. With
    ``turn_speed_kmh`` the target drops to it while the last steer exceeds ``turn_steer``:
    the controller's own output tells it that it is turning.
    """

    def __init__(self, lateral: dict, longitudinal: dict, target_speed_kmh: float = 20.0,
                 overspeed_kmh: float = 5.0, overspeed_brake: float = 0.3, turn_speed_kmh: float | None = None,
                 turn_steer: float = 0.2, max_steer_rad: float = 0.6, dt: float = 0.05):
        for name, gains in (("lateral", lateral), ("longitudinal", longitudinal)):
            check_keys(gains, PID_KEYS, f"agent.{name}.")
        self.lateral, self.longitudinal = PID(**lateral), PID(**longitudinal)
        self.target_speed_kmh = target_speed_kmh
        self.overspeed_kmh, self.overspeed_brake = overspeed_kmh, overspeed_brake
        self.turn_speed_kmh, self.turn_steer = turn_speed_kmh, turn_steer
        self.max_steer_rad, self.dt = max_steer_rad, dt
        self.steer = 0.0

    def reset(self) -> None:
        self.lateral.reset()
        self.longitudinal.reset()
        self.steer = 0.0

    def act(self, affordances: dict, speed_ms: float) -> np.ndarray:
        psi = float(affordances["relative_angle"])
        course = psi + math.atan(0.5 * math.tan(self.max_steer_rad * self.steer))
        steer = -self.lateral.step(psi, self.dt, speed_ms * math.sin(course))
        self.steer = 0.0
        if max(int(affordances[k]) for k in HAZARDS):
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
