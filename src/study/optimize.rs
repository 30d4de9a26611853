//! What cushion to make: the best (k2, c2) within bounds for one objective, or the Pareto front
//! for several, under constraints; and where a catalogue's cushions stand against it.

use super::progress::{Counter, Progress, Silent, Stage};
use super::{ObjectiveQuestion, Scenario};
use crate::design::compromise::{compromise, knee, Compromise, Knee};
use crate::design::constraint::{check, Feasibility, Limited};
use crate::design::optimize::{
    Bound, Bounds, Constraint, Design, FrontOptions, Outcome, Problem, SearchOptions,
};
use crate::design::pareto::dominates;
use crate::error::{Error, Input, InputError, Location, Result};
use crate::model::Model;
use crate::objective::{objective_by_name, objectives_by_name, Evaluator};

pub use crate::design::constraint::ConstraintSpec;

/// The most points a front may be refined to.
pub const MAX_FRONT_POINTS: usize = 100_000;
/// The accepted points per side of the global grid.
pub const GRID_POINTS: (usize, usize) = (3, 401);
/// Evaluations per point of a front's adaptive refinement, for the work estimate (an upper
/// estimate: a point is a scalarised search warm-started from its neighbour).
pub const FRONT_EVALUATIONS_PER_POINT: f64 = 8.0;
/// Evaluations of one local search (a scalarised Nelder–Mead or SLP from one start), for the
/// work estimate: the searches of the seed model's fronts take 20–60.
pub const LOCAL_EVALUATIONS: f64 = 60.0;

/// The designed cushion's thickness (m), needed by the bottoming margin: given, positive and at
/// most a metre (the catalogue's own range for `thickness_mm`).
fn check_thickness(thickness_m: Option<f64>) -> Result<f64> {
    match thickness_m {
        Some(t) if t.is_finite() && t > 0.0 && t <= 1.0 => Ok(t),
        Some(t) => Err(InputError::new(format!(
            "a designed cushion's thickness of {} mm is not a thickness",
            crate::units::significant(t * 1e3, 4)
        ))
        .at(Location::of(Input::Thickness))
        .hint("give the uncompressed thickness with its unit, above 0 and at most 1 m, for example 75mm")
        .into()),
        None => Err(InputError::new(
            "the margin against bottoming out (bottoming-margin) is the cushion's thickness minus its peak compression, and a designed cushion has no thickness until it is given",
        )
        .at(Location::of(Input::Thickness))
        .hint("give the thickness of the cushion being designed (the foam or air cell it will be made of), for example 75mm")
        .into()),
    }
}

/// Refuses search bounds outside the range of cushions
/// ([`crate::model::ranges::PLAUSIBLE_CUSHION_STIFFNESS_N_PER_M`] and `…_DAMPING_…`): an optimum
/// of 1e-303 kN/m is no cushion.
fn check_bounds(bounds: &Bounds) -> Result<()> {
    use crate::model::ranges::{
        PLAUSIBLE_CUSHION_DAMPING_N_S_PER_M as C, PLAUSIBLE_CUSHION_STIFFNESS_N_PER_M as K,
    };
    for ((lo, hi), range, input, unit, what) in [
        (
            bounds.stiffness_n_per_m,
            K,
            Input::StiffnessBounds,
            "N/m",
            "stiffness",
        ),
        (
            bounds.damping_n_s_per_m,
            C,
            Input::DampingBounds,
            "N*s/m",
            "damping",
        ),
    ] {
        if !(lo >= range.0 && hi <= range.1) {
            return Err(InputError::new(format!(
                "the {what} bounds {lo:e}..{hi:e} {unit} reach outside the range of cushions ({:e} to {:e} {unit})",
                range.0, range.1
            ))
            .at(Location::of(input))
            .hint(format!(
                "give bounds within {:e}..{:e} {unit}; seat cushions measured in the paper span 894–60 000 N/m and 298–3651 N*s/m",
                range.0, range.1
            ))
            .into());
        }
    }
    Ok(())
}

/// What to search: the bounds, the constraints and the grid that seeds the local searches.
#[derive(Debug, Clone)]
pub struct SearchSpec {
    /// The stiffness and damping bounds.
    pub bounds: Bounds,
    /// Limits on objectives, minimised or not.
    pub constraints: Vec<ConstraintSpec>,
    /// Points per side of the global grid ([`GRID_POINTS`]).
    pub grid: usize,
    /// The designed cushion's uncompressed thickness, m, for its margin against bottoming out
    /// (the objective `bottoming-margin`); None when not given. The catalogue placed against
    /// the result brings each cushion's own.
    pub thickness_m: Option<f64>,
}

/// Everything one optimisation produced.
pub struct OptimizeStudy {
    /// The evaluator: the minimised objectives first, then any only constrained.
    pub evaluator: Evaluator,
    /// How many of the evaluator's objectives are minimised (the first ones).
    pub minimised: usize,
    /// The optimum or the front, and the work it took.
    pub outcome: Outcome,
    /// The bounds searched.
    pub bounds: Bounds,
    /// The constraints applied.
    pub constraints: Vec<ConstraintSpec>,
    /// The weights of the minimised objectives in the compromise (1 each by default).
    pub weights: Vec<f64>,
    /// The front's compromise design (index into `outcome.front`), several objectives only:
    /// the smallest worst weighted shortfall over the front ([`crate::design::compromise`]).
    pub compromise: Option<Compromise>,
    /// The front's knee (index into `outcome.front`), two objectives only.
    pub knee: Option<Knee>,
    /// The tolerance the front was refined to.
    pub front_tolerance: f64,
}

/// How to build and read a front: the refinement's tolerance and budget, and the weights of the
/// compromise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrontSpec {
    /// Tolerance, point budget and tuning of the adaptive refinement.
    pub options: FrontOptions,
    /// One weight per minimised objective for the compromise; empty means 1 each.
    pub weights: Vec<f64>,
}

/// What an optimisation of the cushion is called where it refuses a change of the cushion's
/// own values ([`Scenario::refuse_cushion_changes`]).
pub(crate) const OPTIMISING: &str = "optimising the cushion";

/// Optimises the cushion of the scenario's model (whose own cushion is the sweep's reference)
/// for the question's objectives within the search's bounds and constraints. Refuses a what-if
/// change of the cushion's own stiffness or damping ([`Scenario::refuse_cushion_changes`]): the
/// search gives every design its own.
pub fn optimize(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
) -> Result<OptimizeStudy> {
    optimize_with_front(scenario, question, search, &FrontSpec::default())
}

/// [`optimize`] with the front's refinement and compromise weights given.
pub fn optimize_with_front(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
    front: &FrontSpec,
) -> Result<OptimizeStudy> {
    optimize_observed(scenario, question, search, front, &Silent)
}

/// [`optimize_with_front`] telling `progress` of every evaluation of the model (every route
/// simulation, with a route objective).
pub fn optimize_observed(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
    front: &FrontSpec,
    progress: &dyn Progress,
) -> Result<OptimizeStudy> {
    scenario.refuse_cushion_changes(OPTIMISING)?;
    optimize_model(&scenario.model, question, search, front, progress)
}

/// [`optimize_observed`] on a model of the library's own making (a what-if's baseline), without
/// the refusal: the caller has refused what its study must.
pub(crate) fn optimize_model(
    model: &Model,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
    front: &FrontSpec,
    progress: &dyn Progress,
) -> Result<OptimizeStudy> {
    check_front_and_grid(&front.options, search.grid)?;
    check_bounds(&search.bounds)?;
    let (evaluator, minimised, resolved) = search_evaluator(model, question, search)?;
    check_search_work(
        model,
        search,
        &evaluator,
        minimised,
        front.options.max_points,
    )?;
    let counter = Counter::new(progress, Stage::Optimising, None);
    let count = |n: usize| counter.add(n);
    let problem = Problem::new(
        &evaluator,
        (0..minimised).collect(),
        search.bounds,
        resolved,
    )
    .with_progress(&count);
    let options = SearchOptions {
        grid: crate::design::optimize::GridOptions {
            points: search.grid,
            ..Default::default()
        },
        front: front.options,
        ..SearchOptions::default()
    };
    let mut outcome = problem
        .solve(options)
        .map_err(|e| limits_as_given(e, &search.constraints, &evaluator))?;
    let weights = if front.weights.is_empty() {
        vec![1.0; minimised]
    } else {
        front.weights.clone()
    };
    if minimised >= 2 {
        crate::design::compromise::check_weights(&weights, minimised)?;
        problem.refine_compromise(&mut outcome.front, &weights, &options)?;
        outcome.optimum = outcome.front[0].clone();
        outcome.evaluations = problem.evaluations();
    }
    let first_failure = problem.take_first_failure();
    drop(problem);
    refuse_unevaluated(&outcome, first_failure)?;
    let values: Vec<Vec<f64>> = outcome
        .front
        .iter()
        .map(|d| d.values[..minimised].to_vec())
        .collect();
    let (compromise, knee) = if minimised >= 2 {
        (compromise(&values, &weights)?, knee(&values))
    } else {
        (None, None)
    };
    Ok(OptimizeStudy {
        evaluator,
        minimised,
        outcome,
        bounds: search.bounds,
        constraints: search.constraints.clone(),
        weights,
        compromise,
        knee,
        front_tolerance: front.options.tolerance,
    })
}

/// Refuses a front tolerance outside (0, 1), a front's point budget outside 2 to
/// [`MAX_FRONT_POINTS`], and a grid outside [`GRID_POINTS`] per side.
fn check_front_and_grid(front: &FrontOptions, grid: usize) -> Result<()> {
    let tolerance = front.tolerance;
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
        return Err(InputError::new(format!(
            "the front tolerance must lie between 0 and 1, got {tolerance}"
        ))
        .at(Location::of(Input::FrontTolerance))
        .hint("it is the largest gap between neighbours as a fraction of the front's range; 0.014 by default")
        .into());
    }
    let max_points = front.max_points;
    if !(2..=MAX_FRONT_POINTS).contains(&max_points) {
        return Err(InputError::new(if max_points < 2 {
            format!("a front needs at least its two ends, got a budget of {max_points} points")
        } else {
            format!(
                "a budget of {max_points} front points is more than the {MAX_FRONT_POINTS} a front is refined to"
            )
        })
        .at(Location::of(Input::FrontPoints))
        .hint(format!("give 2 to {MAX_FRONT_POINTS}; 250 by default"))
        .into());
    }
    if !(GRID_POINTS.0..=GRID_POINTS.1).contains(&grid) {
        return Err(InputError::new(format!(
            "a grid of {} points per side is outside the {} to {} the global search uses",
            grid, GRID_POINTS.0, GRID_POINTS.1
        ))
        .at(Location::of(Input::Grid))
        .hint("give 3 to 401 points per side; 33 by default")
        .into());
    }
    Ok(())
}

/// The evaluator of a search: the question's objectives (minimised) first, then those only
/// constrained; how many are minimised; and the constraints by the evaluator's objective index.
/// Refuses a limit on a catalogue column, which a designed cushion has no value for.
fn search_evaluator(
    model: &Model,
    question: &ObjectiveQuestion,
    search: &SearchSpec,
) -> Result<(Evaluator, usize, Vec<Constraint>)> {
    let mut all = objectives_by_name(&question.names, model)?;
    let minimised = all.len();
    for c in &search.constraints {
        if c.target == Limited::Column {
            return Err(InputError::new(format!(
                "`{}` is a catalogue column: a designed cushion has no value for it",
                c.name
            ))
            .at(Location::given(Input::Constraint, c.describe()))
            .hint("limit an objective here (static-sag<=10mm); columns limit rank and report")
            .into());
        }
        if !all.iter().any(|o| o.name() == c.name) {
            all.push(objective_by_name(&c.name, model)?);
        }
    }
    let resolved: Vec<Constraint> = search
        .constraints
        .iter()
        .map(|c| Constraint {
            objective: all
                .iter()
                .position(|o| o.name() == c.name)
                .expect("every constrained objective was added above"),
            limit: c.limit,
            at_least: c.at_least,
        })
        .collect();
    if let Some(route) = &question.route {
        crate::objective::route::check_route(model, route, question.band_hz.1)?;
    }
    let mut evaluator =
        Evaluator::with_route(model, question.setting()?, all, question.route.as_ref())?;
    if evaluator.needs_thickness() {
        evaluator.thickness_m = Some(check_thickness(search.thickness_m)?);
    }
    Ok((evaluator, minimised, resolved))
}

/// Refuses a search whose estimated work is too long: the grid and the local searches or the
/// front's points, and with a route the route's simulations.
fn check_search_work(
    model: &Model,
    search: &SearchSpec,
    evaluator: &Evaluator,
    minimised: usize,
    max_points: usize,
) -> Result<()> {
    // The work: the grid, then the front's points or, for one objective, a local search from
    // each of the best grid points. With a route, those are read off the route's interpolant:
    // the route is simulated at the interpolant's first nodes and at every design returned (the
    // front's points, or the local optima), and only the spectral objectives are evaluated per
    // design searched.
    let searched = if minimised >= 2 {
        max_points as f64 * FRONT_EVALUATIONS_PER_POINT
    } else {
        8.0 * LOCAL_EVALUATIONS
    };
    let designs = (search.grid as f64).powi(2) + searched;
    let spectral_seconds = designs * crate::work::evaluation_seconds(model.masses().len(), None);
    let work = match evaluator.route.as_ref() {
        None => crate::work::Work {
            what: format!(
                "a {0} × {0} grid and about {1} evaluations of the local searches{2}",
                search.grid,
                searched,
                if minimised >= 2 {
                    format!(" for up to {max_points} front points")
                } else {
                    String::new()
                }
            ),
            evaluations: designs,
            seconds_each: spectral_seconds / designs,
        },
        Some(route) => {
            let nodes = (crate::design::optimize::RouteModelOptions::default().first_intervals
                as f64
                + 1.0)
                .powi(2);
            let returned = if minimised >= 2 {
                max_points as f64
            } else {
                8.0
            };
            let simulations = nodes + returned;
            let route_each = crate::work::evaluation_seconds(
                model.masses().len(),
                Some(route.duration_s() * route.sample_rate_hz),
            );
            crate::work::Work {
                what: format!(
                    "route simulations: {nodes} at the route's interpolation nodes and up to \
                     {returned} designs returned, beside {designs} spectral evaluations of the \
                     search"
                ),
                evaluations: simulations,
                seconds_each: route_each + spectral_seconds / simulations,
            }
        }
    };
    crate::work::check_work(
        &work,
        if minimised >= 2 {
            Input::FrontPoints
        } else {
            Input::Grid
        },
        "ask for fewer front points or a coarser grid, or evaluate a shorter route",
    )?;
    Ok(())
}

/// A search's refusal with each limit echoed in the unit it was given in, not in SI.
fn limits_as_given(e: Error, constraints: &[ConstraintSpec], evaluator: &Evaluator) -> Error {
    match e {
        Error::Input(mut i) => {
            for c in constraints {
                let unit = evaluator
                    .objectives
                    .iter()
                    .find(|o| o.name() == c.name)
                    .map_or("", |o| o.unit());
                let relation = c.relation();
                let si = if unit.is_empty() {
                    format!("{} {relation} {}", c.name, c.limit)
                } else {
                    format!("{} {relation} {} {unit}", c.name, c.limit)
                };
                i.message = i.message.replace(&si, &c.describe());
            }
            Error::Input(i)
        }
        other => other,
    }
}

/// Refuses an optimum or a front whose values are not all finite: the failures of the designs
/// searched covered the box, and the first one (`first_failure`: k, c and its error) says why.
fn refuse_unevaluated(outcome: &Outcome, first_failure: Option<(f64, f64, Error)>) -> Result<()> {
    for d in std::iter::once(&outcome.optimum).chain(&outcome.front) {
        if d.values.iter().any(|v| !v.is_finite()) {
            // The searches give a design that cannot be evaluated infinite values: a
            // non-finite result means the failures covered the box, and the first one says why.
            return Err(match first_failure {
                Some((k, c, Error::Input(i))) => Error::Input(crate::error::InputError {
                    message: format!(
                        "no design within the bounds could be evaluated; the first, k = {k} N/m, \
                         c = {c} N*s/m: {}",
                        i.message
                    ),
                    ..i
                }),
                Some((k, c, other)) => Error::Numerical(format!(
                    "no design within the bounds could be evaluated; the first, k = {k} N/m, \
                     c = {c} N*s/m: {other}"
                )),
                None => Error::Numerical(format!(
                    "the optimum has a value that is not finite (k = {} N/m, c = {} N*s/m)",
                    d.stiffness_n_per_m, d.damping_n_s_per_m
                )),
            });
        }
    }
    Ok(())
}

/// A catalogue cushion placed against an optimum or a front.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Index into the catalogue's cushions.
    pub index: usize,
    /// Every objective of the study's evaluator, in its order.
    pub values: Vec<f64>,
    /// One objective: relative gap of its value to the optimum's (a fraction). Several:
    /// distance to the front in objective space, each objective scaled by the front's extent.
    pub gap: f64,
    /// Distance to the optimum in normalised log design space (the bounds' unit square).
    pub design_distance: f64,
    /// Whether a point of the front is at least as good on every minimised objective and
    /// better on one (several objectives only; one: whether the optimum is better).
    pub dominated_by_front: bool,
    /// The study's limits the cushion breaks. An infeasible cushion is no candidate: its `gap`
    /// compares it with a design it is not allowed to be, and may even be negative.
    pub feasibility: Feasibility,
}

impl Placement {
    /// The gap, for a feasible cushion only (None for one that breaks a limit).
    pub fn feasible_gap(&self) -> Option<f64> {
        self.feasibility.feasible().then_some(self.gap)
    }
}

/// The feasible placement nearest the optimum or the front (least gap), if any cushion meets
/// every limit.
pub fn nearest_feasible(placements: &[Placement]) -> Option<&Placement> {
    placements
        .iter()
        .filter(|p| p.feasibility.feasible())
        .min_by(|a, b| a.gap.total_cmp(&b.gap))
}

impl OptimizeStudy {
    /// The search bounds a design sits on (within [`crate::design::optimize::ON_BOUND_TOLERANCE`]).
    pub fn on_bounds(&self, design: &Design) -> Vec<Bound> {
        self.bounds
            .on_bounds(design.stiffness_n_per_m, design.damping_n_s_per_m)
    }

    /// How many points of the front sit on a bound (0 with one objective).
    pub fn front_points_on_bounds(&self) -> usize {
        if self.minimised < 2 {
            return 0;
        }
        self.outcome
            .front
            .iter()
            .filter(|d| !self.on_bounds(d).is_empty())
            .count()
    }

    /// Every bound that the optimum (one objective) or some front point (several) sits on, in
    /// the order of [`Bound::ALL`].
    pub fn bounds_reached(&self) -> Vec<Bound> {
        let designs: Vec<&Design> = if self.minimised < 2 {
            vec![&self.outcome.optimum]
        } else {
            self.outcome.front.iter().collect()
        };
        Bound::ALL
            .into_iter()
            .filter(|b| designs.iter().any(|d| self.on_bounds(d).contains(b)))
            .collect()
    }
}

/// Refuses, before any search, a scenario's catalogue that [`place_catalog`] could not place
/// against the result of `search`: under a limit on the bottoming margin every cushion placed
/// needs its thickness ([`crate::design::rank::check_thickness`]). A front end calls it first,
/// so that the refusal does not come after the search's work.
pub fn check_catalog(scenario: &Scenario, search: &SearchSpec) -> Result<()> {
    let needed = search
        .constraints
        .iter()
        .any(|c| c.name == crate::objective::BOTTOMING_MARGIN);
    crate::design::rank::check_thickness_if(needed, &scenario.catalog)
}

/// Places every cushion of the scenario's catalogue against the optimum or front of `study`
/// (an optimisation of that scenario, [`optimize`]). Each cushion brings its own thickness for
/// the bottoming margin (a cushion without one is refused, named).
pub fn place_catalog(scenario: &Scenario, study: &OptimizeStudy) -> Result<Vec<Placement>> {
    let catalog = &scenario.catalog;
    crate::design::rank::check_thickness(&study.evaluator, catalog)?;
    let m = study.minimised;
    let front = &study.outcome.front;
    let opt = &study.outcome.optimum;
    let u_opt = study
        .bounds
        .coordinates(opt.stiffness_n_per_m, opt.damping_n_s_per_m);
    // Normalisation of objective space by the front's extent in each objective.
    let span: Vec<f64> = (0..m)
        .map(|j| {
            let lo = front
                .iter()
                .map(|d| d.values[j])
                .fold(f64::INFINITY, f64::min);
            let hi = front
                .iter()
                .map(|d| d.values[j])
                .fold(f64::NEG_INFINITY, f64::max);
            if hi > lo {
                hi - lo
            } else {
                lo.abs().max(1e-300)
            }
        })
        .collect();
    catalog
        .cushions
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let values = study
                .evaluator
                .evaluate_many_with_thickness(
                    &[(c.stiffness_n_per_m, c.damping_n_s_per_m)],
                    &[c.thickness_m()],
                )?
                .remove(0);
            let u = study
                .bounds
                .coordinates(c.stiffness_n_per_m, c.damping_n_s_per_m);
            let design_distance = ((u[0] - u_opt[0]).powi(2) + (u[1] - u_opt[1]).powi(2)).sqrt();
            let (gap, dominated_by_front) = if m == 1 {
                (values[0] / opt.values[0] - 1.0, values[0] > opt.values[0])
            } else {
                let distance = front
                    .iter()
                    .map(|d| {
                        (0..m)
                            .map(|j| ((values[j] - d.values[j]) / span[j]).powi(2))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .fold(f64::INFINITY, f64::min);
                let dominated = front
                    .iter()
                    .any(|d| dominates(&d.values[..m], &values[..m]));
                (distance, dominated)
            };
            let names = study.evaluator.names();
            let feasibility = check(&study.constraints, |i| {
                let k = names
                    .iter()
                    .position(|n| *n == study.constraints[i].name)
                    .expect("every constrained objective is in the evaluator");
                values[k]
            });
            Ok(Placement {
                index,
                values,
                gap,
                design_distance,
                dominated_by_front,
                feasibility,
            })
        })
        .collect()
}
