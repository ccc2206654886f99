"""arl-report kind=loss: the loss curves of arl-train runs and whether each has plateaued."""

import csv
import io
import math

import numpy as np
import pytest

from arl.report import curves

from cli_helpers import run_cli


def train_run(folder, objective: str, seed: int, loss, steps: int = 400, resumed_at: int | None = None,
              data: str = "data/cpu_t1_50h"):
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(f"objective: {{name: {objective}}}\nseed: {seed}\n"
                                        f"data: {{train: {data}}}\n")
    versions = [range(0, steps, 10)] if resumed_at is None else [range(0, resumed_at, 10), range(resumed_at, steps, 10)]
    for v, span in enumerate(versions):
        (folder / "logs" / f"version_{v}").mkdir(parents=True)
        with open(folder / "logs" / f"version_{v}" / "metrics.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["step", "train/loss", "train/action"])
            for step in span:
                w.writerow([step, loss(step), ""])


def test_plateau_is_measured_over_the_last_fifth(tmp_path):
    train_run(tmp_path / "bc" / "seed0", "bc", 0, lambda s: 0.1 + math.exp(-s / 30), steps=1000)  # flat at the end
    train_run(tmp_path / "bc" / "seed1", "bc", 1, lambda s: 1.0 - s / 2000, steps=1000, resumed_at=500)  # falling
    train_run(tmp_path / "bc" / "seed2", "bc", 2, lambda s: 1.0 - s / 2000)  # 40 points: 8 in the last fifth
    rows = {r["seed"]: r for r in curves.summary([tmp_path])}
    assert rows[0]["plateau"] is True and abs(rows[0]["fall_last_fifth"]) < 1e-6
    assert rows[1]["plateau"] is False and rows[1]["fall_last_fifth"] > curves.PLATEAU_FALL
    assert rows[1]["steps"] == 990  # both logged versions of the resumed run joined
    assert rows[2]["plateau"] is None and rows[2]["fall_last_fifth"] is None and rows[2]["fall_se"] is None
    table = {r["seed"]: r for r in csv.DictReader(io.StringIO(curves.to_csv(list(rows.values()))))}
    assert (table["1"]["plateau"], table["2"]["plateau"], table["2"]["fall_se"]) == ("False", "", "")
    assert float(table["1"]["fall_last_fifth"]) == pytest.approx(rows[1]["fall_last_fifth"], abs=1e-4)


def reference_fall(curve):
    """The rule written out with numpy: the line through (step, log loss) over the last
    fifth, its slope's standard error sqrt(SSR / (n - 2) / Sxx), both times the span."""
    tail = np.array(curve[-int(len(curve) * 0.2):], dtype=float)
    x, y = tail[:, 0], np.log(tail[:, 1])
    slope, intercept = np.polyfit(x, y, 1)
    se = np.sqrt(np.sum((y - (slope * x + intercept)) ** 2) / (len(x) - 2) / np.sum((x - x.mean()) ** 2))
    span = x[-1] - x[0]
    return -slope * span, se * span


def logged(loss, noise=0.0, steps=3000, every=50, seed=0):
    """A curve as arl-train logs it: one point every ``every`` steps, with relative noise."""
    rng = np.random.default_rng(seed)
    return [(s, float(loss(s) * (1 + noise * rng.standard_normal()))) for s in range(every - 1, steps, every)]


@pytest.mark.parametrize("name,curve,plateau", [
    # still falling 5 % (of log loss) over its last fifth: steps 2449..2999, 12 of 60 points
    ("decay", logged(lambda s: 2 * math.exp(-0.05 * s / 550), noise=0.01), False),
    ("flat, noisy", logged(lambda s: 0.5, noise=0.005), True),  # 5 % per batch, meaned over 50
    # noise of 30 % per point: the fall cannot be bounded below 2 %, so it is no plateau
    ("flat, very noisy", [(s, 0.5 * (1.3 if i % 2 else 0.7)) for i, (s, _) in enumerate(logged(lambda s: 1))], False),
    ("rising", logged(lambda s: 0.1 + s / 1e4, noise=0.01), True),  # not falling: more steps would not help
])
def test_the_rule_against_a_reference(name, curve, plateau):
    fall, se = curves.plateau_fall(curve)
    want_fall, want_se = reference_fall(curve)
    assert (fall, se) == (pytest.approx(want_fall, abs=1e-9), pytest.approx(want_se, abs=1e-9))
    assert curves.on_plateau((fall, se)) is plateau
    assert (fall + se < curves.PLATEAU_FALL) is plateau
    if name == "decay":
        assert fall == pytest.approx(0.05, abs=0.02) and se < 0.02
    if name == "flat, very noisy":
        assert abs(fall) < se and se > curves.PLATEAU_FALL


def test_too_few_points_cannot_tell():
    assert curves.plateau_fall(logged(lambda s: 1.0, steps=49 * 50)) is None  # 49 points: 9 in the last fifth
    assert curves.plateau_fall(logged(lambda s: 1.0, steps=50 * 50)) == (pytest.approx(0), pytest.approx(0))
    assert curves.on_plateau(None) is None
    assert curves.plateau_fall([(s, 0.0) for s in range(100)]) is None  # no log of a zero loss


def test_arl_report_draws_the_curves(tmp_path):
    for obj in ("bc", "inverse"):
        for seed in (0, 1):
            train_run(tmp_path / "enc" / obj / f"seed{seed}", obj, seed, lambda s: 0.2 + 1 / (1 + s))
    out = tmp_path / "report"
    run_cli("arl-report", "kind=loss", f"runs=[{tmp_path / 'enc'}]", "name=t1_loss", f"out_dir={out}")
    assert (out / "t1_loss.png").stat().st_size > 10_000
    table = list(csv.DictReader(open(out / "t1_loss.csv")))
    assert [(r["objective"], r["seed"]) for r in table] == [("bc", "0"), ("bc", "1"), ("inverse", "0"),
                                                            ("inverse", "1")]


def test_one_panel_per_objective_and_dataset(tmp_path):
    """Table 2 pre-trains inverse on expert and on random data: their seeds are two panels."""
    for data in ("data/cpu_t1_20h", "data/cpu_t1_20h_random"):
        for seed in (0, 1):
            train_run(tmp_path / data.split("/")[1] / f"seed{seed}", "inverse", seed, lambda s: 1 / (1 + s), data=data)
    groups = curves.panels(curves.summary([tmp_path]))
    assert [(name, [r["seed"] for r in rows]) for name, rows in groups] == [
        ("inverse (cpu_t1_20h)", [0, 1]), ("inverse (cpu_t1_20h_random)", [0, 1])]
    train_run(tmp_path / "bc", "bc", 0, lambda s: 1 / (1 + s), data="data/cpu_t1_20h")
    train_run(tmp_path / "bc_solo" / "x", "bc", 0, lambda s: 1 / (1 + s))
    one_set = [r for r in curves.summary([tmp_path]) if r["dataset"] == "cpu_t1_20h"]
    assert sorted(name for name, _ in curves.panels(one_set)) == ["bc", "inverse"]  # one dataset: names only
    assert [name for name, _ in curves.panels([r for r in one_set if r["objective"] == "inverse"])] == [
        "inverse (cpu_t1_20h)"]
