"""Objective parameters checked as strictly as arl checks its own: errors name the key."""

from __future__ import annotations

import contextlib

from arl.api import ConfigError, accepted_parameters, check_keys

from .augment import ColourAugment


@contextlib.contextmanager
def objective_errors():
    """A module's ValueError ('temperature: must be > 0 ...') as arl's one-line ConfigError."""
    try:
        yield
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError(f"objective.{exc}") from None


def augment_from(section: dict | None, defaults: dict) -> ColourAugment:
    """The augmentation of ``objective.augment``: the paper's ``defaults``, overridden key by key."""
    params = {**defaults, **(section or {})}
    check_keys(params, accepted_parameters(ColourAugment), "objective.augment.")
    with objective_errors():
        return ColourAugment(**params)
