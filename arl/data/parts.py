"""Which loader slot reads which samples: shards cut into parts, parts given to slots.

A slot is one loader worker of one rank. A batch is made by one slot, so it can only mix
the episodes that slot reads; given whole shards, two workers of a 60-episode set would
each hold 30 episodes, and a batch of 64 could draw from no more. A shard is therefore
cut into parts that go to different slots, as many as it takes for every slot to hold
``SLOT_EPISODES`` episodes (or every episode, when the data has fewer; ``MAX_PARTS``
at most, for the many workers of a GPU on a small set): in frame mode part j of G holds
the frames numbered j, j+G, j+2G, ... of the shard (file order); in pair mode it holds
whole chains, a chain being the frames whose number has one residue modulo the pair
offset k, so that (t, t+k) are neighbours in a chain and every frame is still decoded
once. Each slot steps over the shard's other samples, which costs a small
fraction of reading them; one slot per shard (G = 1) is the plan when nothing is
shuffled, and it reads the shard in file order.

The sample count of every part follows from the manifest's frame and episode counts
alone (as the whole shard's did), so every rank knows before its first batch how many
batches each of its workers will make: a rank's epoch is the same number of steps as
every other's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SLOT_EPISODES = 64  # episodes each slot should draw its batches from, when the data has them
MAX_PARTS = 8  # parts of one shard at most: each slot steps over the others' samples


@dataclass(frozen=True)
class Part:
    """Part ``index`` of the ``of`` parts of shard number ``shard``."""

    shard: int
    index: int = 0
    of: int = 1

    def chains(self, offset: int) -> list[int]:
        """Pair mode: the residues (modulo the offset) of the chains this part holds."""
        return [r for r in range(offset) if r % self.of == self.index]

    def holds(self, sample: int, pairs: bool, offset: int) -> bool:
        """Whether the shard's sample number ``sample`` (file order) is in this part."""
        return (sample % offset if pairs else sample) % self.of == self.index


def parts_per_shard(episodes: int, slots: int, pairs: bool, offset: int, shuffle: bool) -> int:
    """G: the fewest parts a shard is cut into for each slot to hold SLOT_EPISODES
    episodes, at most one per slot (and per chain, for pairs) and MAX_PARTS; 1 without
    shuffling."""
    if not shuffle or slots == 1:
        return 1
    g = min(slots, MAX_PARTS, math.ceil(SLOT_EPISODES * slots / max(1, episodes)))
    return max(1, min(g, offset) if pairs else g)


def part_frames(part: Part, frames: int, episodes: int, pairs: bool, offset: int) -> int:
    """Frames (or (t, t+k) pairs) of a part, from the shard's counts: a chain of n frames
    that runs through e episodes of at least k frames each holds n - e pairs."""
    if not pairs:
        return len(range(part.index, frames, part.of))
    return sum(max(0, len(range(r, frames, offset)) - episodes) for r in part.chains(offset))


def assign_parts(counts: list[list[int]], slots: int) -> list[list[tuple[int, int]]]:
    """(shard, part) pairs per slot, with nearly equal sample totals: shards longest
    first, each one's parts to as many distinct least-loaded slots (its largest part to
    the least loaded); with one part per shard, the longest-first greedy of whole shards."""
    loads = [0] * slots
    out: list[list[tuple[int, int]]] = [[] for _ in range(slots)]
    for s in sorted(range(len(counts)), key=lambda s: (-sum(counts[s]), s)):
        free = sorted(range(slots), key=lambda t: (loads[t], t))
        for j, slot in zip(sorted(range(len(counts[s])), key=lambda j: (-counts[s][j], j)), free):
            out[slot].append((s, j))
            loads[slot] += counts[s][j]
    return [sorted(x) for x in out]


def plan(shards: list[dict], slots: int, pairs: bool, offset: int, shuffle: bool
         ) -> tuple[list[list[Part]], list[int]]:
    """The parts each slot reads and the frames (or pairs) they hold, from the manifest's
    shard entries (``frames``, ``episodes``)."""
    g = parts_per_shard(sum(s["episodes"] for s in shards), slots, pairs, offset, shuffle)
    parts = [[Part(s, j, g) for j in range(g)] for s in range(len(shards))]
    counts = [[part_frames(p, shards[s]["frames"], shards[s]["episodes"], pairs, offset) for p in ps]
              for s, ps in enumerate(parts)]
    slot_parts = [[parts[s][j] for s, j in assigned] for assigned in assign_parts(counts, slots)]
    loads = [sum(counts[p.shard][p.index] for p in ps) for ps in slot_parts]
    return slot_parts, loads
