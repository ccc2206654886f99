"""Well-mixed batches: a batch of 64 from a 60-episode set draws from at least 32 episodes.

The measure is ``arl.bench.loader.episodes_per_batch``: the mean number of distinct
episodes in a batch over one epoch, each worker's batches as the DataLoader makes them,
with the loader settings of the mini scale (batch 64, three cameras, a 1,000-view
shuffle buffer, pairs at offset 5) and one or two workers.
"""

from __future__ import annotations

import numpy as np
import pytest

from arl.bench.loader import episodes_per_batch
from arl.data.datamodule import ShardDataModule
from arl.data.synthetic import episode
from arl.data.writer import encode_jpeg, write_manifest, write_shard


@pytest.fixture(scope="module")
def sixty(tmp_path_factory):
    """60 episodes of 20 frames, two a shard as arl-collect writes them, three cameras
    (one image for all: what is measured is where the frames come from)."""
    out = tmp_path_factory.mktemp("sixty")
    jpeg, cameras = encode_jpeg(np.zeros((88, 200, 3), np.uint8)), ["central", "left", "right"]
    eps = [episode(e, 20, np.random.default_rng(e), cameras=()) for e in range(60)]
    for fr in (fr for ep in eps for fr in ep):
        fr["jpegs"] = dict.fromkeys(cameras, jpeg)
    shards = [write_shard(out / f"shard-{s:06d}.tar", eps[2 * s:2 * s + 2]) for s in range(30)]
    write_manifest(out, shards, fps=20.0, sensors=cameras, config={}, episodes=60)
    return out


@pytest.mark.parametrize("pairs", [False, True], ids=["frames", "pairs"])
@pytest.mark.parametrize("workers", [1, 2])
def test_a_batch_draws_from_at_least_32_of_60_episodes(sixty, workers, pairs):
    dm = ShardDataModule(str(sixty), batch_size=64, num_workers=workers, pairs=pairs, offset=5,
                         cameras=["central", "left", "right"])
    dm.setup()
    assert episodes_per_batch(dm.train_dataloader().stream) >= 32
