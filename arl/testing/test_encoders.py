"""Every selected encoder: z from (image, speed, command), feature maps by stage."""

import torch

from arl.config import build_plugin
from arl.testing.compose import plugin_config


def test_encoder_interface(encoder_name):
    enc = build_plugin("encoders", plugin_config("encoder", encoder_name)).eval()
    img = torch.randint(0, 256, (2, 3, 88, 200), dtype=torch.uint8)
    z = enc(img, torch.tensor([0.0, 5.0]), torch.tensor([0, 3]))
    assert z.shape == (2, enc.out_dim)
    maps = enc.feature_maps(img)
    assert len(maps) >= 1 and all(m.dim() == 4 and m.shape[0] == 2 for m in maps.values())
    assert enc.image_features(img).shape == (2, enc.image_dim)
    assert enc.stage_channels() == {k: m.shape[1] for k, m in maps.items()}
    # the measurements matter: same image, other speed or command, other z
    assert not torch.allclose(z[0], enc(img[:1], torch.tensor([5.0]), torch.tensor([0]))[0])
    assert not torch.allclose(enc(img[:1], torch.tensor([0.0]), torch.tensor([2]))[0], z[0])


def test_encoder_takes_any_sensor_shape(encoder_name):
    """A sensor plugin may render another size (the bird's-eye view is 192 x 192)."""
    enc = build_plugin("encoders", plugin_config("encoder", encoder_name)).eval()
    z = enc(torch.randint(0, 256, (2, 3, 96, 96), dtype=torch.uint8), torch.zeros(2), torch.zeros(2, dtype=torch.long))
    assert z.shape == (2, enc.out_dim) and torch.isfinite(z).all()
