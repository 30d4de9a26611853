//! The design problem apart from any solver: the box, the constraints, the evaluated design and
//! the bookkeeping every solver shares (the evaluation count, constraint violation, feasibility).

use crate::design::pareto::pareto_ranks;
use crate::error::{Error, Input, InputError, Location, Result};
use crate::objective::route::RouteValues;
use crate::objective::Evaluator;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, RwLock};

/// Told how many designs were simulated since it was last told (for a progress count); called
/// from the searches' threads.
pub type SimulationCount<'a> = &'a (dyn Fn(usize) + Sync);

/// A closed interval of stiffness or damping, both ends positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Cushion stiffness k2, (min, max), N/m.
    pub stiffness_n_per_m: (f64, f64),
    /// Cushion damping c2, (min, max), N·s/m.
    pub damping_n_s_per_m: (f64, f64),
}

impl Bounds {
    /// Defaults that span the commercial cushions of the paper (40–183 kN/m, 397–1689 N·s/m)
    /// with room on either side.
    pub const DEFAULT: Bounds = Bounds {
        stiffness_n_per_m: (20_000.0, 250_000.0),
        damping_n_s_per_m: (100.0, 3_000.0),
    };

    /// Checked bounds: both ends finite and positive, MIN < MAX.
    pub fn new(stiffness: (f64, f64), damping: (f64, f64)) -> Result<Bounds> {
        for ((lo, hi), flag, unit) in [
            (stiffness, Input::StiffnessBounds, "N/m"),
            (damping, Input::DampingBounds, "N*s/m"),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
                return Err(InputError::new(format!(
                    "bounds must be positive and finite, got {lo}..{hi} {unit}"
                ))
                .at(Location::of(flag))
                .hint(
                    "give MIN..MAX with 0 < MIN < MAX, for example 20000..250000 N/m for stiffness",
                )
                .into());
            }
            if hi <= lo {
                return Err(InputError::new(format!(
                    "the bounds {lo}..{hi} {unit} are empty or reversed"
                ))
                .at(Location::of(flag))
                .hint("give MIN..MAX with MIN < MAX")
                .into());
            }
        }
        Ok(Bounds {
            stiffness_n_per_m: stiffness,
            damping_n_s_per_m: damping,
        })
    }

    /// (k, c) at normalised log coordinates u.
    pub fn design(&self, u: [f64; 2]) -> (f64, f64) {
        let at = |(lo, hi): (f64, f64), t: f64| lo * (hi / lo).powf(t.clamp(0.0, 1.0));
        (
            at(self.stiffness_n_per_m, u[0]),
            at(self.damping_n_s_per_m, u[1]),
        )
    }

    /// Normalised log coordinates of (k, c), not clamped (a catalogue cushion may lie outside).
    pub fn coordinates(&self, stiffness: f64, damping: f64) -> [f64; 2] {
        let at = |(lo, hi): (f64, f64), x: f64| (x / lo).ln() / (hi / lo).ln();
        [
            at(self.stiffness_n_per_m, stiffness),
            at(self.damping_n_s_per_m, damping.max(1e-300)),
        ]
    }
}

/// One side of the search box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bound {
    /// The lower stiffness bound.
    StiffnessMin,
    /// The upper stiffness bound.
    StiffnessMax,
    /// The lower damping bound.
    DampingMin,
    /// The upper damping bound.
    DampingMax,
}

/// How close to a bound a design must be to count as on it, relative to the bound's value:
/// 0.1 %. The searches end on a bound to within about 1e-8 relative (they clamp to the box),
/// while the nearest designs that are not on a bound sit several per cent inside it (a grid
/// step of the seeding grid is 8 % of the default stiffness range's logarithm); 0.1 % separates
/// the two with room either side and is finer than the three significant figures people see.
pub const ON_BOUND_TOLERANCE: f64 = 1e-3;

impl Bound {
    /// Every bound, in a fixed order.
    pub const ALL: [Bound; 4] = [
        Bound::StiffnessMin,
        Bound::StiffnessMax,
        Bound::DampingMin,
        Bound::DampingMax,
    ];

    /// The name in data: `stiffness_min`, `stiffness_max`, `damping_min`, `damping_max`.
    pub fn name(self) -> &'static str {
        match self {
            Bound::StiffnessMin => "stiffness_min",
            Bound::StiffnessMax => "stiffness_max",
            Bound::DampingMin => "damping_min",
            Bound::DampingMax => "damping_max",
        }
    }

    /// Whether it bounds the stiffness (else the damping).
    pub fn is_stiffness(self) -> bool {
        matches!(self, Bound::StiffnessMin | Bound::StiffnessMax)
    }

    /// Whether it is a lower bound.
    pub fn is_lower(self) -> bool {
        matches!(self, Bound::StiffnessMin | Bound::DampingMin)
    }

    /// Its value in `bounds` (N/m or N·s/m).
    pub fn value(self, bounds: &Bounds) -> f64 {
        match self {
            Bound::StiffnessMin => bounds.stiffness_n_per_m.0,
            Bound::StiffnessMax => bounds.stiffness_n_per_m.1,
            Bound::DampingMin => bounds.damping_n_s_per_m.0,
            Bound::DampingMax => bounds.damping_n_s_per_m.1,
        }
    }
}

impl Bounds {
    /// The bounds a design (k, c) sits on, within [`ON_BOUND_TOLERANCE`] of the bound's value,
    /// in the order of [`Bound::ALL`]; empty for an interior design.
    pub fn on_bounds(&self, stiffness_n_per_m: f64, damping_n_s_per_m: f64) -> Vec<Bound> {
        Bound::ALL
            .into_iter()
            .filter(|b| {
                let x = if b.is_stiffness() {
                    stiffness_n_per_m
                } else {
                    damping_n_s_per_m
                };
                let v = b.value(self);
                (x - v).abs() <= ON_BOUND_TOLERANCE * v
            })
            .collect()
    }
}

/// `NAME<=VALUE` (or `NAME>=VALUE`) on an objective, value in the objective's SI unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Index into the evaluator's objectives.
    pub objective: usize,
    /// The largest allowed value (the least, for a lower limit), in the objective's SI unit.
    pub limit: f64,
    /// A lower limit (`static-sag>=5mm`: at least this much) rather than an upper one.
    pub at_least: bool,
}

impl Constraint {
    /// An upper limit: the objective at most `limit`.
    pub fn at_most(objective: usize, limit: f64) -> Constraint {
        Constraint {
            objective,
            limit,
            at_least: false,
        }
    }

    /// How far `values` break this limit, relative to it (0 when met).
    pub fn violation(&self, values: &[f64]) -> f64 {
        let excess = if self.at_least {
            self.limit - values[self.objective]
        } else {
            values[self.objective] - self.limit
        };
        (excess / self.limit.abs().max(1e-300)).max(0.0)
    }

    /// `<=`, or `>=` for a lower limit.
    pub fn relation(&self) -> &'static str {
        if self.at_least {
            ">="
        } else {
            "<="
        }
    }
}

/// The summed relative violation of `constraints` by `values` (0 when all are met).
pub fn total_violation(constraints: &[Constraint], values: &[f64]) -> f64 {
    constraints.iter().map(|c| c.violation(values)).sum()
}

/// One evaluated design.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Cushion stiffness k2, N/m.
    pub stiffness_n_per_m: f64,
    /// Cushion damping c2, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Values of all the evaluator's objectives, in its order.
    pub values: Vec<f64>,
}

/// The design problem: an evaluator (the objectives), which of them to minimise, the bounds and
/// the constraints.
pub struct Problem<'a> {
    /// Evaluates every objective of a design.
    pub evaluator: &'a Evaluator,
    /// Indices of the objectives minimised; the other objectives may be constrained.
    pub minimise: Vec<usize>,
    /// The search box.
    pub bounds: Bounds,
    /// Limits on objectives that every returned design meets.
    pub constraints: Vec<Constraint>,
    evaluations: AtomicUsize,
    /// What the searches read the route's metrics off instead of simulating, while one is
    /// installed (the interpolant of `design::optimize::route_model`).
    pub(crate) route_model: RwLock<Option<Arc<dyn RouteStandIn>>>,
    /// The route simulations made for the stand-in, and every simulated design.
    pub(crate) simulated: Mutex<Simulated>,
    progress: Option<SimulationCount<'a>>,
    /// The first design whose response could not be computed (k, c and why), kept so that a
    /// result the failure left non-finite is reported with its cause.
    first_failure: Mutex<Option<(f64, f64, Error)>>,
}

/// The route's metrics at a design without simulating it: a stand-in the searches read while it
/// is installed in a [`Problem`] (the interpolant of the route over the box).
pub(crate) trait RouteStandIn: Send + Sync {
    /// The route values at normalised coordinates u, every allowance included.
    fn values(&self, u: [f64; 2]) -> RouteValues;
    /// What the stand-in adds to the peak compression it reads, m (0 without compression).
    fn compression_allowance_m(&self) -> f64;
}

/// The route simulations made so far at a stand-in's nodes, by key pair, and the simulated
/// designs.
#[derive(Debug, Default)]
pub(crate) struct Simulated {
    pub nodes: HashMap<(usize, usize), RouteValues>,
    pub designs: Vec<Design>,
}

impl<'a> Problem<'a> {
    /// A problem with no evaluations counted yet.
    pub fn new(
        evaluator: &'a Evaluator,
        minimise: Vec<usize>,
        bounds: Bounds,
        constraints: Vec<Constraint>,
    ) -> Problem<'a> {
        Problem {
            evaluator,
            minimise,
            bounds,
            constraints,
            evaluations: AtomicUsize::new(0),
            route_model: RwLock::new(None),
            simulated: Mutex::new(Default::default()),
            progress: None,
            first_failure: Mutex::new(None),
        }
    }

    /// The same problem, telling `progress` of every simulation of the model it makes.
    pub fn with_progress(mut self, progress: SimulationCount<'a>) -> Problem<'a> {
        self.progress = Some(progress);
        self
    }

    /// Counts `n` evaluations of the model.
    pub(crate) fn count_evaluations(&self, n: usize) {
        self.evaluations.fetch_add(n, Ordering::Relaxed);
    }

    /// Tells the progress callback of `n` more simulations.
    pub(crate) fn progress_step(&self, n: usize) {
        if let Some(p) = self.progress {
            p(n);
        }
    }

    /// Evaluates the design at normalised coordinates u. A design whose response cannot be
    /// computed gets infinite values: the searches never choose it, the first such failure is
    /// kept ([`Problem::take_first_failure`]), and a result that is not finite is refused
    /// where it is reported, with that failure as its cause.
    ///
    /// While a stand-in for the route is installed (the interpolant of the route) the route's
    /// metrics are read off it (and not counted as evaluations); every other objective is
    /// computed as always.
    pub fn evaluate(&self, u: [f64; 2]) -> Design {
        let (k, c) = self.bounds.design(u);
        let model = self.route_model.read().expect("no search panicked").clone();
        let values = match model {
            Some(m) => self.evaluator.evaluate_on_route(k, c, &m.values(u)),
            None => {
                self.evaluations.fetch_add(1, Ordering::Relaxed);
                self.progress_step(1);
                self.evaluator.evaluate(k, c)
            }
        }
        .unwrap_or_else(|e| {
            let mut first = self.first_failure.lock().expect("no search panicked");
            if first.is_none() {
                *first = Some((k, c, e));
            }
            vec![f64::INFINITY; self.evaluator.objectives.len()]
        });
        Design {
            stiffness_n_per_m: k,
            damping_n_s_per_m: c,
            values,
        }
    }

    /// The first design that could not be evaluated, with the reason, if any was: the
    /// searches gave it infinite values and never chose it.
    pub fn take_first_failure(&self) -> Option<(f64, f64, Error)> {
        self.first_failure
            .lock()
            .expect("no search panicked")
            .take()
    }

    /// Evaluations of the model so far, by every solver.
    pub fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// The summed relative violation of the problem's constraints at `d`.
    pub fn violation(&self, d: &Design) -> f64 {
        total_violation(&self.constraints, &d.values)
    }

    /// True when `d` meets every constraint (to a relative 1e-9).
    pub fn feasible(&self, d: &Design) -> bool {
        self.violation(d) <= 1e-9
    }

    /// The error for constraints no grid design meets, with the best value each can reach.
    pub(crate) fn infeasible(&self, grid: &[([f64; 2], Design)]) -> Error {
        let names = self.evaluator.names();
        let parts: Vec<String> = self
            .constraints
            .iter()
            .map(|c| {
                let values = grid.iter().map(|(_, d)| d.values[c.objective]);
                let (best, least_or_most) = if c.at_least {
                    (values.fold(f64::NEG_INFINITY, f64::max), "most")
                } else {
                    (values.fold(f64::INFINITY, f64::min), "least")
                };
                let unit = self.evaluator.objectives[c.objective].unit();
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                format!(
                    "{} {} {}{unit} (the {least_or_most} reachable within the bounds is {:.4e}{unit})",
                    names[c.objective],
                    c.relation(),
                    c.limit,
                    best
                )
            })
            .collect();
        InputError::new(format!(
            "no cushion within the bounds meets the constraints: {}",
            parts.join("; ")
        ))
        .at(Location::of(Input::Constraint))
        .hint("relax the constraint, or widen the stiffness and damping bounds")
        .into()
    }
}

/// The non-dominated members of `points` by the objectives `which`.
pub(crate) fn non_dominated(
    points: &[([f64; 2], Design)],
    which: &[usize],
) -> Vec<([f64; 2], Design)> {
    let projected: Vec<Vec<f64>> = points
        .iter()
        .map(|(_, d)| which.iter().map(|&j| d.values[j]).collect())
        .collect();
    let ranks = pareto_ranks(&projected);
    points
        .iter()
        .zip(ranks)
        .filter(|(_, r)| *r == 1)
        .map(|(p, _)| p.clone())
        .collect()
}

#[cfg(test)]
mod bound_tests {
    use super::*;

    #[test]
    fn designs_within_a_thousandth_of_a_bound_are_on_it() {
        let b = Bounds::DEFAULT;
        assert_eq!(
            b.on_bounds(20_000.000_1, 3_000.0),
            vec![Bound::StiffnessMin, Bound::DampingMax]
        );
        // 0.1 % of 20 000 is 20, of 3000 is 3.
        assert_eq!(
            b.on_bounds(20_019.0, 2_997.1),
            vec![Bound::StiffnessMin, Bound::DampingMax]
        );
        assert!(b.on_bounds(20_021.0, 2_996.9).is_empty());
        assert_eq!(
            b.on_bounds(249_800.0, 100.05),
            vec![Bound::StiffnessMax, Bound::DampingMin]
        );
        assert!(b.on_bounds(95_040.0, 840.0).is_empty());
        assert_eq!(Bound::DampingMax.name(), "damping_max");
        assert_eq!(Bound::StiffnessMin.value(&b), 20_000.0);
    }
}
