//! Which cushion of a catalogue suits this model best: every cushion evaluated and ranked,
//! optionally under limits ([`rank_constrained`]: feasible cushions first, each infeasible one
//! with the limits it breaks).

use super::{objective_infos, ObjectiveInfo, ObjectiveQuestion, Scenario, SettingSummary};
use crate::design::catalog::Catalog;
use crate::design::constraint::{check, ConstraintSpec, Limited};
use crate::design::rank::{best_on, evaluate_catalog, rank_values, RankedCushion};
use crate::error::{Error, Input, InputError, Location, Result};
use crate::model::Model;
use crate::objective::{objective_by_name, Evaluator};

/// A ranked catalogue.
pub struct RankStudy {
    /// The objectives, in the order of [`RankedCushion::objectives`].
    pub objectives: Vec<ObjectiveInfo>,
    /// What the numbers answer.
    pub setting: SettingSummary,
    /// Every cushion, best first.
    pub ranking: Vec<RankedCushion>,
    /// For each objective, the index into the catalogue of the cushion best on it (among the
    /// feasible ones when there are any).
    pub best_on: Vec<usize>,
    /// The limits applied, in the order of each cushion's violations
    /// ([`crate::design::constraint::Violation::constraint`]); empty without constraints.
    pub constraints: Vec<ConstraintSpec>,
    /// The compromise weights, one per objective.
    pub weights: Vec<f64>,
    /// The evaluator the ranking was computed with, for further evaluations (figures).
    pub evaluator: Evaluator,
}

/// The work of evaluating `cushions` cushions `repeats` times with `evaluator` on `model`
/// ([`crate::work`]): each evaluation the spectral objectives' share and, with a route, its
/// samples.
pub fn catalog_work(
    evaluator: &Evaluator,
    model: &Model,
    cushions: usize,
    repeats: usize,
) -> crate::work::Work {
    let route_samples = evaluator
        .route
        .as_ref()
        .map(|r| r.duration_s() * r.sample_rate_hz);
    crate::work::Work {
        what: if repeats > 1 {
            format!("{cushions} cushions × {repeats} samples")
        } else {
            format!("{cushions} cushions")
        },
        evaluations: cushions as f64 * repeats as f64,
        seconds_each: crate::work::evaluation_seconds(model.masses().len(), route_samples),
    }
}

/// What a ranking of the catalogue is called where it refuses a change of the cushion's own
/// values ([`Scenario::refuse_cushion_changes`]).
pub(crate) const RANKING: &str = "ranking a catalogue";

/// Ranks every cushion of the scenario's catalogue on its model (whose own cushion is only the
/// reference of the rank-one sweep) by the question's objectives, with equal compromise
/// weights. Refuses a what-if change of the cushion's own stiffness or damping
/// ([`Scenario::refuse_cushion_changes`]): each cushion brings its own.
pub fn rank(scenario: &Scenario, question: &ObjectiveQuestion) -> Result<RankStudy> {
    rank_weighted(scenario, question, &[])
}

/// [`rank`] with compromise weights, one per objective (empty for 1 each).
pub fn rank_weighted(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    weights: &[f64],
) -> Result<RankStudy> {
    rank_constrained(scenario, question, weights, &[])
}

/// [`rank_weighted`] under limits: each constraint on an objective (any, ranked or not) or on
/// a numeric extra column of the catalogue. The feasible cushions are ranked among themselves
/// (Pareto ranks and compromise shortfalls over them only); the infeasible ones follow, each
/// with the limits it breaks ([`RankedCushion::feasibility`]). Errors when a constraint names
/// neither an objective nor a column, or a cushion has no number in a limited column.
pub fn rank_constrained(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    weights: &[f64],
    constraints: &[ConstraintSpec],
) -> Result<RankStudy> {
    scenario.refuse_cushion_changes(RANKING)?;
    rank_model(
        &scenario.model,
        &scenario.catalog,
        question,
        weights,
        constraints,
    )
}

/// [`rank_constrained`] of `catalog` on a model of the library's own making (a what-if's
/// baseline, a swept value, a sample of a robust ranking), without the refusal: the caller
/// has refused what its study must, or takes the change (a sweep of the cushion's value).
pub(crate) fn rank_model(
    model: &Model,
    catalog: &Catalog,
    question: &ObjectiveQuestion,
    weights: &[f64],
    constraints: &[ConstraintSpec],
) -> Result<RankStudy> {
    let evaluator = question.evaluator(model)?;
    crate::work::check_work(
        &catalog_work(&evaluator, model, catalog.cushions.len(), 1),
        Input::Catalog,
        "rank a smaller catalogue (split it), or evaluate a shorter route",
    )?;
    let values = evaluate_catalog(&evaluator, catalog)?;
    let names = evaluator.names();
    // Objectives limited but not ranked are evaluated apart.
    let mut extra_objectives: Vec<Box<dyn crate::objective::Objective>> = Vec::new();
    for c in constraints
        .iter()
        .filter(|c| c.target == Limited::Objective)
    {
        if !names.contains(&c.name.as_str()) && !extra_objectives.iter().any(|o| o.name() == c.name)
        {
            extra_objectives
                .push(objective_by_name(&c.name, model).map_err(|e| at_constraint(e, c))?);
        }
    }
    let extra_names: Vec<String> = extra_objectives
        .iter()
        .map(|o| o.name().to_string())
        .collect();
    let extra_values = if extra_objectives.is_empty() {
        Vec::new()
    } else {
        let e = Evaluator::with_route(
            model,
            question.setting()?,
            extra_objectives,
            question.route.as_ref(),
        )?;
        evaluate_catalog(&e, catalog)?
    };
    // Column values, per constraint, per cushion (NaN for objective constraints).
    let column_values: Vec<Vec<f64>> = constraints
        .iter()
        .map(|c| match c.target {
            Limited::Column => catalog.cushions.iter().map(|x| c.column_value(x)).collect(),
            Limited::Objective => Ok(Vec::new()),
        })
        .collect::<Result<_>>()?;
    let feasibility: Vec<_> = (0..catalog.cushions.len())
        .map(|i| {
            check(constraints, |j| {
                let c = &constraints[j];
                match c.target {
                    Limited::Column => column_values[j][i],
                    Limited::Objective => match names.iter().position(|n| *n == c.name) {
                        Some(k) => values[i][k],
                        None => {
                            let k = extra_names
                                .iter()
                                .position(|n| *n == c.name)
                                .expect("every limited objective was evaluated above");
                            extra_values[i][k]
                        }
                    },
                }
            })
        })
        .collect();
    let ranking = rank_values(catalog, values, weights, &feasibility)?;
    Ok(RankStudy {
        objectives: objective_infos(&evaluator),
        setting: SettingSummary::of(&evaluator),
        best_on: best_on(&ranking),
        weights: if weights.is_empty() {
            vec![1.0; evaluator.objectives.len()]
        } else {
            weights.to_vec()
        },
        constraints: constraints.to_vec(),
        ranking,
        evaluator,
    })
}

/// An objective-lookup error located at the constraint that named it.
fn at_constraint(e: Error, c: &ConstraintSpec) -> Error {
    match e {
        Error::Input(i) => Error::Input(InputError {
            location: Some(Location::given(
                crate::error::Input::Constraint,
                c.describe(),
            )),
            ..i
        }),
        other => other,
    }
}

impl RankStudy {
    /// The cushions that meet every limit (all of them without constraints), best first.
    pub fn feasible(&self) -> impl Iterator<Item = &RankedCushion> {
        self.ranking.iter().filter(|r| r.feasibility.feasible())
    }

    /// The cushions excluded by the limits, in ranking order (closest to feasible first).
    pub fn excluded(&self) -> impl Iterator<Item = &RankedCushion> {
        self.ranking.iter().filter(|r| !r.feasibility.feasible())
    }
}
