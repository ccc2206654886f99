"""arl-experiment's config (conf/reproduce.yaml with a recipe and a scale).

A recipe's sections may leave keys out (``probe.inputs``, ``drive.end_to_end``): those
default to null here, which adds no key to the config; the stages then take their own
default (arl.experiment.stages)."""

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

from omegaconf import MISSING

from arl.schema.fields import above, at_least, needed, one_of, within, word_or_count
from arl.schema.train import Section
from arl.words import AUGMENTS, BALANCES, INPUTS, PROBE_MODES, ROUTES_PER_TOWN, WEATHERS_PER_ROUTE


@dataclass
class ProbeSteps:
    linear: int = at_least(1)
    finetune: int = at_least(1)


@dataclass
class FinetuneAugment:
    """``scale.finetune.augment``: the arl-probe ``augment`` keys a scale sets; the
    strengths it leaves out stay conf/probe.yaml's."""

    name: str = one_of(*AUGMENTS)
    gamma: float = within(0, 3)


@dataclass
class Finetune:
    """``scale.finetune``: arl-probe's measures against the inertia problem for every
    fine-tuning of the scale (conf/probe.yaml says what each does; 0 and none: the paper)."""

    speed_loss: float = at_least(0)
    speed_dropout: float = within(0, 1)  # passed to the probes whose heads see the speed (inputs=joint)
    augment: FinetuneAugment = MISSING
    balance: str = one_of(*BALANCES)


@dataclass
class Scale:
    """``scale``: the sizes a recipe runs at (conf/scale/)."""

    name: str = MISSING
    prefix: str = MISSING
    encoder: str = MISSING
    imagenet: bool = MISSING
    trainer: str = MISSING
    pretrain_steps: int = at_least(1)
    pretrain_seeds: List[int] = MISSING
    probe_seeds: Optional[List[int]] = MISSING
    lr_halve_at: int = at_least(0)
    batch_size: int = at_least(1)
    cameras: List[str] = MISSING
    loader_workers: Any = word_or_count("auto")
    labels: Dict[str, Any] = MISSING  # key -> a fraction of the source set or hours ('0.5h'): arl.experiment.run
    probe_steps: ProbeSteps = MISSING
    probe_batch_size: int = at_least(1)
    finetune: Finetune = MISSING
    routes: int = within(1, ROUTES_PER_TOWN)
    max_route_m: Optional[float] = above(0)
    repetitions: int = at_least(1)
    weathers_per_route: str = one_of(*WEATHERS_PER_ROUTE)
    blocked_s: Optional[float] = above(0)  # arl-drive's: end a clear wait this long (null: never, as NoCrash)


@dataclass
class PretrainRow:
    label: str = MISSING
    objective: str = MISSING
    dataset: str = MISSING  # a key of datasets
    package: Optional[str] = None  # the outside package of the objective: the row is left out without it
    # "first": the row pre-trains, probes and drives from the experiment's first pre-training
    # seed only (a row no claim compares, kept in the table without tripling its cost)
    encoder_seeds: Optional[str] = one_of("all", "first", default=None)


@dataclass
class ProbePlan:
    mode: str = one_of(*PROBE_MODES)
    seeds: List[int] = MISSING
    inputs: Any = one_of(*INPUTS, default=None)  # one or a list
    encoder_seeds: Optional[str] = one_of("all", "first", default=None)


@dataclass
class Condition:
    town: str = MISSING
    weather: str = MISSING


@dataclass
class DrivePlan:
    traffic: List[str] = MISSING
    conditions: List[Condition] = MISSING
    end_to_end: Optional[List[str]] = None  # pretrain labels whose BC network drives itself
    borrows: Optional[List[str]] = None  # recipes whose rows of the same commands are this one's (experiment.borrow)


@dataclass
class ReportPlace:
    dir: str = MISSING


@dataclass
class Compare:
    """One set of a claim's comparisons (arl.report.claims): each of ``rows`` against each of
    ``against`` on each of ``metrics`` (and, for driving rows, per condition or cell)."""

    rows: Optional[List[str]] = None  # the rows the claim says are better; null: the recipe's pretrain rows, in order
    against: Optional[List[str]] = None  # "{row}" reads as the row compared ("{row} random")
    # probe rows: <affordance>.f1, <affordance>.<regime> or <affordance>.regimes; driving: success or red_light
    metrics: List[str] = MISSING
    order: Optional[List[str]] = None  # the loops' nesting, outermost first, of rows, against, metrics, conditions
    per: str = one_of("condition", "cell", default="condition")  # driving: pooled over a condition's traffic or not
    # driving: the conditions the runs drove, or the recipe's (a condition not driven yet is missing)
    conditions: str = one_of("runs", "recipe", default="runs")
    optional: Optional[List[str]] = None  # rows left out of the comparisons where they were not run
    recipe: Optional[str] = None  # whose runs are compared (null: the recipe the claim is declared in)
    trend: bool = False  # one trend test over the rows in their order (the least data first), no against


@dataclass
class Cell:
    town: str = MISSING
    traffic: str = MISSING


@dataclass
class Claim:
    """A claim of the paper that ``arl findings`` tests on the recipe's runs (docs/results/findings.md)."""

    key: str = MISSING  # its letter on the page; the page lists the claims by key
    claim: str = MISSING
    quote: str = MISSING  # the paper's words
    source: str = MISSING  # the table it is read from
    note: Optional[str] = None
    compare: Optional[List[Compare]] = None
    # a count, not a comparison: every episode in that cell of the ground-truth runs
    # (arl findings --ground-truth) succeeds
    all_succeed: Optional[Cell] = None


@dataclass
class Experiment:
    stage: str = MISSING
    name: str = needed("a recipe (recipe=table1_linear_probe) or a name")
    title: str = MISSING
    scale: Scale = MISSING
    datasets: Dict[str, str] = MISSING
    pretrain: List[PretrainRow] = MISSING
    # {from: a datasets key, labels: a key of scale.labels or a list of them}: 'from' is
    # a Python keyword, which no dataclass field can be named; arl.experiment.run checks it
    labelled: Optional[Section] = MISSING
    test: Optional[str] = MISSING
    probe: Optional[ProbePlan] = MISSING
    drive: Optional[DrivePlan] = MISSING
    claims: Optional[List[Claim]] = None  # what arl findings tests on its runs
    report: ReportPlace = MISSING
    out_dir: str = MISSING
    dataset_dir: str = MISSING
    pretrain_dir: str = MISSING
    launcher: str = MISSING
    workers: int = at_least(1)
    dry_run: bool = MISSING
    status: bool = MISSING
