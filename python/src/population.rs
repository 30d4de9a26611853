//! One task of a population study: for each person of a batch (body mass, chair values, route
//! choice, seed, all drawn by the Python side), the catalogue ranked on that person's model by
//! the library's study layer, and, with an uncertainty, the robust ranking seeded per person.
//!
//! What a task returns is per person and exact: the index of the cushion ranked first, and with
//! an uncertainty each cushion's number of robust wins (an integer, `p_best` × samples). The
//! Python side sums integers, so the aggregate is the same however the people are split.

use crate::{Answer, CatalogSpec, ModelSpec, QuestionSpec, RouteSpec};
use cushionopt::error::{Error, InputError, Result};
use cushionopt::study::robust::{robust_rank, RobustSpec, Uncertainty};
use cushionopt::study::{rank::rank_constrained, ObjectiveQuestion, Scenario};
use serde::Deserialize;
use serde_json::{json, Value};

/// One way people travel: the surface and speed of the spectral objectives, and a route for
/// the route objectives.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Travel {
    surface: String,
    speed_m_s: f64,
    route: Option<RouteSpec>,
}

/// The people of one task, column by column.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct People {
    body_mass_kg: Vec<f64>,
    /// One row per person, one value per chair target.
    chair: Vec<Vec<f64>>,
    /// Index into the travels.
    travel: Vec<usize>,
    /// The seed of each person's robust ranking.
    seed: Vec<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskArgs {
    chair_targets: Vec<String>,
    travels: Vec<Travel>,
    people: People,
    uncertainty: Option<String>,
    samples: usize,
    /// Threads of the task's own pool (1: the distributed engine supplies the parallelism).
    threads: usize,
}

pub(crate) fn run(
    model: &ModelSpec,
    catalog: &CatalogSpec,
    question: &QuestionSpec,
    args: &Value,
) -> Result<Answer> {
    let a: TaskArgs = serde_json::from_value(args.clone())
        .map_err(|e| Error::from(InputError::new(format!("a malformed population task: {e}"))))?;
    let n = a.people.body_mass_kg.len();
    if a.people.chair.len() != n || a.people.travel.len() != n || a.people.seed.len() != n {
        return Err(InputError::new("the population's columns differ in length").into());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.max(1))
        .build()
        .map_err(|e| Error::from(InputError::new(format!("no thread pool: {e}"))))?;
    pool.install(|| task(model, catalog, question, &a))
}

fn task(
    model: &ModelSpec,
    catalog_spec: &CatalogSpec,
    question: &QuestionSpec,
    a: &TaskArgs,
) -> Result<Answer> {
    let catalog = catalog_spec.load()?;
    let questions: Vec<ObjectiveQuestion> = a
        .travels
        .iter()
        .map(|t| {
            QuestionSpec {
                surface: t.surface.clone(),
                speed_m_s: t.speed_m_s,
                route: t.route.clone(),
                ..question.clone()
            }
            .question()
        })
        .collect::<Result<_>>()?;
    let weights = question.weights(&question.objectives)?;
    let uncertainty = a
        .uncertainty
        .as_deref()
        .map(Uncertainty::parse)
        .transpose()?;
    let cushions = catalog.cushions.len();
    let mut winners = Vec::with_capacity(a.people.body_mass_kg.len());
    let mut wins = Vec::new();
    for i in 0..a.people.body_mass_kg.len() {
        let spec = ModelSpec {
            body_mass_kg: Some(a.people.body_mass_kg[i]),
            ..model.clone()
        };
        let mut changes = spec.changes.clone();
        for (target, value) in a.chair_targets.iter().zip(&a.people.chair[i]) {
            // Shortest round-trip formatting: the value drawn is the value applied.
            changes.push(format!("{target}={value:?}"));
        }
        let scenario = Scenario::new(spec.base()?, catalog.clone(), None, &changes)?;
        let q = questions.get(a.people.travel[i]).ok_or_else(|| {
            Error::from(InputError::new(format!(
                "person {i} travels by choice {}, of {}",
                a.people.travel[i],
                questions.len()
            )))
        })?;
        let constraints =
            crate::constraints_of(&question.constraints, &scenario.model, &scenario.catalog)?;
        let study = rank_constrained(&scenario, q, &weights, &constraints)?;
        // The first ranked cushion, when it meets every limit; -1 when none does.
        let first = study
            .ranking
            .first()
            .filter(|r| r.feasibility.violations.is_empty())
            .map_or(-1.0, |r| r.cushion as f64);
        winners.push(first);
        if let Some(u) = uncertainty {
            let spec = RobustSpec {
                uncertainty: u,
                samples: a.samples,
                seed: a.people.seed[i],
            };
            let r = robust_rank(&scenario, q, &weights, &constraints, &spec)?;
            for c in &r.cushions {
                // p_best is a count over the samples: the count comes back exactly.
                wins.push((c.p_best * a.samples as f64).round());
            }
        }
    }
    let mut answer = Answer::json(Value::Null);
    let w = answer.array(winners);
    let r = answer.array(wins);
    answer.doc = json!({"cushions": cushions, "winner": w, "robust_wins": r,
                        "ids": catalog.cushions.iter().map(|c| c.id.clone()).collect::<Vec<_>>()});
    Ok(answer)
}
