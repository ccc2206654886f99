"""Per-image colour augmentation: each operation against what it must do."""

import pytest
import torch

from arl_peers.augment import ColourAugment

OFF = {"jitter_p": 0.0, "grayscale_p": 0.0, "blur_p": 0.0}


def _images(b=4):
    return torch.rand(b, 3, 16, 20)


def test_nothing_applied_is_the_identity_and_uint8_is_scaled():
    x = torch.randint(0, 256, (3, 3, 16, 20), dtype=torch.uint8)
    out = ColourAugment(**OFF)(x)
    assert out.dtype == torch.float32 and torch.equal(out, x.float() / 255)


def test_brightness_scales_each_image_by_its_own_factor():
    x = _images(6) * 0.5  # no clamping at factors up to 1.4
    out = ColourAugment(brightness=0.4, contrast=0, saturation=0, hue=0, jitter_p=1, grayscale_p=0, blur_p=0)(x)
    factors = (out / x).flatten(1)
    assert torch.allclose(factors, factors[:, :1].expand_as(factors), atol=1e-5)  # one factor per image
    f = factors[:, 0]
    assert ((0.6 <= f) & (f <= 1.4)).all() and f.unique().numel() == 6


def test_grayscale_is_the_luma_in_every_channel():
    x = _images()
    out = ColourAugment(**{**OFF, "grayscale_p": 1.0})(x)
    luma = 0.299 * x[:, 0] + 0.587 * x[:, 1] + 0.114 * x[:, 2]
    for c in range(3):
        assert torch.allclose(out[:, c], luma, atol=1e-6)


def test_hue_rotation_keeps_luma_and_changes_colour():
    x = 0.25 + 0.5 * _images()  # away from 0 and 1, so clamping does not interfere
    aug = ColourAugment(brightness=0, contrast=0, saturation=0, hue=0.1, jitter_p=1, grayscale_p=0, blur_p=0)
    out = aug(x)
    luma = lambda im: 0.299 * im[:, 0] + 0.587 * im[:, 1] + 0.114 * im[:, 2]  # noqa: E731
    inside = ((out > 0) & (out < 1)).all(1)
    assert torch.allclose(luma(out)[inside], luma(x)[inside], atol=1e-4)
    assert (out - x).abs().max() > 0.01


def test_blur_keeps_a_flat_image_and_smooths_noise():
    aug = ColourAugment(**{**OFF, "blur_p": 1.0, "blur_sigma": [1.5, 2.0]})
    flat = torch.full((2, 3, 16, 20), 0.3)
    assert torch.allclose(aug(flat), flat, atol=1e-6)
    noise = _images()
    out = aug(noise)
    assert out.std() < 0.5 * noise.std()
    assert torch.allclose(out.mean((2, 3)), noise.mean((2, 3)), atol=0.03)


def test_views_differ_and_a_generator_repeats_them():
    x = _images(1).expand(4, -1, -1, -1)  # the same image four times
    aug = ColourAugment()
    out = aug(x, generator=torch.Generator().manual_seed(3))
    assert out.min() >= 0 and out.max() <= 1
    assert (out[0] - out[1]).abs().max() > 0 or (out[2] - out[3]).abs().max() > 0
    assert torch.equal(out, aug(x, generator=torch.Generator().manual_seed(3)))


@pytest.mark.parametrize("kwargs,needle", [({"hue": 0.7}, "augment.hue"), ({"grayscale_p": 1.5}, "augment.grayscale_p"),
                                           ({"brightness": -0.1}, "augment.brightness"),
                                           ({"blur_sigma": [2.0, 1.0]}, "augment.blur_sigma")])
def test_bad_parameters_are_named(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        ColourAugment(**kwargs)
