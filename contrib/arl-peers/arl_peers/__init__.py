"""arl-peers: the later peers of arl's pre-training objectives, as an outside plugin.

``aco``: action-conditioned contrastive learning (Zhang, Peng and Zhou, ECCV 2022).
``ego_motion``: future ego-motion from one image, PPGeo's second stage (Wu et al.,
ICLR 2023) with the simulator's poses in place of its self-supervised first stage.
"""
