"""Typed results of the studies: attributes, ``to_dict()``, ``to_pandas()``, ``_repr_html_``.

Each result keeps the library's numbers as they came (SI units, the unit in each name); numpy
arrays for series. ``to_dict()`` gives plain Python data (lists for arrays), ready for JSON.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any, Dict, List, Optional

import numpy as np


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if is_dataclass(v) and not isinstance(v, type):
        return {f.name: _plain(getattr(v, f.name)) for f in fields(v)}
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _frame(rows: List[Dict[str, Any]]):
    try:
        import pandas as pd
    except ImportError as e:  # pandas is an optional dependency
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pd.DataFrame(rows)


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if v is None:
        return ""
    return html.escape(str(v))


# A notebook shows this many rows of a long table: the first ones and the last few.
_HTML_HEAD_ROWS, _HTML_TAIL_ROWS = 12, 3


def _html_table(rows: List[Dict[str, Any]], caption: str, units: Dict[str, str]) -> str:
    """An HTML table of ``rows`` with each column's unit in its heading (from ``units``, by
    column name; a name that carries its unit, such as ``stiffness_n_per_m``, needs none), cut
    to its first and last rows when long, with the count of rows left out."""
    if not rows:
        return f"<p>{html.escape(caption)}: empty</p>"
    keys = list(rows[0].keys())

    def heading(k: str) -> str:
        unit = units.get(k)
        if unit and unit != "1":
            return f"{html.escape(k)} ({html.escape(unit)})"
        return html.escape(k)

    def row(r: Dict[str, Any]) -> str:
        return "<tr>" + "".join(f"<td>{_cell(r.get(k))}</td>" for k in keys) + "</tr>"

    head = "".join(f"<th>{heading(k)}</th>" for k in keys)
    if len(rows) > _HTML_HEAD_ROWS + _HTML_TAIL_ROWS + 1:
        left = len(rows) - _HTML_HEAD_ROWS - _HTML_TAIL_ROWS
        body = (
            "".join(row(r) for r in rows[:_HTML_HEAD_ROWS])
            + f'<tr><td colspan="{len(keys)}">… {left} more rows (to_pandas() has all '
            f"{len(rows)})</td></tr>"
            + "".join(row(r) for r in rows[-_HTML_TAIL_ROWS:])
        )
    else:
        body = "".join(row(r) for r in rows)
    return (
        f"<table><caption>{html.escape(caption)}</caption><thead><tr>{head}</tr></thead>"
        f"<tbody>{body}</tbody></table>"
    )


class _Result:
    """Shared behaviour: ``to_dict``, ``to_pandas`` (of ``_rows``), ``_repr_html_``."""

    def to_dict(self) -> Dict[str, Any]:
        """Plain Python data: dicts, lists, numbers and strings."""
        return _plain(self)

    def _rows(self) -> List[Dict[str, Any]]:
        raise NotImplementedError

    def _caption(self) -> str:
        return type(self).__name__

    def to_pandas(self):
        """The result's main table as a pandas DataFrame (needs pandas)."""
        return _frame(self._rows())

    def _units(self) -> Dict[str, str]:
        """Each objective's unit by name (the library's: SI, as the numbers are)."""
        return {o.name: o.unit for o in getattr(self, "objectives", None) or []
                if isinstance(o, Objective)}

    def _repr_html_(self) -> str:
        return _html_table(self._rows(), self._caption(), self._units())


@dataclass(frozen=True)
class Cushion(_Result):
    """A cushion of a catalogue."""

    id: str
    name: str
    category: Optional[str]
    stiffness_n_per_m: float
    damping_n_s_per_m: float
    extra: Dict[str, str] = field(default_factory=dict)

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Cushion":
        return cls(d["id"], d["name"], d["category"], d["stiffness_n_per_m"],
                   d["damping_n_s_per_m"], dict(d["extra"]))

    def _rows(self):
        return [self.to_dict()]


@dataclass(frozen=True)
class Peak:
    """A response's peak: the maximum refined between the grid's samples."""

    frequency_hz: float
    magnitude: float


@dataclass(frozen=True)
class FrequencyResponse(_Result):
    """The frequency response of a model (``cushionopt frf``).

    ``response[i]`` is output i's complex transfer function (outputs, n): magnitude ×
    exp(j·phase); ``magnitude`` and ``phase_deg`` are the library's values as they came.
    """

    model: str
    cushion: str
    quantity: str
    method: str
    fallback_reason: Optional[str]
    notes: List[str]
    amplitude_m: float
    magnitude_unit: str
    outputs: List[str]
    relative_to: List[Optional[str]]
    frequency_hz: np.ndarray
    magnitude: np.ndarray
    phase_deg: np.ndarray
    amplitude: Optional[np.ndarray]
    peaks: List[Peak]
    grid_peaks: List[Peak]

    @property
    def response(self) -> np.ndarray:
        """The complex transfer functions, (outputs, n) complex128."""
        return self.magnitude * np.exp(1j * np.deg2rad(self.phase_deg))

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "FrequencyResponse":
        rs = d["responses"]
        n = len(d["frequency_hz"])
        amp = None
        if rs and rs[0]["amplitude"] is not None:
            amp = np.vstack([r["amplitude"] for r in rs])
        return cls(
            d["model"], d["cushion"], d["quantity"], d["method"], d["fallback_reason"],
            d["notes"], d["amplitude_m"], d["magnitude_unit"],
            [r["output"] for r in rs], [r["relative_to"] for r in rs], d["frequency_hz"],
            np.vstack([r["magnitude"] for r in rs]) if rs else np.empty((0, n)),
            np.vstack([r["phase_deg"] for r in rs]) if rs else np.empty((0, n)),
            amp,
            [Peak(**r["peak"]) for r in rs], [Peak(**r["grid_peak"]) for r in rs],
        )

    def _rows(self):
        rows = []
        for i, f in enumerate(self.frequency_hz):
            row = {"frequency_hz": float(f)}
            for j, o in enumerate(self.outputs):
                row[f"{o}_magnitude"] = float(self.magnitude[j, i])
                row[f"{o}_phase_deg"] = float(self.phase_deg[j, i])
            rows.append(row)
        return rows

    def _repr_html_(self) -> str:
        rows = [{"output": o, "peak_frequency_hz": p.frequency_hz, "peak_magnitude": p.magnitude}
                for o, p in zip(self.outputs, self.peaks)]
        return _html_table(rows, f"frequency response of {self.model} ({self.quantity}, "
                                 f"{len(self.frequency_hz)} frequencies)", {})


@dataclass(frozen=True)
class Violation:
    """A limit a cushion breaks: value and limit in SI (a column's limit in its own unit)."""

    name: str
    limit: float
    value: float
    excess: float


@dataclass(frozen=True)
class RankedCushion:
    """One cushion of a ranking."""

    rank: int
    pareto_rank: int
    cushion: Cushion
    objectives: Dict[str, float]
    compromise_score: Optional[float]
    feasible: bool
    violations: List[Violation]

    @property
    def id(self) -> str:
        return self.cushion.id

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "RankedCushion":
        return cls(d["rank"], d["pareto_rank"], Cushion._of(d["cushion"]), d["objectives"],
                   d["compromise_score"], d["feasible"],
                   [Violation(**v) for v in d["violations"]])


@dataclass(frozen=True)
class Spread:
    median: float
    p10: float
    p90: float


@dataclass(frozen=True)
class RobustCushion:
    """One cushion under uncertainty: how often it is best (with the standard error of that
    share), in the top three, and meets the limits; its objectives' spread."""

    id: str
    p_best: float
    p_best_standard_error: float
    p_top3: float
    p_feasible: float
    objectives: Dict[str, Spread]


@dataclass(frozen=True)
class RobustRanking:
    """A robust ranking: the samples, seed, uncertainty and verdict, and each cushion."""

    samples: int
    seed: int
    uncertainty: Dict[str, float]
    reliable_winner: Optional[str]
    verdict: str
    cushions: List[RobustCushion]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "RobustRanking":
        return cls(
            d["samples"], d["seed"], d["uncertainty"], d["reliable_winner"], d["verdict"],
            [RobustCushion(c["id"], c["p_best"], c["p_best_standard_error"], c["p_top3"],
                           c["p_feasible"], {k: Spread(**s) for k, s in c["objectives"].items()})
             for c in d["cushions"]],
        )


@dataclass(frozen=True)
class Objective:
    name: str
    unit: str


@dataclass(frozen=True)
class Ranking(_Result):
    """A catalogue ranked (``cushionopt rank``): ``rows`` in order, ``best`` the first;
    ``robust`` when an uncertainty was given."""

    model: str
    cushion: str
    objectives: List[Objective]
    setting: Dict[str, Any]
    weights: List[float]
    rows: List[RankedCushion]
    best_on: List[str]
    robust: Optional[RobustRanking]

    @property
    def best(self) -> RankedCushion:
        """The cushion ranked first (it meets every limit when any cushion does)."""
        return self.rows[0]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Ranking":
        return cls(
            d["model"], d["cushion"], [Objective(**o) for o in d["objectives"]], d["setting"],
            d["weights"], [RankedCushion._of(r) for r in d["ranking"]], d["best_on"],
            RobustRanking._of(d["robust"]) if d["robust"] else None,
        )

    def _rows(self):
        out = []
        robust = {c.id: c for c in self.robust.cushions} if self.robust else {}
        for r in self.rows:
            row = {"rank": r.rank, "pareto_rank": r.pareto_rank, "id": r.id,
                   "name": r.cushion.name}
            row.update(r.objectives)
            if r.compromise_score is not None:
                row["compromise_score"] = r.compromise_score
            row["feasible"] = r.feasible
            if r.id in robust:
                row["p_best"] = robust[r.id].p_best
                row["p_best_standard_error"] = robust[r.id].p_best_standard_error
            out.append(row)
        return out

    def _caption(self):
        s = self.setting
        return (f"ranking by {', '.join(o.name for o in self.objectives)} on {s['surface']} at "
                f"{s['speed_m_s']} m/s")


@dataclass(frozen=True)
class Design:
    """A cushion design: stiffness and damping, its objectives, the bounds it sits on."""

    stiffness_n_per_m: float
    damping_n_s_per_m: float
    objectives: Dict[str, float]
    on_bounds: List[str]


@dataclass(frozen=True)
class Placement:
    """A catalogue cushion placed against the optimum or front."""

    id: str
    objectives: Dict[str, float]
    gap: float
    design_distance: float
    dominated_by_front: bool
    feasible: bool
    violations: List[Violation]


@dataclass(frozen=True)
class Optimum(_Result):
    """The optimum (one objective) or the Pareto front (several) of ``cushionopt optimize``."""

    model: str
    objectives: List[Objective]
    minimised: List[str]
    setting: Dict[str, Any]
    optimum: Design
    front: List[Design]
    compromise: Optional[int]
    knee: Optional[int]
    evaluations: int
    catalog: List[Placement]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Optimum":
        def design(x):
            return Design(**x)

        return cls(
            d["model"], [Objective(**o) for o in d["objectives"]], d["minimised"], d["setting"],
            design(d["optimum"]), [design(x) for x in d["front"]], d["compromise"], d["knee"],
            d["evaluations"],
            [Placement(p["id"], p["objectives"], p["gap"], p["design_distance"],
                       p["dominated_by_front"], p["feasible"],
                       [Violation(**v) for v in p["violations"]]) for p in d["catalog"]],
        )

    def _rows(self):
        designs = self.front if self.front else [self.optimum]
        return [{"stiffness_n_per_m": x.stiffness_n_per_m,
                 "damping_n_s_per_m": x.damping_n_s_per_m, **x.objectives} for x in designs]

    def _caption(self):
        what = "front" if self.front else "optimum"
        return f"{what} of {', '.join(self.minimised)}"


@dataclass(frozen=True)
class Side:
    rows: List[RankedCushion]
    optimum: Design


@dataclass(frozen=True)
class WhatIf(_Result):
    """The baseline and the changed model side by side (``cushionopt whatif --set``)."""

    changes: List[str]
    objectives: List[Objective]
    setting: Dict[str, Any]
    baseline: Side
    whatif: Side

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "WhatIf":
        def side(s):
            o = s["optimum"]
            return Side([RankedCushion._of(r) for r in s["ranking"]],
                        Design(o["stiffness_n_per_m"], o["damping_n_s_per_m"], o["objectives"], []))

        return cls(d["changes"], [Objective(**o) for o in d["objectives"]], d["setting"],
                   side(d["baseline"]), side(d["whatif"]))

    def _rows(self):
        before = {r.id: r for r in self.baseline.rows}
        rows = []
        for w in self.whatif.rows:
            b = before[w.id]
            row = {"id": w.id, "rank_baseline": b.rank, "rank_whatif": w.rank}
            for k in w.objectives:
                row[f"{k}_baseline"] = b.objectives[k]
                row[f"{k}_whatif"] = w.objectives[k]
            rows.append(row)
        return rows

    def _caption(self):
        return f"what-if: {', '.join(self.changes)}"


@dataclass(frozen=True)
class SweepRow:
    value: float
    objectives: Dict[str, float]
    best_catalog_cushion: str


@dataclass(frozen=True)
class Sweep(_Result):
    """Objectives over one parameter (``cushionopt whatif --sweep``)."""

    parameter: str
    value_unit: str
    cushion: str
    objectives: List[Objective]
    rows: List[SweepRow]

    @property
    def values(self) -> np.ndarray:
        return np.array([r.value for r in self.rows])

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Sweep":
        return cls(d["parameter"], d["value_unit"], d["cushion"],
                   [Objective(**o) for o in d["objectives"]],
                   [SweepRow(**r) for r in d["rows"]])

    def _rows(self):
        return [{self.parameter: r.value, **r.objectives, "best_catalog_cushion":
                 r.best_catalog_cushion} for r in self.rows]

    def _caption(self):
        return f"sweep of {self.parameter}"


@dataclass(frozen=True)
class OutputSeries:
    output: str
    peak: float
    peak_time_s: float
    rms: float
    exposure: Optional["Exposure"]


@dataclass(frozen=True)
class GroundTrace:
    link: str
    position_m: float
    radius_m: float
    height_m: np.ndarray


@dataclass(frozen=True)
class TimeResponse(_Result):
    """A time response (``cushionopt simulate``): ``time_s`` (n,) and ``values`` (outputs, n)."""

    model: str
    cushion: str
    speed_m_s: float
    sample_rate_hz: float
    quantity: str
    unit: str
    profile_length_m: float
    profile: List[str]
    seed: int
    time_s: np.ndarray
    outputs: List[str]
    values: np.ndarray
    responses: List[OutputSeries]
    ground: List[GroundTrace]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "TimeResponse":
        rs = d["responses"]
        return cls(
            d["model"], d["cushion"], d["speed_m_s"], d["sample_rate_hz"], d["quantity"],
            d["unit"], d["profile_length_m"], d["profile"], d["seed"], d["time_s"],
            [r["output"] for r in rs],
            np.vstack([r["values"] for r in rs]) if rs else np.empty((0, len(d["time_s"]))),
            [OutputSeries(r["output"], r["peak"], r["peak_time_s"], r["rms"],
                          Exposure._of(r["exposure"]) if r["exposure"] else None) for r in rs],
            [GroundTrace(**g) for g in d["ground"]],
        )

    def _rows(self):
        return [{"output": r.output, "peak": r.peak, "peak_time_s": r.peak_time_s, "rms": r.rms}
                for r in self.responses]

    def _units(self):
        return {"peak": self.unit, "rms": self.unit}

    def _caption(self):
        return (f"{self.quantity} over {', '.join(self.profile)} at {self.speed_m_s} m/s "
                f"({len(self.time_s)} samples)")


@dataclass(frozen=True)
class Exposure(_Result):
    """An ISO 2631-1 evaluation of one record: ``metrics`` (a_w_m_s2, mtvv_m_s2, vdv_m_s175,
    peak_m_s2, crest_factor, ...), the band, the comfort words, warnings, and ``daily`` (A(8),
    VDV and their zones) when a daily duration was given."""

    weighting: str
    sample_rate_hz: float
    internal_rate_hz: float
    band: Dict[str, Any]
    mean_removed_m_s2: float
    metrics: Dict[str, Any]
    comfort: str
    warnings: List[Any]
    daily: Optional[Dict[str, Any]]
    raw: Dict[str, Any] = field(repr=False)

    @property
    def a_w_m_s2(self) -> float:
        return self.metrics["a_w_m_s2"]

    @property
    def vdv_m_s175(self) -> float:
        return self.metrics["vdv_m_s175"]

    @property
    def mtvv_m_s2(self) -> float:
        return self.metrics["mtvv_m_s2"]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Exposure":
        return cls(d["weighting"], d["sample_rate_hz"], d["internal_rate_hz"], d["band"],
                   d["mean_removed_m_s2"], d["metrics"], d["comfort"], d["warnings"],
                   d.get("daily"), d)

    def _rows(self):
        return [{k: v for k, v in self.metrics.items() if not isinstance(v, (dict, list))}]

    def _caption(self):
        return f"ISO 2631-1 ({self.weighting}): {self.comfort}"
