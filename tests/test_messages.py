"""Messages that never mislead (issue #37 item 4) and a quiet output (item 5)."""

import logging
import warnings
from types import SimpleNamespace

import pytest
import torch

import arl.cli.app  # noqa: F401  (its Hydra override handling, as under the console scripts)
from arl.cli.quiet import quiet
from arl.config import ConfigError, check_parameters, check_types
from arl.testing.compose import stage_config
from tests.cli_helpers import run_cli


@pytest.mark.parametrize("override", ["trainer.max_step=5", "+trainer.max_step=5"])
def test_a_misspelt_key_is_arls_line_with_or_without_plus(tmp_path, override):
    from arl.train.run import run

    cfg = stage_config("train", tmp_path / "run", "data.train=DATA", override)
    with pytest.raises(ConfigError) as err:
        run(cfg, tmp_path / "run")
    assert str(err.value) == "trainer.max_step: unknown key; did you mean trainer.max_steps?"


def test_a_key_like_none_lists_the_keys():
    from arl.config import check_keys

    with pytest.raises(ConfigError, match=r"^zzz: unknown key; keys: a, b$"):
        check_keys({"zzz": 1}, {"a", "b"}, "")


@pytest.mark.cli
@pytest.mark.slow  # over 8 s (pytest --durations); .ci/run runs it
def test_the_command_line_says_it_with_or_without_plus(tmp_path):
    for override in ("trainer.max_step=5", "+trainer.max_step=5"):
        proc = run_cli("arl-train", "data.train=DATA", f"out_dir={tmp_path / 'run'}", override, check=False)
        assert proc.returncode == 2 and proc.stderr.strip().splitlines()[-1] == (
            "error: trainer.max_step: unknown key; did you mean trainer.max_steps?")
        assert not (tmp_path / "run").exists()


class Untyped:
    def __init__(self, encoder, hidden=64, rate=0.5, flag=False, kind="a", other=None):
        pass


@pytest.mark.parametrize("key,value,line", [
    ("hidden", "abc", "objective.hidden: must be a whole number, not 'abc'"),
    ("rate", "fast", "objective.rate: must be a number, not 'fast'"),
    ("flag", 1, "objective.flag: must be true or false, not 1"),
])
def test_an_unannotated_parameter_takes_its_defaults_type(key, value, line):
    with pytest.raises(ConfigError, match=f"^{line}$"):
        check_parameters(Untyped, {key: value}, "objective.", "objective 'untyped'")


def test_an_unannotated_float_takes_a_whole_number_and_none_default_anything():
    check_types(Untyped, {"hidden": 32, "rate": 1, "flag": True, "kind": "b", "other": [1]}, "objective.")


def test_an_affordance_without_columns_names_the_method_and_the_docs():
    from arl.testing.contract import problems

    class NoColumns:
        name, key, kind, outputs, dtype, loss_weight, label = "x", "x", "binary", 1, torch.float32, 1.0, "x"
        head = fit_statistics = loss = predict = metrics = None

        def columns(self):
            raise NotImplementedError

    assert problems("arl.affordances", "x", NoColumns()) == [
        "does not define columns(), which its group's contract asks for (docs/plugins.md, the section on "
        "arl.affordances)"]


def test_status_takes_the_scale_of_the_folder_and_says_done(tmp_path, capsys):
    from arl.cli.experiment import _compose, _scale_of_folder
    from arl.experiment.runner import Stage
    from arl.experiment.status import report

    argv = ["recipe=quickstart", f"out_dir={tmp_path / 'exp'}", "status=true"]
    assert _scale_of_folder(argv, _compose(argv)).scale.name == "mini"
    assert "scale=mini assumed (no folder of this experiment exists at any scale)" in capsys.readouterr().err
    (tmp_path / "exp").mkdir()
    (tmp_path / "exp" / "config.yaml").write_text("scale:\n  name: cpu\n")
    assert _scale_of_folder(argv, _compose(argv)).scale.name == "cpu"
    assert capsys.readouterr().err.startswith("scale=cpu: the scale of ")
    assert report("t", tmp_path / "exp", "cpu", [Stage("report", ["arl-report"])]).splitlines()[0].endswith(": done")
    left = [Stage("pretrain expert", ["arl-train"]), Stage("report", ["arl-report"])]
    assert not report("t", tmp_path / "exp", "cpu", left).splitlines()[0].endswith(": done")


def test_a_skipped_row_is_logged_once(tmp_path, caplog):
    from arl.experiment.run import check_recipe, queue
    from arl.experiment.runner import Runner
    from arl.testing.compose import compose_stage

    cfg = check_recipe(compose_stage("reproduce", "recipe=table1_linear_probe", "scale=cpu",
                                     f"out_dir={tmp_path / 'x'}", f"dataset_dir={tmp_path / 'data'}",
                                     f"pretrain_dir={tmp_path / 'enc'}"))
    assert len(cfg.scale.get("pretrain_seeds") or []) != 1  # several seeds: a pass each
    with caplog.at_level(logging.INFO, logger="arl.experiment"):
        queue(cfg, Runner(tmp_path / "x"))
    skipped = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
    assert skipped == ["row imagenet skipped: the tiny_grid encoder has no ImageNet weights"]


@pytest.mark.parametrize("progress", [True, False])
def test_progress_false_turns_arl_trains_bar_off(tmp_path, progress):
    from arl.schema.train import Train
    from arl.schema.typed import typed
    from arl.train.trainer import build_trainer

    cfg = typed(stage_config("train", tmp_path / "run", "data.train=DATA", f"progress={progress}"), Train)
    assert (build_trainer(cfg, tmp_path / "run").progress_bar_callback is not None) is progress


def test_progress_takes_only_true_or_false(tmp_path):
    from arl.schema.train import Train
    from arl.schema.typed import typed

    with pytest.raises(ConfigError, match="^progress: must be true or false, not 'maybe'$"):
        typed(stage_config("train", tmp_path / "run", "data.train=DATA", "progress=maybe"), Train)


@pytest.mark.parametrize("verbose", ["", "1"])
def test_third_party_noise_is_filtered_unless_verbose(monkeypatch, caplog, verbose):
    monkeypatch.setenv("ARL_VERBOSE", verbose)
    tips = logging.getLogger("lightning.pytorch.utilities.rank_zero")
    monkeypatch.setattr(tips, "filters", [])
    with warnings.catch_warnings(record=True) as seen, caplog.at_level(logging.INFO):
        warnings.simplefilter("always")
        quiet()
        warnings.warn("`isinstance(treespec, LeafSpec)` is deprecated, use ...", FutureWarning, stacklevel=1)
        warnings.warn("a warning of arl's own", UserWarning, stacklevel=1)
        tips.info("💡 Tip: For seamless cloud logging ...")
    assert [str(w.message)[:13] for w in seen] == (["a warning of "] if not verbose else
                                                   ["`isinstance(t", "a warning of "])
    assert any("Tip" in r.getMessage() for r in caplog.records) is bool(verbose)


def test_the_kits_skip_speaks_to_a_plugin_author():
    from arl.testing.plugin import pytest_generate_tests

    calls = []
    config = SimpleNamespace(_arl_selection={"arl.agents": []}, getoption=lambda name: "my-dist")
    metafunc = SimpleNamespace(module=SimpleNamespace(__name__="arl.testing.test_agents"), fixturenames=["agent_name"],
                               config=config, parametrize=lambda *a, **k: calls.append((a, k)))
    pytest_generate_tests(metafunc)
    (argument, [param]), _ = calls[0]
    assert argument == "agent_name"
    assert param.marks[0].kwargs["reason"] == "my-dist brings no arl.agents plugin: nothing of that group to test"
