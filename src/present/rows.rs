//! The JSON forms of results that several documents share, built once: a ranked cushion, a
//! limit and a broken one, the setting, a designed cushion and a front, and a ranking under
//! uncertainty. The `rank`, `optimize`, `whatif` and `report` documents write them alike.

use super::envelope::{cushion_units, extra_json, objective_units, units};
use crate::design::catalog::Catalog;
use crate::design::constraint::{ConstraintSpec, Feasibility, Limited};
use crate::design::optimize::{Design, Termination};
use crate::design::rank::RankedCushion;
use crate::study::optimize::OptimizeStudy;
use crate::study::robust::RobustStudy;
use crate::study::{ObjectiveInfo, SettingSummary};
use serde_json::{json, Map, Value};

/// The units of a ranking's rows: the cushions', the objectives', the compromise, the limits and
/// the setting's (the `rank` and `report` documents).
pub fn ranking_units(objectives: &[ObjectiveInfo]) -> Vec<(String, String)> {
    let mut list = cushion_units();
    list.extend(objective_units(objectives));
    list.extend(units(&[
        ("compromise_score", "1"),
        ("violations.limit", "SI, or the column's unit"),
        ("violations.value", "SI, or the column's unit"),
        ("violations.excess", "SI, or the column's unit"),
        ("constraints.limit", "SI, or the column's unit"),
        ("setting.fmin_hz", "Hz"),
        ("setting.fmax_hz", "Hz"),
        ("setting.speed_m_s", "m/s"),
    ]));
    list
}

/// The violations as JSON, values in SI (the limit's unit for a column).
pub fn violations_json(f: &Feasibility) -> Value {
    Value::Array(
        f.violations
            .iter()
            .map(|v| json!({"name": v.name, "limit": v.limit, "value": v.value, "excess": v.excess()}))
            .collect(),
    )
}

/// The constraints as JSON: name, limit (SI, or the column's unit), the unit and text given.
pub fn constraints_json(constraints: &[ConstraintSpec]) -> Value {
    Value::Array(
        constraints
            .iter()
            .map(|c| {
                json!({"name": c.name, "limit": c.limit, "given": c.describe(), "unit": c.given.unit,
                       "on": match c.target { Limited::Objective => "objective", Limited::Column => "column" }})
            })
            .collect(),
    )
}

/// The setting as a JSON object, so that a result says what it answers.
pub fn setting_json(s: &SettingSummary) -> Value {
    let mut v = json!({"fmin_hz": s.fmin_hz, "fmax_hz": s.fmax_hz, "surface": s.surface,
           "speed_m_s": s.speed_m_s});
    if let Some(r) = &s.route {
        let segments: Vec<Value> = r
            .segments
            .iter()
            .map(|(p, v)| json!({"profile": p, "speed_m_s": v}))
            .collect();
        v["route"] = json!({"source": r.source, "name": r.name, "trips_per_day": r.trips_per_day,
            "length_m": r.length_m, "duration_s": r.duration_s, "sample_rate_hz": r.sample_rate_hz,
            "seed": r.seed, "segments": segments});
    }
    v
}

/// One ranked cushion as JSON: rank, id, name, category, k2 and c2, Pareto rank, objectives by
/// name (`names`, the evaluator's order), the catalogue's extra columns (`numeric`:
/// [`super::envelope::numeric_extra_fields`]), the compromise score, the limits broken and,
/// with a ranking under uncertainty, its numbers for the cushion.
pub fn ranked_json(
    r: &RankedCushion,
    catalog: &Catalog,
    names: &[&str],
    numeric: &[String],
    robust: Option<&RobustStudy>,
) -> Value {
    let c = &catalog.cushions[r.cushion];
    let objectives: Map<String, Value> = names
        .iter()
        .zip(&r.objectives)
        .map(|(n, v)| (n.to_string(), Value::from(*v)))
        .collect();
    let extra = extra_json(c, numeric);
    let mut row = json!({"rank": r.rank, "id": c.id, "name": c.name, "category": c.category,
           "stiffness_n_per_m": c.stiffness_n_per_m,
           "damping_n_s_per_m": c.damping_n_s_per_m,
           "pareto_rank": r.pareto_rank, "objectives": objectives, "extra": extra});
    if let Some(s) = r.compromise_score {
        row["compromise_score"] = Value::from(s);
    }
    row["feasible"] = Value::from(r.feasibility.feasible());
    row["violations"] = violations_json(&r.feasibility);
    if let Some(robust) = robust {
        row["robust"] = robust_json(robust, names, r.cushion);
    }
    row
}

/// A robust ranking's numbers for one cushion (a catalogue index) as JSON.
pub fn robust_json(robust: &RobustStudy, names: &[&str], cushion: usize) -> Value {
    let r = &robust.cushions[cushion];
    let objectives: Map<String, Value> = names
        .iter()
        .zip(&r.objectives)
        .map(|(n, s)| {
            (
                n.to_string(),
                json!({"median": s.median, "p10": s.p10, "p90": s.p90}),
            )
        })
        .collect();
    json!({"p_best": r.p_best, "p_best_standard_error": robust.standard_error(r.p_best),
           "p_top3": r.p_top3, "p_feasible": r.p_feasible, "objectives": objectives})
}

/// The robust ranking's inputs and verdict as JSON.
pub fn robust_summary_json(robust: &RobustStudy, catalog: &Catalog) -> Value {
    let ids: Vec<&str> = catalog.cushions.iter().map(|c| c.id.as_str()).collect();
    let u = &robust.spec.uncertainty;
    json!({"samples": robust.spec.samples, "seed": robust.spec.seed,
           "uncertainty": {"occupant": u.occupant, "cushion": u.cushion, "chair": u.chair},
           "reliable_winner": robust.reliable_winner().map(|i| ids[i]),
           "verdict": robust.verdict(&ids)})
}

/// A designed cushion as JSON: k2, c2, its objectives by name (`names`, the evaluator's
/// order) and the search bounds it sits on.
pub fn design_json(result: &OptimizeStudy, names: &[&str], d: &Design) -> Value {
    let objectives: Map<String, Value> = names
        .iter()
        .zip(&d.values)
        .map(|(n, v)| (n.to_string(), Value::from(*v)))
        .collect();
    let on: Vec<&str> = result.on_bounds(d).iter().map(|b| b.name()).collect();
    json!({"stiffness_n_per_m": d.stiffness_n_per_m, "damping_n_s_per_m": d.damping_n_s_per_m,
           "objectives": objectives, "on_bounds": on})
}

/// The name of a termination in JSON.
pub fn termination_name(t: Termination) -> &'static str {
    match t {
        Termination::Converged => "converged",
        Termination::IterationLimit => "iteration_limit",
        Termination::SubproblemFailed => "subproblem_failed",
        Termination::FrontTolerance => "front_tolerance_met",
        Termination::FrontBudget => "front_budget_spent",
    }
}

/// A front's compromise design and knee, each with its point on the front, and how the front
/// was refined, added to the JSON document `doc`.
pub fn front_json(doc: &mut Map<String, Value>, result: &OptimizeStudy, all_names: &[&str]) {
    let minimised = &all_names[..result.minimised];
    let front = &result.outcome.front;
    let weights: Map<String, Value> = minimised
        .iter()
        .zip(&result.weights)
        .map(|(n, w)| (n.to_string(), Value::from(*w)))
        .collect();
    let compromise = result.compromise.as_ref().map(|c| {
        let mut v = design_json(result, all_names, &front[c.index]);
        v["point"] = json!(c.index + 1);
        v["score"] = json!(c.score);
        v["shortfall_sum"] = json!(c.sum);
        v["weights"] = Value::Object(weights.clone());
        v
    });
    let knee = result.knee.as_ref().map(|k| {
        let mut v = design_json(result, all_names, &front[k.index]);
        v["point"] = json!(k.index + 1);
        v["distance"] = json!(k.distance);
        v
    });
    doc.insert("compromise".into(), json!(compromise));
    doc.insert("knee".into(), json!(knee));
    doc.insert(
        "front_refinement".into(),
        json!({"tolerance": result.front_tolerance, "largest_gap": result.outcome.largest_gap,
               "termination": termination_name(result.outcome.termination),
               "points": front.len(),
               "points_on_bounds": result.front_points_on_bounds()}),
    );
}
