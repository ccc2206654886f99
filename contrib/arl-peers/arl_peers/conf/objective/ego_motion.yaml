# Ego-motion, PPGeo-style (Wu et al., ICLR 2023, second stage): the car's motion
# (dx, dy, dyaw) from t to t+k (k = data.offset) from the image at t; needs labels.pose
name: ego_motion
lr: 2.0e-4                # arl's protocol (every objective: Adam 2e-4, halved at 3/4)
lr_milestones: [75000]
lr_gamma: 0.5
translation_weight: 1.0   # per metre of dx, dy error
yaw_weight: 10.0          # per radian: a yaw error moves the image as a 10 m-deep sideways error
hidden: 256               # channels of the motion decoder
augment:                  # PPGeo's colour augmentation of the encoder's input
  brightness: 0.2
  contrast: 0.2
  saturation: 0.2
  hue: 0.1
  jitter_p: 0.8
  grayscale_p: 0.2
  blur_p: 0.5
  blur_sigma: [0.1, 2.0]  # pixels
