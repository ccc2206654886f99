"""arl-report kind=loss: the loss curves of arl-train runs and whether each has plateaued."""

import csv
import math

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


def test_plateau_is_measured_over_the_last_tenth(tmp_path):
    train_run(tmp_path / "bc" / "seed0", "bc", 0, lambda s: 0.1 + math.exp(-s / 30))          # flat at the end
    train_run(tmp_path / "bc" / "seed1", "bc", 1, lambda s: 1.0 - s / 500, resumed_at=200)    # still falling
    rows = {r["seed"]: r for r in curves.summary([tmp_path])}
    assert rows[0]["plateau"] and abs(rows[0]["drop_last_tenth"]) < 0.01
    assert not rows[1]["plateau"] and rows[1]["drop_last_tenth"] > curves.PLATEAU
    assert rows[1]["steps"] == 390  # both logged versions of the resumed run joined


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
