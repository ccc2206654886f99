"""The benchmark's lockstep of several cars (``batch``) drives the episodes of one car at a time."""

from __future__ import annotations

from dataclasses import asdict

import numpy as np
import pytest

from arl.bench.drive import driving_affordance_model
from arl.drive.benchmark import Condition, run_conditions


def frames(n: int, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    return [{"central": rng.integers(0, 256, (88, 200, 3), dtype=np.uint8),
             "speed": np.array([rng.uniform(0, 8)], np.float32), "command": int(rng.integers(0, 4))}
            for _ in range(n)]


@pytest.mark.parametrize("encoder", ["tiny", "tiny_grid"])
def test_a_batch_gives_each_frame_the_bits_it_gets_alone(encoder, gt_agent_cfg, monkeypatch):
    """Batches of 2 (oneDNN where one frame gets the native kernel) and 17 (NNPACK from 16)."""
    import arl.probe.model
    from arl.bench.drive import untrained_bc_agent
    from arl.drive.agent import build_agent

    model = driving_affordance_model(encoder, "finetune")
    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: model))
    agents = [build_agent({**gt_agent_cfg, "affordances": "model", "model_ckpt": "runs/probe"}),
              untrained_bc_agent(encoder)]
    for agent in agents:
        for n in (2, 17):
            obs = frames(n, seed=n)
            batched, alone = agent.answers(obs), [agent.answers([o])[0] for o in obs]
            if isinstance(alone[0], dict):
                assert batched == alone
            else:
                assert all(np.array_equal(b, a) for b, a in zip(batched, alone))


def test_a_slot_is_another_car_on_the_same_model(gt_agent_cfg, monkeypatch):
    import arl.probe.model
    from arl.drive.agent import build_agent

    model = driving_affordance_model("tiny")
    monkeypatch.setattr(arl.probe.model.AffordanceModel, "load", classmethod(lambda cls, d: model))
    agent = build_agent({**gt_agent_cfg, "affordances": "model", "model_ckpt": "runs/probe"})
    twin = agent.slot()
    assert twin.model is agent.model and twin.controller is not agent.controller and twin.answer is not agent.answer
    (obs,) = frames(1)
    agent.act(obs, {})
    assert agent.answer.holds(obs) and not twin.answer.holds(obs)


def test_a_batched_drive_is_the_one_at_a_time_drive(tmp_path, gt_agent_cfg, monkeypatch):
    """Six episodes in four slots (two slots take a second episode): every row the same
    but the time each cost, and every frame's speed and place on the route to the bit."""
    from arl.drive.episode import EpisodeRun

    traces: dict[tuple, list] = {}
    init, step = EpisodeRun.__init__, EpisodeRun.step

    def start(self, env, agent, route, weather, seed, *args):
        init(self, env, agent, route, weather, seed, *args)
        self.trace = traces.setdefault((route, weather, seed), [])

    def trace(self):
        outcome = step(self)
        labels = self.info["labels"]
        self.trace.append((labels["speed"], labels["distance_from_route"], labels["route_progress"]))
        return outcome

    monkeypatch.setattr(EpisodeRun, "__init__", start)
    monkeypatch.setattr(EpisodeRun, "step", trace)
    driving_affordance_model("tiny_grid").save(tmp_path)
    agent = {**gt_agent_cfg, "affordances": "model", "model_ckpt": str(tmp_path)}
    condition = Condition(agent=agent, town="town01", traffic="regular", routes=[0, 1, 2], repetitions=2,
                          weathers_per_route="one", max_steps=120)

    def rows(episodes):
        return [{k: v for k, v in asdict(e).items() if k not in ("wall_s", "cpu_s")} for e in episodes]

    (alone,) = run_conditions([condition])
    alone_traces, traces = traces, {}
    (batched,) = run_conditions([condition], batch=4)
    assert rows(batched) == rows(alone)
    assert traces == alone_traces and sum(map(len, traces.values())) == sum(e.steps for e in alone)
    assert len({(e.outcome, e.steps, e.completion) for e in alone}) > 1  # the cars did not all do the same
    assert all(e.cpu_s > 0 for e in batched)


@pytest.mark.parametrize("episodes,workers,slots,sizes", [
    (25, 2, 8, [13, 12]),  # not 16 and 9: one worker would drive on while the other waits
    (40, 2, 8, [10, 10, 10, 10]),  # a multiple of the workers, each at most 2 episodes a slot
    (100, 2, 8, [13] * 7 + [9]),
    (6, 1, 4, [6]),
    (3, 2, 1, [1, 1, 1]),  # one car at a time: an episode a queue
])
def test_the_workers_get_equal_queues_of_a_condition(episodes, workers, slots, sizes):
    from arl.drive.benchmark import _chunks

    condition = Condition(agent={})
    jobs = [(0, (condition, (r, 0, "clear_noon", r)), None) for r in range(episodes)]
    chunks = _chunks(jobs, [slots], workers)
    assert [len(c[0]) for c in chunks] == sizes
    assert [k for c in chunks for k in c[0]] == list(range(episodes)) and all(c[3] == slots for c in chunks)
