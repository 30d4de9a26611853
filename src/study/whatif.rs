//! What changes with the chair or the occupant: the same question on the baseline and on a
//! changed model, side by side, or objectives over one parameter swept through a range.

use super::optimize::{optimize_model, FrontSpec, OptimizeStudy, SearchSpec};
use super::progress::Silent;
use super::rank::{rank_model, RankStudy};
use super::{ObjectiveQuestion, Scenario};
use crate::error::{Error, Input, InputError, Location, Result};
use crate::model::{Change, Parameter};

/// The most values one sweep may take.
pub const MAX_SWEEP_VALUES: usize = 10_000;

/// One side of a what-if: the ranking and the optimum of the first objective.
pub struct Side {
    /// The catalogue ranked by every objective.
    pub ranking: RankStudy,
    /// The optimum of the first objective within the bounds.
    pub optimum: OptimizeStudy,
}

/// The baseline (the scenario without its changes) beside the changed model.
pub struct WhatifStudy {
    /// Without the changes.
    pub baseline: Side,
    /// With them.
    pub whatif: Side,
}

fn side(
    model: &crate::model::Model,
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
) -> Result<Side> {
    let ranking = rank_model(model, &scenario.catalog, question, &[], &[])?;
    // The optimum shift is asked of the first objective alone.
    let first = question.with_names(&question.names[..1]);
    let optimum = optimize_model(model, &first, search, &FrontSpec::default(), &Silent)?;
    Ok(Side { ranking, optimum })
}

/// Ranks the catalogue and optimises on the baseline and on the changed model.
pub fn compare(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
) -> Result<WhatifStudy> {
    if scenario.changes.is_empty() {
        return Err(InputError::new("a what-if needs a change")
            .at(Location::of(Input::Set))
            .hint("give one or more changes TARGET=VALUE (for example rear-tires.stiffness=3000), or a sweep")
            .into());
    }
    scenario.refuse_cushion_changes("comparing the ranking and the optimum with and without it")?;
    Ok(WhatifStudy {
        baseline: side(&scenario.baseline()?, scenario, question, search)?,
        whatif: side(&scenario.model, scenario, question, search)?,
    })
}

/// A parameter and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The parameter swept.
    pub parameter: Parameter,
    /// Its values, SI, evenly spaced with both ends included.
    pub values: Vec<f64>,
}

/// The error for a malformed sweep `spec`, located at [`Input::Sweep`], with `hint` showing
/// the form.
fn sweep_error(spec: &str, hint: &str, message: &str) -> Error {
    InputError::new(format!("{message} in `{spec}`"))
        .at(Location::given(Input::Sweep, spec))
        .hint(hint)
        .into()
}

/// `TARGET=MIN..MAX:N` split into the target, the MIN and MAX texts and N (from 2 to
/// [`MAX_SWEEP_VALUES`]); shared by [`SweepSpec::parse`] and [`BodyMassSweep::parse`].
fn split_sweep<'a>(spec: &'a str, hint: &str) -> Result<(&'a str, &'a str, &'a str, usize)> {
    let bad = |m: &str| sweep_error(spec, hint, m);
    let (target, range) = spec.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let (range, n) = range.rsplit_once(':').ok_or_else(|| bad("no `:N`"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad("N is not a whole number"))?;
    if !(2..=MAX_SWEEP_VALUES).contains(&n) {
        return Err(bad(&format!("N must be from 2 to {MAX_SWEEP_VALUES}")));
    }
    let (lo, hi) = range.split_once("..").ok_or_else(|| bad("no `MIN..MAX`"))?;
    Ok((target, lo, hi, n))
}

/// `n` values from `lo` to `hi`, evenly spaced, both ends included.
fn evenly(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

impl SweepSpec {
    const HINT: &'static str =
        "write TARGET=MIN..MAX:N, for example rear-tires.stiffness=3000..12000:10";

    /// Parses `TARGET=MIN..MAX:N` against a model (N values, evenly spaced, ends included;
    /// MIN and MAX plain SI numbers or with a unit). Errors are located at [`Input::Sweep`].
    pub fn parse(spec: &str, model: &crate::model::Model) -> Result<SweepSpec> {
        let bad = |m: &str| sweep_error(spec, Self::HINT, m);
        let (target, lo, hi, n) = split_sweep(spec, Self::HINT)?;
        let parameter = Parameter::parse(target, model, Input::Sweep)?;
        let value = |t: &str, which: &str| {
            parameter
                .parse_value(t)
                .map_err(|e| bad(&format!("{which}: {}", e.message)))
        };
        for (t, which) in [(lo, "MIN"), (hi, "MAX")] {
            if t.trim().parse::<f64>().is_ok_and(f64::is_infinite) {
                return Err(bad(&format!(
                    "{which} `{}` overflows: it is beyond the largest number (about 1.8e308)",
                    t.trim()
                )));
            }
        }
        let (lo, hi) = (value(lo, "MIN")?, value(hi, "MAX")?);
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(bad("MIN and MAX must be finite"));
        }
        crate::model::ranges::check_sweep_range(&parameter, lo, hi).map_err(|e| bad(&e.message))?;
        if hi <= lo {
            return Err(bad("the range is empty or reversed"));
        }
        Ok(SweepSpec {
            parameter,
            values: evenly(lo, hi, n),
        })
    }

    /// Whether the swept parameter is the stiffness or the damping of the model's cushion
    /// link (then [`sweep`] takes the rank-one cushion sweep of one model).
    pub fn sweeps_cushion(&self, model: &crate::model::Model) -> bool {
        match &self.parameter {
            Parameter::Stiffness(id) | Parameter::Damping(id) => model
                .link_index(id)
                .is_some_and(|i| model.links()[i].id == model.cushion().id),
            _ => false,
        }
    }
}

/// One step of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The parameter's value, SI.
    pub value: f64,
    /// The scenario's cushion's objectives at that value.
    pub objectives: Vec<f64>,
    /// Index into the catalogue of the cushion ranked first at that value.
    pub best: usize,
}

/// Objectives of the scenario's cushion, and the catalogue's best, over a swept parameter.
pub struct SweepStudy {
    /// The objectives, in the order of [`SweepRow::objectives`].
    pub objectives: Vec<super::ObjectiveInfo>,
    /// One row per value.
    pub rows: Vec<SweepRow>,
}

/// Sweeps a parameter of the scenario's model (changes applied), evaluating the scenario's
/// cushion (the model's cushion link, with the swept value when the parameter is the cushion's)
/// and ranking the catalogue at every value.
///
/// Each value costs one ranking: one eigen-decomposition of the changed model for a large model
/// (the modal columns of [`crate::response::cushion_sweep`]), then a rank-one update per
/// cushion. A sweep of the cushion's own stiffness or damping changes nothing the ranking
/// depends on, so it ranks once and evaluates the swept cushion by the rank-one update alone.
pub fn sweep(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    spec: &SweepSpec,
) -> Result<SweepStudy> {
    if spec.sweeps_cushion(&scenario.model) {
        return sweep_cushion(scenario, question, spec);
    }
    crate::model::ranges::check_sweep_work(
        spec.values.len(),
        scenario.catalog.cushions.len(),
        scenario.model.masses().len(),
    )
    .map_err(|e| e.at(Location::given(Input::Sweep, spec.parameter.to_string())))?;
    // With route objectives each evaluation simulates the route: counted by the work model.
    if let Some(route) = &question.route {
        crate::objective::route::check_route(&scenario.model, route, question.band_hz.1)?;
        let (samples, ..) =
            crate::objective::route::route_samples(&scenario.model, route, question.band_hz.1);
        let cushions = scenario.catalog.cushions.len() + 1;
        crate::work::check_work(
            &crate::work::Work {
                what: format!(
                    "{} values × {cushions} cushions on the route",
                    spec.values.len()
                ),
                evaluations: spec.values.len() as f64 * cushions as f64,
                seconds_each: crate::work::evaluation_seconds(
                    scenario.model.masses().len(),
                    Some(samples),
                ),
            },
            Input::Sweep,
            "ask for fewer values, sweep with a smaller catalogue, or evaluate a shorter route",
        )?;
    }
    sweep_models(scenario, question, spec)
}

/// [`sweep`] by one changed model and one ranking per value (any parameter).
fn sweep_models(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    spec: &SweepSpec,
) -> Result<SweepStudy> {
    let mut rows = Vec::with_capacity(spec.values.len());
    let mut objectives = Vec::new();
    for &value in &spec.values {
        let model = scenario
            .model
            .with_changes(&[Change::new(spec.parameter.clone(), value)])
            .map_err(|e| at_value(e, &spec.parameter, value))?;
        let ranked = rank_model(&model, &scenario.catalog, question, &[], &[])?;
        let link = model.cushion();
        let values = ranked
            .evaluator
            .evaluate(link.stiffness_n_per_m, link.damping_n_s_per_m)?;
        if objectives.is_empty() {
            objectives = ranked.objectives.clone();
        }
        rows.push(SweepRow {
            value,
            objectives: values,
            best: ranked.ranking[0].cushion,
        });
    }
    Ok(SweepStudy { objectives, rows })
}

/// An error of the model at one swept value, located at that value.
fn at_value(e: Error, parameter: &Parameter, value: f64) -> Error {
    match e {
        Error::Input(i) => Error::Input(InputError {
            location: Some(Location::given(
                Input::Sweep,
                format!("{parameter}={value}"),
            )),
            ..i
        }),
        other => other,
    }
}

/// [`sweep`] of the cushion's stiffness or damping: one ranking (the catalogue's cushions
/// replace the model's, so its ranking is the same at every value) and one rank-one
/// evaluation per value.
fn sweep_cushion(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    spec: &SweepSpec,
) -> Result<SweepStudy> {
    // One evaluation per value (a peak's refinement included); the estimate's eigen-
    // decomposition per value makes it an over-estimate for a large model, never an under-.
    crate::model::ranges::check_sweep_work(spec.values.len(), 0, scenario.model.masses().len())
        .map_err(|e| e.at(Location::given(Input::Sweep, spec.parameter.to_string())))?;
    let ranked = rank_model(&scenario.model, &scenario.catalog, question, &[], &[])?;
    let link = scenario.model.cushion();
    let best = ranked.ranking[0].cushion;
    let rows = spec
        .values
        .iter()
        .map(|&value| {
            let (k, c) = match spec.parameter {
                Parameter::Stiffness(_) => (value, link.damping_n_s_per_m),
                _ => (link.stiffness_n_per_m, value),
            };
            // The same checks as the general sweep's changed model.
            scenario
                .model
                .with_changes(&[Change::new(spec.parameter.clone(), value)])
                .map_err(|e| at_value(e, &spec.parameter, value))?;
            Ok(SweepRow {
                value,
                objectives: ranked.evaluator.evaluate(k, c)?,
                best,
            })
        })
        .collect::<Result<_>>()?;
    Ok(SweepStudy {
        objectives: ranked.objectives,
        rows,
    })
}

/// A sweep of the occupant's body mass: `body-mass=MIN..MAX:N`, the masses with their unit.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMassSweep {
    /// The body masses, kg, evenly spaced with both ends included.
    pub masses_kg: Vec<f64>,
    /// How the body's links follow the mass.
    pub scaling: crate::model::BodyScaling,
}

impl BodyMassSweep {
    /// The target that names a body-mass sweep.
    pub const TARGET: &'static str = "body-mass";

    /// Whether `spec` sweeps the body mass (its target is [`BodyMassSweep::TARGET`]).
    pub fn is_body_mass(spec: &str) -> bool {
        spec.split_once('=')
            .is_some_and(|(t, _)| t.trim() == Self::TARGET)
    }

    /// Parses `body-mass=MIN..MAX:N` (MIN and MAX with a unit, `50kg..120kg`; N from 2 to
    /// [`MAX_SWEEP_VALUES`]); errors are located at [`Input::Sweep`].
    pub fn parse(spec: &str, scaling: crate::model::BodyScaling) -> Result<BodyMassSweep> {
        const HINT: &str =
            "write body-mass=MIN..MAX:N with units, for example body-mass=50kg..120kg:8";
        let bad = |m: &str| sweep_error(spec, HINT, m);
        let (_, lo, hi, n) = split_sweep(spec, HINT)?;
        let mass = |t: &str, which: &str| {
            crate::model::occupant::parse_body_mass(t)
                .map_err(|e| bad(&format!("{which}: {}", e.message)))
        };
        let (lo, hi) = (mass(lo, "MIN")?, mass(hi, "MAX")?);
        let max = crate::model::occupant::MAX_BODY_MASS_KG;
        if !(lo > 0.0 && hi <= max) {
            return Err(bad(&format!("the body masses must lie in (0, {max}] kg")));
        }
        if hi <= lo {
            return Err(bad("the range is empty or reversed"));
        }
        Ok(BodyMassSweep {
            masses_kg: evenly(lo, hi, n),
            scaling,
        })
    }
}

/// The catalogue ranked at one body mass.
pub struct BodyMassRow {
    /// The body mass, kg.
    pub body_mass_kg: f64,
    /// Every cushion, best (the compromise pick) first.
    pub ranking: Vec<crate::design::rank::RankedCushion>,
}

/// Each cushion's objectives and the compromise pick over the occupant's body mass.
pub struct BodyMassStudy {
    /// The objectives, in the order of each cushion's values.
    pub objectives: Vec<super::ObjectiveInfo>,
    /// One row per body mass.
    pub rows: Vec<BodyMassRow>,
}

/// Ranks the catalogue at every body mass of `spec`: the scenario's described model scaled to
/// the mass ([`crate::model::Model::with_body_mass`]), then its cushion and changes, with the
/// compromise `weights` of [`super::rank::rank_weighted`].
pub fn sweep_body_mass(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    weights: &[f64],
    spec: &BodyMassSweep,
) -> Result<BodyMassStudy> {
    crate::model::ranges::check_sweep_work(
        spec.masses_kg.len(),
        scenario.catalog.cushions.len(),
        scenario.base.masses().len(),
    )
    .map_err(|e| e.at(Location::given(Input::Sweep, BodyMassSweep::TARGET)))?;
    let mut rows = Vec::with_capacity(spec.masses_kg.len());
    let mut objectives = Vec::new();
    for &kg in &spec.masses_kg {
        let model = scenario
            .base
            .with_body_mass(kg, spec.scaling)?
            .with_cushion(
                scenario.cushion.stiffness_n_per_m,
                scenario.cushion.damping_n_s_per_m,
            )?
            .with_changes(&scenario.changes)?;
        let ranked = rank_model(&model, &scenario.catalog, question, weights, &[])?;
        if objectives.is_empty() {
            objectives = ranked.objectives.clone();
        }
        rows.push(BodyMassRow {
            body_mass_kg: kg,
            ranking: ranked.ranking,
        });
    }
    Ok(BodyMassStudy { objectives, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::catalog::Catalog;
    use crate::model::Model;

    fn question() -> ObjectiveQuestion {
        ObjectiveQuestion {
            names: vec![
                "head-peak".into(),
                "head-weighted".into(),
                "cushion-travel".into(),
            ],
            band_hz: (0.5, 20.0),
            surface: crate::load::road::Surface::Iso8608(crate::load::road::RoadClass::C),
            speed_m_s: 1.0,
            route: None,
        }
    }

    #[test]
    fn a_cushion_sweep_by_one_ranking_equals_one_changed_model_per_value() {
        // The rank-one path against the general one (a model and a ranking per value) on the
        // seed model, for both of the cushion's parameters and the cushion link's own id.
        let scenario = Scenario::new(
            Model::built_in("weerapong2021").unwrap(),
            Catalog::built_in(),
            None,
            &[],
        )
        .unwrap();
        let link = scenario.model.cushion().id.clone();
        for text in [
            "cushion.stiffness=5000..80000:7".to_string(),
            "cushion.damping=50..2000:5".to_string(),
            format!("{link}.stiffness=20000..30000:3"),
        ] {
            let spec = SweepSpec::parse(&text, &scenario.model).unwrap();
            assert!(spec.sweeps_cushion(&scenario.model), "{text}");
            let fast = sweep(&scenario, &question(), &spec).unwrap();
            let slow = sweep_models(&scenario, &question(), &spec).unwrap();
            assert_eq!(fast.rows.len(), slow.rows.len());
            for (a, b) in fast.rows.iter().zip(&slow.rows) {
                assert_eq!(a.value, b.value);
                assert_eq!(a.best, b.best, "{text} at {}", a.value);
                for (x, y) in a.objectives.iter().zip(&b.objectives) {
                    assert!(
                        (x - y).abs() <= 1e-9 * y.abs(),
                        "{text} at {}: {x} vs {y}",
                        a.value
                    );
                }
            }
            // The objectives follow the swept value (they were the scenario cushion's alone).
            assert_ne!(fast.rows[0].objectives, fast.rows[1].objectives, "{text}");
        }
        let other = SweepSpec::parse("head.mass=4..6:3", &scenario.model).unwrap();
        assert!(!other.sweeps_cushion(&scenario.model));
    }
}
