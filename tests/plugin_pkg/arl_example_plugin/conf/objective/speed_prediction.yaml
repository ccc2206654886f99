name: speed_prediction
hidden: 32
lr: 1.0e-3
