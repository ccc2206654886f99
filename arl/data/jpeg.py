"""Camera images as raw JPEG bytes through the loader, decoded in batches where the model runs.

With ``data.decode=device`` the loader workers only read, check and pack the images'
bytes; each batch is decoded by torchvision right before it moves to the training
device: by nvJPEG on a GPU, by libjpeg-turbo in the main process on a CPU. JPEG
decoding is the loader's costliest step (about 3,000 images of 88x200 per second and
core), so this is the way to feed a GPU that trains faster than the CPU cores decode.
``data.decode=workers`` (the default) decodes in the workers and batches pixels.

A batch of raw images is one flat uint8 tensor of all the bytes plus the offsets where
each image starts (``jpeg``, ``jpeg_offsets``): one shared-memory block per batch
between the processes instead of one per image.
"""

from __future__ import annotations

import warnings

import numpy as np
import simplejpeg
import torch

from arl.words import DECODE

from .format import DatasetError


def check_decode(decode: str) -> str:
    if decode not in DECODE:
        raise DatasetError(f"data.decode must be one of {', '.join(DECODE)}, not '{decode}'")
    return decode


def header_shape(data) -> tuple[int, int, int]:
    """(rows, columns, 3) from the JPEG header alone: the size check without decoding."""
    rows, columns, _, _ = simplejpeg.decode_jpeg_header(data)
    return rows, columns, 3


def pack(images: list[bytes]) -> dict[str, torch.Tensor]:
    sizes = np.fromiter((len(b) for b in images), dtype=np.int64, count=len(images))
    offsets = np.zeros(len(images) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    flat = np.frombuffer(b"".join(images), dtype=np.uint8)
    return {"jpeg": torch.from_numpy(flat.copy()), "jpeg_offsets": torch.from_numpy(offsets)}


def unpack(view: dict) -> list[torch.Tensor]:
    """The images' bytes as 1-d CPU tensors (views into the flat block, no copies)."""
    flat, offsets = view["jpeg"], view["jpeg_offsets"].tolist()
    return [flat[a:b] for a, b in zip(offsets[:-1], offsets[1:])]


def _raw_views(batch: dict) -> dict[str, dict]:
    """The frame dicts of a batch that hold raw images: the batch itself (''), or t and tk."""
    if "jpeg" in batch:
        return {"": batch}
    return {k: v for k, v in batch.items() if isinstance(v, dict) and "jpeg" in v}


def _decode(images: list[torch.Tensor], device: torch.device) -> list[torch.Tensor]:
    from torchvision.io import ImageReadMode, decode_jpeg  # lazy: torchvision, for decode=device only

    with warnings.catch_warnings():  # torchvision 0.29 deprecates its decoders for torchcodec's, once per call
        warnings.filterwarnings("ignore", category=DeprecationWarning, module="torchvision.io")
        return decode_jpeg(images, mode=ImageReadMode.RGB, device=device)


def _stack(images: list[torch.Tensor]) -> torch.Tensor:
    """[B, 3, H, W]; channels-last, as the workers' batches, when the decoder wrote HWC
    pixels (libjpeg on a CPU: the copy is then one block per image)."""
    hwc = [img.permute(1, 2, 0) for img in images]
    if all(h.is_contiguous() for h in hwc):
        return torch.stack(hwc).permute(0, 3, 1, 2)
    return torch.stack(images)


_STREAMS: dict[torch.device, "torch.cuda.Stream"] = {}


def _decode_stacked(images: list[torch.Tensor], sizes: list[int], device: torch.device) -> list[torch.Tensor]:
    """The images decoded and stacked per view (``sizes`` images each), on ``device``.

    On a GPU this runs on a stream of its own. torchvision's nvJPEG decoder allocates its
    outputs on the current stream but writes them from a private stream that does not
    wait for it (pytorch/vision#9606): on the training stream it could be handed memory
    that queued training kernels have yet to read. This stream's memory has no such
    readers: its own work is finished first (synchronize), and the training stream's
    use of the images is recorded on them (record_stream), so their memory is not
    handed out again before the training stream is done with it.
    """
    if device.type != "cuda":
        return _stacks(_decode(images, device), sizes)
    stream = _STREAMS.setdefault(device, torch.cuda.Stream(device))
    training = torch.cuda.current_stream(device)
    stream.synchronize()
    with torch.cuda.stream(stream):
        out = _stacks(_decode(images, device), sizes)
    for image in out:
        image.record_stream(training)
    training.wait_stream(stream)
    return out


def _stacks(decoded: list[torch.Tensor], sizes: list[int]) -> list[torch.Tensor]:
    out, start = [], 0
    for n in sizes:
        out.append(_stack(decoded[start:start + n]))
        start += n
    return out


def _select(d: dict, keep: list[int], n: int) -> dict:
    """Rows ``keep`` of every per-sample field of a batch (nested t and tk included)."""
    out = {}
    for name, value in d.items():
        if name == "jpeg_offsets":
            continue
        if name == "jpeg":
            images = unpack(d)
            out.update(pack([images[i].numpy().tobytes() for i in keep]))
        elif isinstance(value, dict):
            out[name] = _select(value, keep, n)
        elif isinstance(value, torch.Tensor) and value.dim() and len(value) == n:
            out[name] = value[keep]
        elif isinstance(value, list) and len(value) == n:
            out[name] = [value[i] for i in keep]
        else:
            out[name] = value
    return out


def _readable_rows(views: dict[str, dict], on_error: str) -> list[int]:
    """Rows whose images all decode (tried one by one on the CPU, as the workers would); the others are named:
    the first in an error (``on_error=raise``), each in a warning (``skip``)."""
    bad = []
    for view in views.values():
        for row, img in enumerate(unpack(view)):
            try:
                simplejpeg.decode_jpeg(img.numpy().tobytes())  # strict: what the workers' decoding refuses
            except ValueError:
                bad.append((view, row))
    if not bad:
        return []
    messages = [f"{v['url'][row]}: sample '{v['key'][row]}': an image is not a readable JPEG" for v, row in bad]
    if on_error == "raise":
        raise DatasetError(messages[0])
    for message in messages:
        warnings.warn(f"skipped: {message}", stacklevel=3)
    rows = {row for _, row in bad}
    keep = [i for i in range(len(next(iter(views.values()))["key"])) if i not in rows]
    if not keep:
        raise DatasetError(f"{messages[0]}; no image of the batch is readable")
    return keep


def decode_batch(batch: dict, device, on_error: str = "raise") -> dict:
    """The batch with ``image`` (uint8 [B, 3, 88, 200] on ``device``) in place of the bytes.

    The views of a pair batch are decoded in one call. A JPEG whose header passed the
    workers' check but whose data is damaged fails that call; the images are then
    decoded one by one to name the bad ones (``on_error=raise``) or to leave their
    samples out of the batch (``on_error=skip``).
    """
    views = _raw_views(batch)
    if not views:
        return batch
    device = torch.device(device)
    try:
        images = _decode_stacked([img for v in views.values() for img in unpack(v)],
                                 [len(v["key"]) for v in views.values()], device)
    except RuntimeError:
        keep = _readable_rows(views, on_error)
        if not keep:
            raise
        return decode_batch(_select(batch, keep, len(next(iter(views.values()))["key"])), device, on_error)
    out = dict(batch)
    for (name, view), image in zip(views.items(), images):
        pixels = {k: v for k, v in view.items() if k not in ("jpeg", "jpeg_offsets")}
        pixels["image"] = image
        if not name:
            return pixels
        out[name] = pixels
    return out
