//! A ranking that holds under uncertainty: the catalogue ranked again in many random samples of
//! the occupant, the chair and the cushions, and per cushion how its objectives spread and how
//! often it is the compromise pick.
//!
//! Each sample multiplies every uncertain value by an independent log-normal factor
//! exp(σ·z), z standard normal, with median 1 (the nominal value is the median) and
//! σ = √(ln(1 + s²)) for the relative standard deviation s, so that s is exactly the standard
//! deviation of the factor over its mean (docs/methods.md, "Robust ranking"). The groups:
//! - `occupant`: every mass the model marks occupant, and the stiffness and damping of every body
//!   link ([`crate::model::occupant`]);
//! - `chair`: every other mass and link (tires, chassis, seat), the cushion link excepted;
//! - `cushion`: each catalogue cushion's stiffness and damping.
//!
//! Sample i draws from the ChaCha8 stream i of the seed (rand_chacha's word-position-independent
//! streams), its normals by Box–Muller in a fixed order (masses, then links' stiffness and
//! damping, then cushions' stiffness and damping, in the model's and the catalogue's order),
//! whatever the spreads, so a spread of zero draws the same numbers and multiplies by exactly 1.
//! Samples run in parallel; each builds its own rank-one sweep
//! ([`crate::response::cushion_sweep`]) and ranks the catalogue with
//! [`super::rank::rank_constrained`] (under the constraints, if any: the pick is the first
//! feasible cushion, and each cushion's share of samples in which it is feasible is kept), and
//! results are gathered in sample order, so they do
//! not depend on the number of threads.

use super::{ObjectiveQuestion, Scenario};
use crate::design::catalog::Catalog;
use crate::design::constraint::ConstraintSpec;
use crate::error::{Input, InputError, Location, Result};
use crate::model::Model;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// The largest number of samples accepted.
pub const MAX_SAMPLES: usize = 1_000_000;
/// The largest relative standard deviation accepted (100 %).
pub const MAX_RELATIVE_SD: f64 = 1.0;
/// A winner is called reliable when it is the compromise pick in at least this share of samples.
pub const RELIABLE_P_BEST: f64 = 0.8;

/// Relative standard deviations (fractions: 0.15 is 15 %) of each group of values.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uncertainty {
    /// The occupant's masses and the body's links.
    pub occupant: f64,
    /// The catalogue cushions' stiffness and damping.
    pub cushion: f64,
    /// The chair's masses and links (not the cushion).
    pub chair: f64,
}

impl Uncertainty {
    /// The group names, as typed.
    pub const GROUPS: [&'static str; 3] = ["occupant", "cushion", "chair"];

    /// Parses `occupant=15%,cushion=10%[,chair=5%]` (any subset, each with `%`); errors are
    /// located at [`Input::Uncertainty`].
    pub fn parse(text: &str) -> std::result::Result<Uncertainty, InputError> {
        let at = || Location::given(Input::Uncertainty, text);
        let hint = "write GROUP=P% separated by commas, groups occupant, cushion and chair, P from 0 to 100: for example occupant=15%,cushion=10%";
        let mut u = Uncertainty::default();
        let mut seen: Vec<&str> = Vec::new();
        for item in text.split(',') {
            let (group, value) = item.split_once('=').ok_or_else(|| {
                InputError::new(format!("`{}` is not GROUP=P%", item.trim()))
                    .at(at())
                    .hint(hint)
            })?;
            let group = group.trim();
            let Some(percent) = value.trim().strip_suffix('%') else {
                return Err(InputError::new(format!(
                    "`{}` has no `%`: the spread is a relative standard deviation in percent",
                    value.trim()
                ))
                .at(at())
                .hint(hint));
            };
            let p: f64 = percent.trim().parse().map_err(|_| {
                InputError::new(format!("`{}` is not a number", percent.trim()))
                    .at(at())
                    .hint(hint)
            })?;
            if !(p.is_finite() && (0.0..=100.0 * MAX_RELATIVE_SD).contains(&p)) {
                return Err(
                    InputError::new(format!("{group} spread {p} % is outside 0 to 100 %"))
                        .at(at())
                        .hint(hint),
                );
            }
            if seen.contains(&group) {
                return Err(InputError::new(format!("group `{group}` is given twice"))
                    .at(at())
                    .hint(hint));
            }
            let slot = match group {
                "occupant" => &mut u.occupant,
                "cushion" => &mut u.cushion,
                "chair" => &mut u.chair,
                other => {
                    return Err(InputError::new(format!("unknown group `{other}`"))
                        .at(at())
                        .hint(hint))
                }
            };
            *slot = p / 100.0;
            seen.push(Self::GROUPS.iter().find(|g| **g == group).expect("matched"));
        }
        Ok(u)
    }

    /// σ of ln(factor) for a relative standard deviation `s`: √(ln(1 + s²)).
    pub fn sigma_ln(s: f64) -> f64 {
        (1.0 + s * s).ln().sqrt()
    }
}

/// What a robust ranking samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustSpec {
    /// The spreads.
    pub uncertainty: Uncertainty,
    /// The number of samples.
    pub samples: usize,
    /// The seed of the samples' streams.
    pub seed: u64,
}

impl RobustSpec {
    /// Checks the sample count (1 to [`MAX_SAMPLES`]), located at [`Input::Samples`].
    pub fn check(&self) -> std::result::Result<(), InputError> {
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(InputError::new(format!(
                "{} samples: give from 1 to {MAX_SAMPLES}",
                self.samples
            ))
            .at(Location::of(Input::Samples))
            .hint("1000 samples give probabilities to about ±1.6 percentage points"));
        }
        Ok(())
    }
}

/// The median and the 10th and 90th percentiles of a value over the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The median.
    pub median: f64,
    /// The 10th percentile.
    pub p10: f64,
    /// The 90th percentile.
    pub p90: f64,
}

impl Spread {
    /// The spread of `values` (sorted in place), percentiles by linear interpolation between
    /// order statistics (numpy's default).
    pub fn of(values: &mut [f64]) -> Spread {
        values.sort_by(f64::total_cmp);
        Spread {
            median: percentile(values, 0.5),
            p10: percentile(values, 0.1),
            p90: percentile(values, 0.9),
        }
    }
}

/// The q-quantile of sorted values, linear between order statistics at (n − 1)·q.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = (sorted.len() - 1) as f64 * q;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let t = pos - lo as f64;
    if t == 0.0 {
        sorted[lo]
    } else {
        sorted[lo] + (sorted[hi] - sorted[lo]) * t
    }
}

/// One cushion under uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustCushion {
    /// The share of samples in which it is the compromise pick (ranked first).
    pub p_best: f64,
    /// The share of samples in which it is ranked first, second or third.
    pub p_top3: f64,
    /// The share of samples in which it meets every constraint (1 without constraints).
    pub p_feasible: f64,
    /// Per objective (the question's order), its spread over the samples.
    pub objectives: Vec<Spread>,
}

/// A catalogue ranked under uncertainty.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustStudy {
    /// What was sampled.
    pub spec: RobustSpec,
    /// Per catalogue cushion, in the catalogue's order.
    pub cushions: Vec<RobustCushion>,
}

impl RobustStudy {
    /// The binomial standard error of a share `p` estimated from the samples, √(p(1 − p)/N):
    /// the spread of the estimate over repeated seeds (the samples are independent).
    pub fn standard_error(&self, p: f64) -> f64 {
        (p * (1.0 - p) / self.spec.samples as f64).sqrt()
    }

    /// The catalogue indices of the cushions that win at least one sample, most often first
    /// (ties by index).
    pub fn winners(&self) -> Vec<usize> {
        let mut w: Vec<usize> = (0..self.cushions.len())
            .filter(|&i| self.cushions[i].p_best > 0.0)
            .collect();
        w.sort_by(|&a, &b| {
            self.cushions[b]
                .p_best
                .total_cmp(&self.cushions[a].p_best)
                .then(a.cmp(&b))
        });
        w
    }

    /// The cushion that wins reliably (in at least [`RELIABLE_P_BEST`] of the samples), if any.
    pub fn reliable_winner(&self) -> Option<usize> {
        self.winners()
            .first()
            .copied()
            .filter(|&i| self.cushions[i].p_best >= RELIABLE_P_BEST)
    }

    /// The verdict in words, cushions named by `ids` (the catalogue's order): "jay-j2 is the
    /// compromise pick in 93 % of 1000 samples" or "no cushion is reliably best: A wins in 46 %
    /// of samples, B in 38 %".
    pub fn verdict(&self, ids: &[&str]) -> String {
        // Whole percent, but never rounded up to the threshold of a reliable winner.
        let pct = |i: usize| {
            let p = 100.0 * self.cushions[i].p_best;
            if (100.0 * RELIABLE_P_BEST - 0.5..100.0 * RELIABLE_P_BEST).contains(&p) {
                format!("{p:.1} %")
            } else {
                format!("{p:.0} %")
            }
        };
        let n = self.spec.samples;
        if let Some(w) = self.reliable_winner() {
            return format!(
                "{} is the compromise pick in {} of {n} samples",
                ids[w],
                pct(w)
            );
        }
        let winners = self.winners();
        let mut parts: Vec<String> = Vec::new();
        for (k, &i) in winners.iter().take(3).enumerate() {
            parts.push(if k == 0 {
                format!("{} wins in {} of samples", ids[i], pct(i))
            } else {
                format!("{} in {}", ids[i], pct(i))
            });
        }
        if winners.len() > 3 {
            parts.push(format!("{} others in the rest", winners.len() - 3));
        }
        format!(
            "no cushion is reliably best: {} ({n} samples)",
            parts.join(", ")
        )
    }
}

/// A stream of standard normal numbers (Box–Muller) from ChaCha8 stream `stream` of `seed`.
struct Normals {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Normals {
    fn new(seed: u64, stream: u64) -> Normals {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Normals { rng, spare: None }
    }

    /// A uniform number in (0, 1), 53 random bits.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    fn next(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let t = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * t.sin());
        r * t.cos()
    }

    /// A log-normal factor of median 1 and relative standard deviation `s`.
    fn factor(&mut self, s: f64) -> f64 {
        let z = self.next();
        (Uncertainty::sigma_ln(s) * z).exp()
    }
}

/// One sample's draws: the perturbed model and catalogue.
fn sample(
    model: &Model,
    catalog: &Catalog,
    spec: &RobustSpec,
    index: usize,
) -> Result<(Model, Catalog)> {
    let u = &spec.uncertainty;
    let mut normals = Normals::new(spec.seed, index as u64);
    let mass: Vec<f64> = (0..model.masses().len())
        .map(|i| {
            normals.factor(if model.is_occupant_mass(i) {
                u.occupant
            } else {
                u.chair
            })
        })
        .collect();
    let spread_of = |i: usize| {
        if i == model.cushion_link_index() {
            0.0
        } else if model.is_body_link(i) {
            u.occupant
        } else {
            u.chair
        }
    };
    let links = model.links().len();
    let stiffness: Vec<f64> = (0..links).map(|i| normals.factor(spread_of(i))).collect();
    let damping: Vec<f64> = (0..links).map(|i| normals.factor(spread_of(i))).collect();
    let model = model.with_factors(&mass, &stiffness, &damping, Input::Uncertainty)?;
    let mut catalog = catalog.clone();
    for c in &mut catalog.cushions {
        c.stiffness_n_per_m *= normals.factor(u.cushion);
        c.damping_n_s_per_m *= normals.factor(u.cushion);
    }
    Ok((model, catalog))
}

/// Ranks the scenario's catalogue on its model in `spec.samples` random samples (module docs),
/// with the compromise `weights` and the `constraints` of [`super::rank::rank_constrained`].
/// Refuses a what-if change of the cushion's own stiffness or damping, as the ranking does
/// ([`Scenario::refuse_cushion_changes`]).
pub fn robust_rank(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    weights: &[f64],
    constraints: &[ConstraintSpec],
    spec: &RobustSpec,
) -> Result<RobustStudy> {
    robust_rank_observed(
        scenario,
        question,
        weights,
        constraints,
        spec,
        &super::progress::Silent,
    )
}

/// [`robust_rank`] telling `progress` of each sample ranked (its catalogue's evaluations at
/// once: `done` and `total` count cushions × samples).
pub fn robust_rank_observed(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
    weights: &[f64],
    constraints: &[ConstraintSpec],
    spec: &RobustSpec,
    progress: &dyn super::progress::Progress,
) -> Result<RobustStudy> {
    scenario.refuse_cushion_changes(super::rank::RANKING)?;
    let (model, catalog) = (&scenario.model, &scenario.catalog);
    spec.check()?;
    let evaluator = question.evaluator(model)?;
    crate::work::check_work(
        &super::rank::catalog_work(&evaluator, model, catalog.cushions.len(), spec.samples),
        Input::Samples,
        "ask for fewer samples (1000 give probabilities to about ±1.6 points) or rank a smaller catalogue",
    )?;
    drop(evaluator);
    let per_sample = catalog.cushions.len();
    let counter = super::progress::Counter::new(
        progress,
        super::progress::Stage::Uncertainty,
        Some(per_sample * spec.samples),
    );
    if spec.uncertainty.occupant > 0.0 && model.occupant_masses().is_empty() {
        return Err(InputError::new(format!(
            "model {} marks no occupant, so its uncertainty has nothing to act on",
            model.id()
        ))
        .at(Location::of(Input::Uncertainty))
        .hint("mark the person's masses `occupant = true` and the body's links `body = true` in the model file, or drop occupant= from the uncertainty")
        .into());
    }
    // Per sample: each cushion's objective values and feasibility, and the catalogue indices of
    // the first three.
    type Outcome = (Vec<Vec<f64>>, Vec<bool>, Vec<usize>);
    let outcomes: Vec<Outcome> = (0..spec.samples)
        .into_par_iter()
        .map(|s| -> Result<Outcome> {
            let (m, c) = sample(model, catalog, spec, s)?;
            let ranking = super::rank::rank_model(&m, &c, question, weights, constraints)?.ranking;
            counter.add(per_sample);
            let mut values = vec![Vec::new(); c.cushions.len()];
            let mut feasible = vec![false; c.cushions.len()];
            for r in &ranking {
                values[r.cushion] = r.objectives.clone();
                feasible[r.cushion] = r.feasibility.feasible();
            }
            Ok((
                values,
                feasible,
                ranking.iter().take(3).map(|r| r.cushion).collect(),
            ))
        })
        .collect::<Result<_>>()?;
    let n = spec.samples as f64;
    let objectives = question.names.len();
    let cushions = (0..catalog.cushions.len())
        .map(|i| {
            let best = outcomes.iter().filter(|o| o.2[0] == i).count();
            let top3 = outcomes.iter().filter(|o| o.2.contains(&i)).count();
            let feasible = outcomes.iter().filter(|o| o.1[i]).count();
            let spreads = (0..objectives)
                .map(|j| {
                    let mut v: Vec<f64> = outcomes.iter().map(|o| o.0[i][j]).collect();
                    Spread::of(&mut v)
                })
                .collect();
            RobustCushion {
                p_best: best as f64 / n,
                p_top3: top3 as f64 / n,
                p_feasible: feasible as f64 / n,
                objectives: spreads,
            }
        })
        .collect();
    Ok(RobustStudy {
        spec: *spec,
        cushions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncertainty_parses_percentages_and_refuses_the_rest() {
        let u = Uncertainty::parse("occupant=15%,cushion=10%").unwrap();
        assert_eq!((u.occupant, u.cushion, u.chair), (0.15, 0.1, 0.0));
        let u = Uncertainty::parse(" chair = 5 % , occupant=0%").unwrap();
        assert_eq!((u.occupant, u.cushion, u.chair), (0.0, 0.0, 0.05));
        for bad in [
            "occupant=15",
            "occupant=-1%",
            "occupant=101%",
            "occupant=x%",
            "body=5%",
            "occupant=1%,occupant=2%",
            "occupant",
            "",
            "occupant=nan%",
        ] {
            let e = Uncertainty::parse(bad).unwrap_err();
            assert_eq!(e.location.unwrap().input, Some(Input::Uncertainty), "{bad}");
        }
        assert!(Uncertainty::parse("occupant=100%").is_ok());
    }

    #[test]
    fn log_normal_factors_have_median_one_and_the_relative_sd_asked_for() {
        let n = 200_000;
        let s = 0.3;
        let mut g = Normals::new(7, 3);
        let mut f: Vec<f64> = (0..n).map(|_| g.factor(s)).collect();
        let mean = f.iter().sum::<f64>() / n as f64;
        let sd = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        f.sort_by(f64::total_cmp);
        let median = percentile(&f, 0.5);
        // Standard errors at n = 2e5: median ~0.002, relative sd ~0.002.
        assert!((median - 1.0).abs() < 0.01, "median {median}");
        assert!((sd / mean - s).abs() < 0.01, "relative sd {}", sd / mean);
        assert!((mean - (Uncertainty::sigma_ln(s).powi(2) / 2.0).exp()).abs() < 0.01);
        // Zero spread multiplies by exactly 1.
        assert!((0..100).all(|_| g.factor(0.0) == 1.0));
    }

    #[test]
    fn streams_differ_and_repeat() {
        let a: Vec<f64> = {
            let mut g = Normals::new(1, 0);
            (0..8).map(|_| g.next()).collect()
        };
        let b: Vec<f64> = {
            let mut g = Normals::new(1, 0);
            (0..8).map(|_| g.next()).collect()
        };
        let c: Vec<f64> = {
            let mut g = Normals::new(1, 1);
            (0..8).map(|_| g.next()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn percentiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        // numpy.percentile([1,2,3,4,10], [10, 50, 90]) = [1.4, 3.0, 7.6]
        assert!((percentile(&v, 0.1) - 1.4).abs() < 1e-12);
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert!((percentile(&v, 0.9) - 7.6).abs() < 1e-12);
        assert_eq!(percentile(&[5.0], 0.9), 5.0);
    }
}
