"""The seam between the workflow's study planning and the analysis: knobs, study points, the study spec.

Contract: :data:`KNOBS` defines every knob of the accuracy-cost study once (its point-name tag, the
units of its value, a long name, whether it changes the analysis only); the workflow
(workflow/lib/ringshear_workflow/study.py) plans the points from it and hands the analysis one
:class:`StudySpec`: the reference's name, one frozen :class:`StudyPoint` per point (its knob, files,
cost parts, time step) and the comparison settings. ``StudySpec.to_json`` / ``from_json`` carry it
through Snakemake's params as one canonical JSON string (the same keys as the dict of before, so
the rule's params, and so its reruns, do not change). No imports beyond the standard library: the
Snakefile reads this at parse time.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

#: knob value of combination rows and of the reference
COMBINATION, REFERENCE_KNOB = "combination", "reference"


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


def knob_legend() -> str:
    """'dt = t_c,min / n, fo = f_o, ...': what the tags of a combination's settings stand for."""
    return ", ".join(f"{k.tag} = {k.symbol}" for k in KNOBS.values())


@dataclass(frozen=True)
class StudyPoint:
    """One point of the study, as the analysis needs it (all times in s, lengths in m).

    ``knob`` is a key of KNOBS, REFERENCE_KNOB or COMBINATION; ``value`` the knob's value (nan for the
    reference and combinations) in ``unit``; ``fields``, ``bands``, ``shear`` the files to measure
    (``shear``: the run the point analyses); ``t_max`` the shearing time the point needs; ``share``
    the fraction of that run it is charged; ``cost_parts`` (benchmark file, factor) pairs whose
    weighted sum of seconds is its cost; ``settings`` / ``combination`` a combination's knobs, as
    point-name tags and as (knob, value) pairs (empty for one-knob points).
    """
    name: str
    knob: str
    value: float
    analysis_only: bool
    unit: str
    fields: str
    bands: str
    shear: str
    t_max: float
    share: float
    cost_parts: tuple[tuple[str, float], ...]
    dt: float
    dt_over_tc: float
    R_i: float
    settings: str = ""
    combination: tuple[tuple[str, float], ...] = ()

    def __post_init__(self):
        if self.knob not in KNOBS and self.knob not in (REFERENCE_KNOB, COMBINATION):
            raise ValueError(f"StudyPoint {self.name}: knob {self.knob!r}; allowed: {', '.join(KNOBS)}, "
                             f"{REFERENCE_KNOB!r}, {COMBINATION!r}")
        for k, _ in self.combination:
            if k not in KNOBS:
                raise ValueError(f"StudyPoint {self.name}: combination knob {k!r}; allowed: {', '.join(KNOBS)}")

    def to_dict(self) -> dict:
        """JSON-able, with the keys of the workflow's spec rows."""
        return {"name": self.name, "knob": self.knob, "value": self.value, "analysis_only": self.analysis_only,
                "unit": self.unit, "fields": self.fields, "bands": self.bands, "shear": self.shear,
                "t_max": self.t_max, "share": self.share, "cost_parts": [list(p) for p in self.cost_parts],
                "dt": self.dt, "dt_over_tc": self.dt_over_tc, "R_i": self.R_i, "settings": self.settings,
                "combination": [list(p) for p in self.combination]}

    @classmethod
    def from_dict(cls, row: dict) -> "StudyPoint":
        return cls(name=row["name"], knob=row["knob"], value=float(row["value"]),
                   analysis_only=bool(row["analysis_only"]), unit=row["unit"], fields=row["fields"],
                   bands=row["bands"], shear=row["shear"], t_max=float(row["t_max"]), share=float(row["share"]),
                   cost_parts=tuple((str(p), float(f)) for p, f in row["cost_parts"]), dt=float(row["dt"]),
                   dt_over_tc=float(row["dt_over_tc"]), R_i=float(row["R_i"]), settings=row.get("settings", ""),
                   combination=tuple((str(k), float(v)) for k, v in row.get("combination", [])))


@dataclass(frozen=True)
class StudySpec:
    """The whole study: the reference point's name, the points in study order, the compare settings."""
    reference: str
    points: tuple[StudyPoint, ...]
    compare: dict = field(default_factory=dict)

    def __post_init__(self):
        names = [p.name for p in self.points]
        if self.reference not in names:
            raise ValueError(f"StudySpec: reference {self.reference!r} not among the points {names}")

    @property
    def knob_long_names(self) -> dict[str, str]:
        return {k: v.long_name for k, v in KNOBS.items()}

    def to_dict(self) -> dict:
        return {"reference": self.reference, "points": [p.to_dict() for p in self.points],
                "compare": dict(sorted(self.compare.items())), "knob_long_names": self.knob_long_names}

    @classmethod
    def from_dict(cls, spec: dict) -> "StudySpec":
        return cls(spec["reference"], tuple(StudyPoint.from_dict(r) for r in spec["points"]),
                   dict(spec.get("compare", {})))

    @classmethod
    def from_json(cls, text: str) -> "StudySpec":
        return cls.from_dict(json.loads(text))

