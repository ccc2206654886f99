"""An objective from outside arl: predict the ego speed from the image alone."""

from torch import nn

from arl.api import Objective


class SpeedPrediction(Objective):
    """Speed prediction from image features (an example third-party objective)."""

    def __init__(self, encoder, hidden: int = 64, **optim):
        super().__init__(encoder, **optim)
        self.head = nn.Sequential(nn.Linear(encoder.image_dim, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def training_step(self, batch, batch_idx):
        pred = self.head(self.encoder.image_features(batch["image"])).squeeze(1)
        loss = (pred - batch["speed"]).abs().mean()
        return self.log_losses({"loss": loss}, len(pred))
