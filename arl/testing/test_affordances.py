"""Every selected affordance: its label read from collected samples, its head trained,
every metric it returns shown in a report column."""

import math

import torch

from arl.data.format import read_manifest
from arl.probe.fit import fit_statistics, total_loss
from arl.probe.labels import read_labels
from arl.probe.model import affordances_by_name
from arl.probe.run import check_columns
from arl.report.table import metric_values
from arl.words import PROBE_MODES


def test_affordance_reads_its_label_from_collected_data(affordance_name, town_data):
    (aff,) = affordances_by_name([affordance_name])
    labels = read_labels(town_data, [aff])[aff.name]
    assert labels.dtype == aff.dtype and labels.ndim == 1 and len(labels) == read_manifest(town_data)["frames"]
    if aff.kind != "regression":
        assert 0 <= int(labels.min()) and int(labels.max()) < aff.outputs


def test_affordance_learns_and_reports_every_metric(affordance_name, town_data):
    (aff,) = affordances_by_name([affordance_name])
    labels = read_labels(town_data, [aff])
    z = torch.randn(len(labels[aff.name]), 32)
    for mode in PROBE_MODES:
        head = aff.head(32, mode)
        out = head(z)
        assert out.shape == (len(z), aff.outputs)
        loss, _ = total_loss([aff], {aff.name: out}, labels, fit_statistics([aff], labels))
        assert loss.dim() == 0 and torch.isfinite(loss)
        loss.backward()
        assert all(p.grad is not None for p in head.parameters())
    prediction = aff.predict(out.detach())
    assert prediction.shape == (len(z),)
    metrics = aff.metrics(labels[aff.name], prediction)
    check_columns(aff, metrics)  # every number has a column
    values = metric_values(metrics)
    assert values, "an affordance measures something"
    assert all(v is None or isinstance(v, (int, float)) and (math.isnan(v) or math.isfinite(v))
               for v in values.values())
