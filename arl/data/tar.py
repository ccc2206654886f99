"""A lean reader of the shards' tar files, for the loader's hot path.

Python's ``tarfile`` spends more time per member than decoding a 200x88 JPEG takes;
our shards are plain ustar files of small members, so parsing the 512-byte headers
directly from one read of the file is several times faster. Every header's checksum
is verified, so a corrupt or truncated shard is still reported, with its name.
"""

from __future__ import annotations

from typing import Iterator

import webdataset as wds

BLOCK = 512


class TarFormatError(ValueError):
    pass


def _octal(field: bytes) -> int:
    field = field.rstrip(b"\0 ").lstrip(b" ")
    return int(field, 8) if field else 0


def _checksum_ok(header: bytes) -> bool:
    # the checksum field itself counts as eight spaces
    return _octal(header[148:156]) == sum(header) - sum(header[148:156]) + 8 * 32


def read_shard_bytes(url: str) -> bytes:
    """The whole shard: local files directly, anything else through webdataset's gopen."""
    if "://" not in url and not url.startswith("pipe:"):
        with open(url, "rb") as fh:
            return fh.read()
    with wds.gopen(url, "rb") as fh:
        return fh.read()


def members(data: bytes) -> Iterator[tuple[str, memoryview]]:
    """(name, payload) of each regular file member, in file order."""
    view = memoryview(data)
    pos, end = 0, len(data)
    while pos + BLOCK <= end:
        header = data[pos:pos + BLOCK]
        if header[0] == 0 and header.count(0) == BLOCK:
            return  # end-of-archive blocks
        if not _checksum_ok(header):
            raise TarFormatError(f"bad header checksum at byte {pos}")
        name = header[:100].rstrip(b"\0").decode()
        prefix = header[345:500].rstrip(b"\0") if header[257:262] == b"ustar" else b""
        if prefix:
            name = f"{prefix.decode()}/{name}"
        size = _octal(header[124:136])
        start = pos + BLOCK
        if start + size > end:
            raise TarFormatError(f"member '{name}' is truncated ({end - start} of {size} bytes)")
        if header[156:157] in (b"0", b"\0"):
            yield name, view[start:start + size]
        pos = start + (size + BLOCK - 1) // BLOCK * BLOCK
    if pos < end:
        raise TarFormatError(f"{end - pos} trailing bytes do not form a tar header (truncated?)")


def samples(url: str) -> Iterator[dict]:
    """Members grouped into samples by key (the name up to its first dot), in order."""
    current: dict | None = None
    for name, payload in members(read_shard_bytes(url)):
        base = name.rsplit("/", 1)[-1]
        key, dot, ext = base.partition(".")
        if not dot:
            continue
        if current is None or current["__key__"] != key:
            if current is not None:
                yield current
            current = {"__key__": key, "__url__": url}
        current[ext] = payload
    if current is not None:
        yield current
