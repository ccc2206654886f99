"""drive.borrows: a driving recipe's rows that another recipe runs with the same commands
run once, in the lender's folders (arl.experiment.borrow)."""

import re

import pytest
from omegaconf import open_dict

from arl.config import ConfigError
from arl.experiment.run import queue
from arl.testing.compose import compose_stage


def _planned(recipe: str, root, *overrides: str) -> list[tuple[str, list[str]]]:
    cfg = compose_stage("reproduce", f"recipe={recipe}", "scale=cpu", f"out_dir={root / f'{recipe}_cpu'}",
                        f"pretrain_dir={root / 'enc'}", f"dataset_dir={root / 'data'}", *overrides)
    commands = []
    queue(cfg, lambda name, args: commands.append((name, args)))
    return commands


def _value(args: list[str], key: str) -> str:
    return next(a for a in args if a.startswith(f"{key}="))[len(key) + 1:]


def _in(commands, tool: str, folder) -> list[list[str]]:
    return [args for _, args in commands if args[0] == tool and _value(args, "out_dir").startswith(f"{folder}/")]


def test_table4_runs_the_rows_of_table3s_commands_in_table3s_folders(tmp_path):
    """Table 4's five-hour-label rows on no data and on 50 h are Table 3's none and BC rows:
    they fine-tune and drive with Table 3's very commands, in its folders under its names,
    and Table 4's report shows them under its own names."""
    four = _planned("table4_data_ablation", tmp_path)
    three = _planned("table3_driving", tmp_path)
    for lender in ("none", "bc"):
        for tool in ("arl-probe", "arl-drive"):
            lent = _in(four, tool, tmp_path / "table3_driving_cpu" / tool[4:] / lender)
            assert len(lent) == (3 if tool == "arl-probe" else 9)
            assert {_value(args, "label") for args in lent} == {lender}
            assert sorted(lent) == sorted(_in(three, tool, tmp_path / "table3_driving_cpu" / tool[4:] / lender))
    lender = str(tmp_path / "table3_driving_cpu")
    lent = [name for name, args in four if args[0] in ("arl-probe", "arl-drive") and lender in _value(args, "out_dir")]
    assert lent and all(name.endswith(" (table3_driving_cpu's)") for name in lent)  # its stages say whose
    own = tmp_path / "table4_data_ablation_cpu"
    assert not _in(four, "arl-probe", own / "probe" / "five_hours_labels_no_data")
    assert len(_in(four, "arl-probe", own / "probe" / "half_hour_labels_no_data")) == 3
    report = next(args for name, args in four if name == "report")
    runs = _value(report, "runs").strip("[]").split(",")
    names = dict(zip(runs, re.findall(r"'([^']*)'", _value(report, "labels"))))
    assert len(names) == len(runs) == 8
    assert names[str(tmp_path / "table3_driving_cpu" / "drive" / "bc")] == "five hours labels, 50 h data"
    assert names[str(own / "drive" / "half_hour_labels_5_h_data")] == ""


def test_a_row_of_the_lenders_own_name_is_borrowed_and_its_stages_say_so(tmp_path):
    """The BC-driving supplement's BC row is Table 3's, named alike: no label to give, but
    its stages run in Table 3's folders and say so."""
    supp = _planned("supp_bc_driving_vs_pretraining", tmp_path)
    probes = [(name, args) for name, args in supp if args[0] == "arl-probe"]
    assert len(probes) == 3 and all(_value(args, "out_dir").startswith(str(tmp_path / "table3_driving_cpu/probe/bc/"))
                                    and name.endswith(" (table3_driving_cpu's)") for name, args in probes)
    assert not any(a.startswith("labels=") for _, args in supp for a in args)


def test_a_row_is_borrowed_only_where_its_commands_are_the_lenders(tmp_path):
    """Probed on the image alone, Table 4's rows are no row of Table 3's (the joint probe):
    every run stays in Table 4's folders and its report names no row."""
    four = _planned("table4_data_ablation", tmp_path, "++probe.inputs=image")
    assert not [args for _, args in four if str(tmp_path / "table3_driving_cpu") in " ".join(args)]
    assert not any(a.startswith("labels=") for _, args in four for a in args)


@pytest.mark.parametrize("name, message", [
    ("table9", r"drive.borrows: 'table9' is not a recipe \(.*table3_driving"),
    ("table4_data_ablation", r"drive.borrows: 'table4_data_ablation' is this recipe; name another")])
def test_borrows_names_another_recipe(tmp_path, name, message):
    cfg = compose_stage("reproduce", "recipe=table4_data_ablation", "scale=cpu", f"out_dir={tmp_path / 'x'}",
                        f"dataset_dir={tmp_path / 'data'}")
    with open_dict(cfg):
        cfg.drive.borrows = [name]
    with pytest.raises(ConfigError, match=message):
        queue(cfg, lambda name, args: None)
