"""The expert's human-like behaviours (issue #34): reaction and start delays and steering
noise, each deterministic per seed, off by default, and never bending the labels."""

import math

import numpy as np
import pytest

from arl.config import ConfigError
from arl.sim.ego import HUMAN_OPTIONS
from arl.sim.world import World

ALL_ON = {"reaction_s": 1.0, "start_delay_s": 2.0, "steer_noise": 0.3, "steer_noise_peak": 0.4, "stop_short_m": 4.0,
          "light_decel": 4.0}


def drive(w, seed, frames):
    """(labels, executed action, intended action) of each frame of an expert episode."""
    labels, out = w.reset(seed), []
    for _ in range(frames):
        action = w.expert_action()
        out.append((labels, action, w.expert.intended.copy()))
        labels = w.step(action)
    return out


def test_the_world_drives_as_before_unless_asked():
    w = World("town01", "regular")
    keys = ("reaction_s", "start_delay_s", "steer_noise", "stop_short_m", "light_decel")
    assert {k: getattr(w.expert, k) for k in keys} == dict.fromkeys(keys, 0.0)
    off = World("town01", "regular", expert=dict.fromkeys(keys, 0))
    for (la, a, i), (lb, b, _) in zip(drive(w, 4, 300), drive(off, 4, 300)):
        assert la == lb and np.array_equal(a, b) and np.array_equal(a, i)


def test_each_behaviour_is_deterministic_per_seed():
    a, b = World("town01", "dense", expert=ALL_ON), World("town01", "dense", expert=ALL_ON)
    first, again = drive(a, 7, 400), drive(b, 7, 400)
    assert all(x[0] == y[0] and np.array_equal(x[1], y[1]) and np.array_equal(x[2], y[2])
               for x, y in zip(first, again))
    other = drive(a, 8, 400)
    assert [x[0]["pose"] for x in first] != [x[0]["pose"] for x in other]


def test_at_a_light_that_turns_green_it_stands_for_its_delay_with_the_labels_true():
    w = World("town01", "empty", route_min_m=100.0, expert={"reaction_s": 1.0})
    labels = w.reset(2)
    stood_at_red = False
    for _ in range(2000):
        action = w.expert_action()
        if labels["red_light"] and labels["speed"] < 0.1:
            stood_at_red = True
        elif stood_at_red:
            break
        labels = w.step(action)
    assert stood_at_red and labels["light_state"] == "green" and labels["red_light"] == 0
    delay = w.expert.hold + w.dt  # drawn at this frame, which it already holds
    held = 0
    while action[1] == 0:  # no throttle: it keeps braking while the way is clear
        assert action[2] == 1 and labels["speed"] < 0.1
        assert labels["red_light"] == 0 and labels["light_state"] == "green"  # the truth, not the expert's
        held += 1
        labels = w.step(action)
        action = w.expert_action()
    assert held == math.ceil(delay / w.dt - 1e-9) and delay > 0
    for _ in range(40):
        labels = w.step(w.expert_action())
    assert labels["speed"] > 1.0  # then it goes


def _stand_at_red(w, seed):
    """Drive the expert to its first standstill at a red light; the front's distance to the line."""
    labels = w.reset(seed)
    for _ in range(3000):
        if labels["red_light"] and labels["speed"] < 0.05:
            break
        labels = w.step(w.expert_action())
    else:
        raise AssertionError(f"seed {seed}: no stop at a red light")
    return w.rm.stop_s(w.ego_lane) - (w.ego_s + w.car.length / 2)


def test_at_a_red_light_it_stops_short_of_the_line_by_its_draw():
    at_line = [_stand_at_red(World("town01", "empty", route_min_m=100.0), seed) for seed in (2, 5)]
    assert all(0.2 < d < 0.6 for d in at_line)  # its 0.3 m margin, give or take the last frame
    w = World("town01", "empty", route_min_m=100.0, expert={"stop_short_m": 4.0})
    short = []
    for seed in (2, 5, 9):
        d = _stand_at_red(w, seed)
        assert abs(d - (0.3 + w.expert.short_m)) < 0.4, (seed, d, w.expert.short_m)  # the red label still on
        short.append(w.expert.short_m)
    assert all(0 <= s <= 4.0 for s in short) and max(short) - min(short) > 0.5


def test_a_firm_stop_at_lights_brings_red_lights_seen_at_speed():
    """Stopping short (stop_short_m), it brakes from further back; with light_decel it
    still meets the red-light label (10 m from the head) at speed, and runs no light."""
    def red_speeds(expert):
        w = World("town01", "empty", route_min_m=100.0, expert=expert)
        speeds = []
        for seed in range(4):
            labels = w.reset(seed)
            for _ in range(1500):
                if labels["red_light"]:
                    speeds.append(labels["speed"])
                labels = w.step(w.expert_action())
            assert w.infractions["red_lights_crossed"] == 0
        return np.array(speeds)

    gentle, firm = red_speeds({"stop_short_m": 2.5}), red_speeds({"stop_short_m": 2.5, "light_decel": 6.0})
    assert (firm > 4.5).sum() >= 5 and (gentle > 4.5).sum() == 0, ((gentle > 4.5).sum(), (firm > 4.5).sum())


def test_reaction_delays_are_drawn_per_event_around_their_mean():
    w = World("town01", "empty", expert={"reaction_s": 1.5})
    w.reset(0)
    draws = []
    for _ in range(2000):
        w.expert.waiting = True
        w.expert._held(5.0, 5.0)  # what it stood for has just ended
        draws.append(w.expert.hold + w.dt)
    assert min(draws) > 0 and abs(np.mean(draws) - 1.5) < 0.1 and np.std(draws) > 0.4


def test_an_episode_starts_with_a_random_delay_from_rest():
    w = World("town01", "empty", expert={"start_delay_s": 2.0})
    delays = []
    for seed in range(4):
        labels = w.reset(seed)
        delay, frames = w.expert.hold, 0
        action = w.expert_action()
        while action[1] == 0:
            assert action[2] == 1 and labels["speed"] == 0.0
            frames += 1
            labels = w.step(action)
            action = w.expert_action()
        assert frames == math.ceil(delay / w.dt - 1e-9)
        delays.append(delay)
    assert all(0 <= d <= 4.0 for d in delays) and len(set(delays)) == 4


def test_steering_noise_moves_the_car_and_the_expert_corrects():
    w = World("town01", "empty", route_min_m=100.0, expert={"steer_noise": 0.5, "steer_noise_peak": 0.3})
    frames = drive(w, 1, 1200)
    noise = np.array([a[0] - i[0] for _, a, i in frames])
    moving = np.array([lab["speed"] >= 0.5 for lab, _, _ in frames])
    assert all(np.array_equal(a[1:], i[1:]) for _, a, i in frames)  # only the steer is noised
    assert np.abs(noise).max() <= 0.3 + 1e-6
    assert 0.3 < np.mean(noise[moving] != 0) < 0.7  # about its share of the driving time
    spikes = np.flatnonzero(np.diff((noise != 0).astype(int)) == 1)
    assert len(spikes) >= 3 and np.corrcoef(noise[:-1], noise[1:])[0, 1] > 0.9  # smooth spikes, not jitter
    # the expert's own steer leans against the noise: its corrections are in the data
    offsets = np.array([lab["lane_offset"] for lab, _, _ in frames])
    assert np.abs(offsets).max() > 0.5 and not any(lab["collision"] for lab, _, _ in frames)
    assert np.corrcoef(noise[moving][:-20], np.array([i[0] for _, _, i in frames])[moving][20:])[0, 1] < 0


@pytest.mark.parametrize("key,value,message", [
    ("reaction_s", -1, "expert.reaction_s: must be a number in 0..5, not -1"),
    ("start_delay_s", 31, "expert.start_delay_s: must be a number in 0..30, not 31"),
    ("steer_noise", 1.5, "expert.steer_noise: must be a number in 0..1, not 1.5"),
    ("steer_noise_peak", "high", "expert.steer_noise_peak: must be a number in 0..1, not 'high'"),
    ("stop_short_m", 6, "expert.stop_short_m: must be a number in 0..5, not 6"),
    ("light_decel", -2, "expert.light_decel: must be a number in 0..8, not -2"),
    ("blink", 1, f"expert.blink: unknown key; keys: {', '.join(HUMAN_OPTIONS)}"),
])
def test_a_bad_option_is_one_line(key, value, message):
    with pytest.raises(ConfigError) as err:
        World("town01", "empty", expert={key: value})
    assert str(err.value) == message


def test_the_delays_cause_no_crash_in_dense_traffic():
    """Standing longer with cars behind it: they wait, nobody rear-ends it."""
    w = World("town01", "dense", route_min_m=100.0, expert={"reaction_s": 1.5, "start_delay_s": 8.0})
    for seed in (0, 2, 4):
        labels = w.reset(seed)
        for _ in range(4000):
            labels = w.step(w.expert_action())
            assert not labels["collision"], (seed, labels["collision_kinds"], labels["time_s"])
            if labels["route_completed"]:
                break
        assert labels["route_completed"] and w.infractions["red_lights_crossed"] == 0
