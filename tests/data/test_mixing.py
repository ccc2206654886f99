"""Well-mixed batches: a batch of 64 from a 60-episode set draws from at least 32 episodes.

The measure is ``arl.bench.loader.episodes_per_batch``: the mean number of distinct
episodes in a batch over one epoch, each worker's batches as the DataLoader makes them,
with the loader settings of the mini scale (batch 64, three cameras, a 1,000-view
shuffle buffer, pairs at offset 5) and one or two workers.
"""

from __future__ import annotations

import pytest

from arl.bench.loader import episodes_per_batch
from arl.data.datamodule import ShardDataModule
from arl.data.synthetic import make_dataset


@pytest.fixture(scope="module")
def sixty(tmp_path_factory):
    """60 episodes of 20 frames, two a shard as arl-collect writes them, three cameras."""
    out = tmp_path_factory.mktemp("sixty")
    make_dataset(out, episodes=60, frames_per_episode=20, episodes_per_shard=2, cameras=("central", "left", "right"))
    return out


@pytest.mark.parametrize("pairs", [False, True], ids=["frames", "pairs"])
@pytest.mark.parametrize("workers", [1, 2])
def test_a_batch_draws_from_at_least_32_of_60_episodes(sixty, workers, pairs):
    dm = ShardDataModule(str(sixty), batch_size=64, num_workers=workers, pairs=pairs, offset=5,
                         cameras=["central", "left", "right"])
    dm.setup()
    assert episodes_per_batch(dm.train_dataloader().stream) >= 32
