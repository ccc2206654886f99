"""The forward pass of the benchmark's lockstep of cars (arl.drive.benchmark)."""

from __future__ import annotations

import torch
from torch.nn import functional as F
from torch.overrides import TorchFunctionMode


class BatchOfOnes(TorchFunctionMode):
    """A forward pass over a batch that gives each frame the bits a batch of one gives it,
    so that a lockstep of cars drives as each would alone. Torch on the CPU computes the
    same numbers by different sums for different batch sizes: a matrix product sums in
    another order for one row than for many, and a convolution that ATen runs with its
    native kernel for one small frame it runs with oneDNN for a batch. So those run frame
    by frame here, as a batch of one runs them; the convolutions that ATen gives oneDNN
    for one frame too run batched, oneDNN's sums per output pixel not depending on the
    batch (tests/drive/test_batched.py checks the encoders, frame for frame)."""

    def __torch_function__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        if (func is F.linear and args[0].dim() == 2 or func is F.conv2d and not _onednn_for_one(*args, **kwargs)) \
                and args[0].shape[0] > 1:
            return torch.cat([func(frame, *args[1:], **kwargs) for frame in args[0].split(1)])
        return func(*args, **kwargs)


def _onednn_for_one(input, weight, bias=None, stride=1, padding=0, dilation=1, groups=1) -> bool:
    """Whether ATen convolves one frame of ``input`` with oneDNN (a padding by name, or a
    torch without the private selector, taken as not: frame by frame is exact, only slower)."""
    def pair(v):
        return list(v) if isinstance(v, (tuple, list)) else [v, v]

    if isinstance(padding, str) or not hasattr(torch._C, "_select_conv_backend"):
        return False
    backend = torch._C._select_conv_backend(input[:1], weight, bias, pair(stride), pair(padding), pair(dilation),
                                            False, [0, 0], groups)
    return backend == torch._C._ConvBackend.Mkldnn
