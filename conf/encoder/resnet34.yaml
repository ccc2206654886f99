# the paper's encoder; pretrained=true starts from torchvision's ImageNet weights
# (read from the local torch hub cache, never downloaded)
name: resnet34
pretrained: false
out_dim: 512
measurement_dim: 128
