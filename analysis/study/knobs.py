"""The study's knobs and its records: the seam between the study's layout and its analysis.

Contract: :data:`KNOBS` defines every knob of the accuracy-cost study once (its point-name tag, the
units of its value, a long name, whether it changes the analysis only); the layout
(analysis.study.layout) plans the points from it and hands the analysis one
:class:`StudySpec`: the reference's name, one frozen :class:`StudyPoint` per point (its knob, its runs
per seed with their files and cost parts, the point its deviations are paired with) and the
comparison settings. ``StudySpec.to_json`` / ``from_json`` carry it
through Snakemake's params as one canonical JSON string. No imports beyond the standard library: the
Snakefile reads this at parse time.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

#: knob value of combination rows and of the reference
COMBINATION, REFERENCE_KNOB = "combination", "reference"
#: knob value of the rate axis (acc_rate<f_o>: the rate base with f_o changed, paired with its slowest rate)
#: and of the noise floor (acc_noise: the reference with other seeds, paired with the reference)
RATE, NOISE = "rate", "noise"
POINT_KINDS = (REFERENCE_KNOB, COMBINATION, RATE, NOISE)


@dataclass(frozen=True)
class Knob:
    """One speed knob: the point-name tag (``acc_<tag><value>``), the units of its value, what it changes,
    whether it changes the analysis only, and the symbol the table's legend gives for its tag."""
    tag: str
    unit: str
    long_name: str
    analysis_only: bool
    symbol: str


KNOBS: dict[str, Knob] = {
    "dt_fraction": Knob("dt", "1", "time step as t_c,min / n", False, "t_c,min / n"),
    "f_o": Knob("fo", "s-1", "rotation rate of the outer cylinder (strain kept)", False, "f_o"),
    "wedge_angle_deg": Knob("wedge", "degree", "opening angle of the periodic wedge", False, "opening angle"),
    "k_n": Knob("kn", "N m-1", "normal stiffness (dt/t_c and restitution kept)", False, "k_n"),
    "t_start": Knob("tstart", "s", "shearing time before averaging (window length kept)", True, "t_start"),
    "window_snapshots": Knob("win", "1", "snapshots in the averaging window", True, "window snapshots"),
    "bin_size": Knob("bin", "m", "coarse-graining cell size dr = dz", True, "cell size"),
}


@dataclass(frozen=True)
class StudyRun:
    """One seed of a study point: its run name and packing seed, the seed of the paired reference run,
    its files (``shear``: the run it analyses), the shearing time it needs (s), the share of that run it
    is charged, and ``cost_parts``: (output file, Snakemake benchmark file, factor) triples whose
    weighted job costs (CPU seconds from the output's ``job_cpu_seconds``, wall seconds from the
    benchmark) sum to what producing this run alone costs."""
    run: str
    seed: int
    pair_seed: int
    fields: str
    bands: str
    shear: str
    t_max: float
    share: float
    cost_parts: tuple[tuple[str, str, float], ...]

    def to_dict(self) -> dict:
        return {"run": self.run, "seed": self.seed, "pair_seed": self.pair_seed, "fields": self.fields,
                "bands": self.bands, "shear": self.shear, "t_max": self.t_max, "share": self.share,
                "cost_parts": [list(p) for p in self.cost_parts]}

    @classmethod
    def from_dict(cls, row: dict) -> "StudyRun":
        return cls(run=row["run"], seed=int(row["seed"]), pair_seed=int(row["pair_seed"]), fields=row["fields"],
                   bands=row["bands"], shear=row["shear"], t_max=float(row["t_max"]), share=float(row["share"]),
                   cost_parts=tuple((str(a), str(b), float(f)) for a, b, f in row["cost_parts"]))


@dataclass(frozen=True)
class StudyPoint:
    """One point of the study, as the analysis needs it (all times in s, lengths in m).

    ``knob`` is a key of KNOBS or one of POINT_KINDS; ``value`` the knob's value (nan for the
    reference, combinations and the noise floor; f_o for the rate axis) in ``unit``; ``runs`` one
    :class:`StudyRun` per seed; ``paired_with`` the point whose runs of the same (pair) seed its
    deviations are taken from ('' for the reference and the rate axis's slowest point);
    ``settings`` / ``combination`` the knobs applied to the reference, as point-name tags and as
    (knob, value) pairs; ``n_particles`` (mobile + glued) and ``steps`` (shear steps) of its run.
    """
    name: str
    knob: str
    value: float
    analysis_only: bool
    unit: str
    runs: tuple[StudyRun, ...]
    paired_with: str
    dt: float
    dt_over_tc: float
    R_i: float
    settings: str = ""
    combination: tuple[tuple[str, float], ...] = ()

    def __post_init__(self):
        if self.knob not in KNOBS and self.knob not in POINT_KINDS:
            raise ValueError(f"StudyPoint {self.name}: knob {self.knob!r}; allowed: {', '.join(KNOBS)}, "
                             f"{', '.join(map(repr, POINT_KINDS))}")
        for k, _ in self.combination:
            if k not in KNOBS:
                raise ValueError(f"StudyPoint {self.name}: combination knob {k!r}; allowed: {', '.join(KNOBS)}")

    def to_dict(self) -> dict:
        return {"name": self.name, "knob": self.knob, "value": self.value, "analysis_only": self.analysis_only,
                "unit": self.unit, "runs": [r.to_dict() for r in self.runs], "paired_with": self.paired_with,
                "dt": self.dt, "dt_over_tc": self.dt_over_tc, "R_i": self.R_i, "settings": self.settings,
                "combination": [list(p) for p in self.combination]}

    @classmethod
    def from_dict(cls, row: dict) -> "StudyPoint":
        return cls(name=row["name"], knob=row["knob"], value=float(row["value"]),
                   analysis_only=bool(row["analysis_only"]), unit=row["unit"],
                   runs=tuple(StudyRun.from_dict(r) for r in row["runs"]), paired_with=row["paired_with"],
                   dt=float(row["dt"]), dt_over_tc=float(row["dt_over_tc"]), R_i=float(row["R_i"]),
                   settings=row.get("settings", ""),
                   combination=tuple((str(k), float(v)) for k, v in row.get("combination", [])))


@dataclass(frozen=True)
class StudySpec:
    """The whole study: the reference point's name, the points in study order, the compare settings, and
    ``reference_settings``: the reference's value of every knob (knob -> value in the knob's units)."""
    reference: str
    points: tuple[StudyPoint, ...]
    compare: dict = field(default_factory=dict)
    reference_settings: dict = field(default_factory=dict)

    def __post_init__(self):
        names = [p.name for p in self.points]
        if self.reference not in names:
            raise ValueError(f"StudySpec: reference {self.reference!r} not among the points {names}")

    @property
    def knob_long_names(self) -> dict[str, str]:
        return {k: v.long_name for k, v in KNOBS.items()}

    def to_dict(self) -> dict:
        return {"reference": self.reference, "points": [p.to_dict() for p in self.points],
                "compare": dict(sorted(self.compare.items())), "knob_long_names": self.knob_long_names,
                "reference_settings": dict(sorted(self.reference_settings.items()))}

    @classmethod
    def from_dict(cls, spec: dict) -> "StudySpec":
        return cls(spec["reference"], tuple(StudyPoint.from_dict(r) for r in spec["points"]),
                   dict(spec.get("compare", {})), dict(spec.get("reference_settings", {})))

    @classmethod
    def from_json(cls, text: str) -> "StudySpec":
        return cls.from_dict(json.loads(text))

