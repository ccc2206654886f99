"""arl: action-based representation learning for autonomous driving."""

__version__ = "0.1.0"
