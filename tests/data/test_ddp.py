"""Two gloo ranks, two loader workers each: every sample once per epoch, equal step counts."""

import json
import os

import pytest
import torch.distributed as dist
import torch.multiprocessing as mp

from arl.data.datamodule import ShardDataModule


def _rank_main(rank, world, data, port, out):
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    dist.init_process_group("gloo", rank=rank, world_size=world)
    try:
        dm = ShardDataModule(data, batch_size=4, num_workers=2)
        dm.setup()
        loader = dm.train_dataloader()
        epochs = [[k for b in loader for k in b["key"]] for _ in range(2)]
        with open(f"{out}/rank{rank}.json", "w") as fh:
            json.dump({"len": len(loader), "epochs": epochs}, fh)
    finally:
        dist.destroy_process_group()


@pytest.mark.slow
def test_two_ranks_see_each_sample_once(frames_data, tmp_path):
    port = 29500 + os.getpid() % 1000
    mp.start_processes(_rank_main, args=(2, str(frames_data), port, str(tmp_path)), nprocs=2,
                       start_method="spawn", join=True)
    ranks = [json.loads((tmp_path / f"rank{r}.json").read_text()) for r in range(2)]
    assert ranks[0]["len"] == ranks[1]["len"] > 0
    for epoch in range(2):
        a, b = (set(r["epochs"][epoch]) for r in ranks)
        assert len(a) == len(ranks[0]["epochs"][epoch]) and len(b) == len(ranks[1]["epochs"][epoch])
        assert not a & b
        assert len(a | b) == 160  # 4 shards of 40 frames: 1 per (rank, worker), 10 full batches each
    assert ranks[0]["epochs"][0] != ranks[0]["epochs"][1]  # reshuffled between epochs
