# exports the encoder with torchvision's ImageNet weights (needs encoder=resnet34)
name: imagenet
