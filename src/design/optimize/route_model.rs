//! Route objectives searched on an interpolant of the route's metrics, every returned design
//! simulated.
//!
//! A route objective costs one simulation of the whole route per design (the lock-step kernel of
//! [`crate::objective::route`]), while the searches ([`super::grid`], [`super::nelder_mead`],
//! [`super::slp`], [`super::front`]) take thousands of designs. The route's exposure is smooth in
//! the cushion: the response is linear in the ground and the cushion a rank-one change of K and
//! C, so every sample of the weighted acceleration is a smooth function of (k2, c2), and so are
//! its r.m.s. a_w and its VDV (powers of integrals of it); the MTVV, a running maximum, is
//! continuous with kinks where the window of the maximum moves. [`Problem::solve`] therefore
//!
//! 1. simulates the route (in lock-step batches, in parallel) at the tensor Chebyshev–Lobatto
//!    nodes of the normalised box, N + 1 per side, and interpolates ln a_w, ln VDV and ln MTVV of
//!    every DOF the objectives read (barycentric form, which is exact at the nodes and converges
//!    geometrically for functions analytic in the box);
//! 2. runs the unchanged search (grid, local searches, front) with the route's metrics read off
//!    the interpolant and every other objective (the spectral ones, the static sag) computed as
//!    always;
//! 3. simulates every design the search returns (the optimum, each point of the front) in one
//!    batch, and compares: when an interpolated route objective differs from its simulation by
//!    more than [`RouteModelOptions::tolerance`] of its scale (the front's range of it for a
//!    minimised objective of a front, its value for a single optimum, the limit for a
//!    constraint), N is doubled (the nodes nest, so every simulation is kept) and the search
//!    runs again, up to [`RouteModelOptions::max_intervals`].
//!
//! The cushion's peak compression (for the margin against bottoming out) is a maximum over the
//! route's events, so it has kinks where the event of the maximum changes, and its interpolant
//! converges only as 1/N (on the example route: 0.046, 0.021, 0.011 mm at N = 8, 16, 32, against
//! 2e-4, 1e-6, 4e-10 relative for the VDV). The interpolant therefore reads it pessimistically:
//! it adds its own error estimate, the largest difference at the nodes of N intervals between the
//! simulation and the interpolant of N/2 (nested nodes, so no extra simulation; for a 1/N
//! convergence about twice the error of N). A design found on the interpolant then meets a
//! margin limit when simulated, keeping at most the allowance more margin than the limit asks
//! (the interpolant is refined while the allowance exceeds five resolutions, the ±0.5 mm of a
//! thickness measured to the millimetre); its margin is judged against
//! [`RouteModelOptions::length_resolution_m`] as well as the relative tolerance, and an optimum
//! that the simulation shows to break a limit the interpolant said it met refines the
//! interpolant as a large difference does.
//!
//! The designs returned carry their simulated values only; a front point the simulation shows to
//! be dominated or infeasible is dropped. The evaluation count of an [`super::Outcome`] counts
//! the designs simulated (one whose result a search of the same study on the same model kept,
//! [`crate::objective::route::RouteSweep::evaluate_many_kept`], counts too); the interpolant's
//! readings are not counted.

use super::problem::{Design, Problem, RouteStandIn};
use crate::exposure::metrics::Metrics;
use crate::objective::route::{RouteValues, LANES};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Tuning of the interpolated route search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteModelOptions {
    /// Search on the interpolant when an objective is measured over a route (else every design
    /// the search tries is simulated).
    pub enabled: bool,
    /// Chebyshev intervals per side of the first interpolant (N; N + 1 nodes a side).
    pub first_intervals: usize,
    /// The most intervals per side before the search stops refining (a power of two times
    /// `first_intervals`).
    pub max_intervals: usize,
    /// Largest accepted difference between an interpolated and a simulated route objective at
    /// a returned design, relative to its scale (module docs).
    pub tolerance: f64,
    /// The difference in a length (the margin against bottoming out, m) accepted whatever its
    /// relative size: a catalogue's thickness is measured with a ruler on the unloaded cushion
    /// to the millimetre, so a margin is known to ±0.5 mm at best, and 0.1 mm is a fifth of it.
    pub length_resolution_m: f64,
}

impl Default for RouteModelOptions {
    fn default() -> Self {
        RouteModelOptions {
            enabled: true,
            first_intervals: 8,
            max_intervals: 32,
            tolerance: 1e-3,
            length_resolution_m: 1e-4,
        }
    }
}

/// The finest level whose nodes are keyed: node j of N intervals is key j·(KEYS/N).
const KEYS: usize = 1 << 12;

/// The normalised coordinate of node `key` (of [`KEYS`]): the same bits at every level.
fn node_u(key: usize) -> f64 {
    (1.0 - (PI * key as f64 / KEYS as f64).cos()) / 2.0
}

/// An interpolant of the route's metrics over the normalised box (module docs).
#[derive(Debug, Clone)]
pub(crate) struct RouteModel {
    /// The node coordinates on either axis, N + 1.
    nodes: Vec<f64>,
    /// Barycentric weights of the Chebyshev–Lobatto nodes: (−1)^j, halved at the ends.
    weights: Vec<f64>,
    /// Per (DOF, metric) field, ln of the metric at node (i, j), at `i·(N + 1) + j`; then,
    /// when the route tracks it, ln of the cushion's peak compression (positive: at least the
    /// static sag).
    table: Vec<Vec<f64>>,
    /// The values of the first node: what is not interpolated (duration, DOFs, trips) is taken
    /// from it.
    template: RouteValues,
    /// Added to the interpolated peak compression, m: the estimate of its error (module docs);
    /// zero when the route does not track it.
    compression_allowance_m: f64,
}

/// The three interpolated metrics of one DOF.
fn fields(m: &Metrics) -> [f64; 3] {
    [m.a_w_m_s2, m.vdv_m_s175, m.mtvv_m_s2]
}

/// The barycentric weights of the N + 1 Chebyshev–Lobatto nodes: (−1)^j, halved at the ends.
fn lobatto_weights(n: usize) -> Vec<f64> {
    (0..=n)
        .map(|j| {
            let w = if j % 2 == 0 { 1.0 } else { -1.0 };
            if j == 0 || j == n {
                w / 2.0
            } else {
                w
            }
        })
        .collect()
}

/// The barycentric basis at x of the nodes with their weights (exactly one at a node).
fn basis(nodes: &[f64], weights: &[f64], x: f64) -> Vec<f64> {
    if let Some(j) = nodes.iter().position(|&n| n == x) {
        let mut b = vec![0.0; nodes.len()];
        b[j] = 1.0;
        return b;
    }
    let mut b: Vec<f64> = nodes
        .iter()
        .zip(weights)
        .map(|(n, w)| w / (x - n))
        .collect();
    let s: f64 = b.iter().sum();
    for v in &mut b {
        *v /= s;
    }
    b
}

/// Σ bx_i by_j table[i·side + j]: a tensor reading of a table of `side` × `side` nodes.
fn tensor_read(table: &[f64], bx: &[f64], by: &[f64]) -> f64 {
    let side = by.len();
    let mut s = 0.0;
    for (i, x) in bx.iter().enumerate() {
        if *x == 0.0 {
            continue;
        }
        let row = &table[i * side..(i + 1) * side];
        s += x * row.iter().zip(by).map(|(t, y)| t * y).sum::<f64>();
    }
    s
}

/// The error estimate of an interpolant of N intervals from its own nodes: the largest
/// difference, at the nodes the interpolant of N/2 does not use, between exp of the table (ln
/// values at the (N + 1)² nodes, row-major) and that coarser interpolant's reading (module docs).
/// Zero for N < 2 (no coarser interpolant).
fn coarse_error(table: &[f64], nodes: &[f64]) -> f64 {
    let n = nodes.len() - 1;
    if n < 2 || n % 2 != 0 {
        return 0.0;
    }
    let side = n + 1;
    let coarse_nodes: Vec<f64> = nodes.iter().step_by(2).copied().collect();
    let coarse_weights = lobatto_weights(n / 2);
    let coarse: Vec<f64> = (0..side)
        .step_by(2)
        .flat_map(|i| (0..side).step_by(2).map(move |j| table[i * side + j]))
        .collect();
    let bases: Vec<Vec<f64>> = nodes
        .iter()
        .map(|&x| basis(&coarse_nodes, &coarse_weights, x))
        .collect();
    let mut worst = 0.0f64;
    for i in 0..side {
        for j in 0..side {
            if i % 2 == 0 && j % 2 == 0 {
                continue;
            }
            let read = tensor_read(&coarse, &bases[i], &bases[j]).exp();
            worst = worst.max((read - table[i * side + j].exp()).abs());
        }
    }
    worst
}

impl RouteModel {
    fn basis(&self, x: f64) -> Vec<f64> {
        basis(&self.nodes, &self.weights, x)
    }
}

impl RouteStandIn for RouteModel {
    fn compression_allowance_m(&self) -> f64 {
        self.compression_allowance_m
    }

    /// The interpolated route values at normalised coordinates u.
    fn values(&self, u: [f64; 2]) -> RouteValues {
        let (bx, by) = (
            self.basis(u[0].clamp(0.0, 1.0)),
            self.basis(u[1].clamp(0.0, 1.0)),
        );
        let read = |table: &[f64]| -> f64 { tensor_read(table, &bx, &by).exp() };
        let mut out = self.template.clone();
        if out.peak_compression_m.is_some() {
            out.peak_compression_m =
                Some(read(&self.table[3 * out.metrics.len()]) + self.compression_allowance_m);
        }
        for (d, m) in out.metrics.iter_mut().enumerate() {
            let mut f = [0.0f64; 3];
            for (which, v) in f.iter_mut().enumerate() {
                *v = read(&self.table[3 * d + which]);
            }
            m.a_w_m_s2 = f[0];
            m.vdv_m_s175 = f[1];
            m.mtvv_m_s2 = f[2];
        }
        out
    }
}

impl Problem<'_> {
    /// Whether this problem's searches run on the interpolated route (module docs).
    pub(crate) fn models_route(&self, options: &RouteModelOptions) -> bool {
        options.enabled && self.evaluator.route.is_some()
    }

    /// Simulates the designs at normalised coordinates `us` (every objective, the route in
    /// lock-step batches of [`LANES`], in parallel): their designs and route values. A design
    /// whose response cannot be computed gets infinite values, as in [`Problem::evaluate`].
    pub(crate) fn simulate_many(&self, us: &[[f64; 2]]) -> Vec<(Design, Option<RouteValues>)> {
        self.count_evaluations(us.len());
        let sweep = self
            .evaluator
            .route
            .as_ref()
            .expect("only a problem with a route simulates it");
        let out: Vec<(Design, Option<RouteValues>)> = us
            .par_chunks(LANES)
            .flat_map_iter(|chunk| {
                let cushions: Vec<(f64, f64)> =
                    chunk.iter().map(|&u| self.bounds.design(u)).collect();
                let routes: Vec<Option<RouteValues>> = match sweep.evaluate_many_kept(&cushions) {
                    Ok(r) => r.into_iter().map(Some).collect(),
                    Err(_) => cushions
                        .iter()
                        .map(|&(k, c)| sweep.evaluate(k, c).ok())
                        .collect(),
                };
                let done: Vec<(Design, Option<RouteValues>)> = cushions
                    .iter()
                    .zip(routes)
                    .map(|(&(k, c), r)| {
                        let values = r
                            .as_ref()
                            .and_then(|r| self.evaluator.evaluate_on_route(k, c, r).ok())
                            .unwrap_or_else(|| {
                                vec![f64::INFINITY; self.evaluator.objectives.len()]
                            });
                        (
                            Design {
                                stiffness_n_per_m: k,
                                damping_n_s_per_m: c,
                                values,
                            },
                            r,
                        )
                    })
                    .collect();
                self.progress_step(done.len());
                done
            })
            .collect();
        self.simulated
            .lock()
            .expect("no search panicked")
            .designs
            .extend(out.iter().map(|(d, _)| d.clone()));
        out
    }

    /// Builds the interpolant of `intervals` intervals a side, simulating the nodes not yet
    /// simulated, and installs it (the searches' evaluations then read it). None when a node's
    /// route cannot be simulated (the search then simulates every design).
    pub(crate) fn install_route_model(&self, intervals: usize) -> Option<()> {
        let n = intervals.clamp(1, KEYS);
        let step = KEYS / n;
        let keys: Vec<(usize, usize)> = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| (i * step, j * step)))
            .collect();
        let missing: Vec<(usize, usize)> = {
            let s = self.simulated.lock().expect("no search panicked");
            keys.iter()
                .copied()
                .filter(|k| !s.nodes.contains_key(k))
                .collect()
        };
        let us: Vec<[f64; 2]> = missing
            .iter()
            .map(|&(a, b)| [node_u(a), node_u(b)])
            .collect();
        let fresh = self.simulate_many(&us);
        let mut s = self.simulated.lock().expect("no search panicked");
        for (k, (_, r)) in missing.into_iter().zip(fresh) {
            s.nodes.insert(k, r?);
        }
        let template = s.nodes[&keys[0]].clone();
        let per_dof = template.metrics.len();
        let tracked = usize::from(template.peak_compression_m.is_some());
        let mut table = vec![Vec::with_capacity(keys.len()); 3 * per_dof + tracked];
        for k in &keys {
            let r = &s.nodes[k];
            let compression = r.peak_compression_m.filter(|_| tracked == 1);
            let values = r
                .metrics
                .iter()
                .flat_map(|m| fields(m).into_iter())
                .chain(compression);
            for (field, v) in values.enumerate() {
                if !(v.is_finite() && v > 0.0) {
                    return None;
                }
                table[field].push(v.ln());
            }
        }
        let nodes: Vec<f64> = (0..=n).map(|j| node_u(j * step)).collect();
        let compression_allowance_m = if tracked == 1 {
            coarse_error(&table[3 * per_dof], &nodes)
        } else {
            0.0
        };
        *self.route_model.write().expect("no search panicked") =
            Some(std::sync::Arc::new(RouteModel {
                weights: lobatto_weights(n),
                nodes,
                table,
                template,
                compression_allowance_m,
            }));
        Some(())
    }

    /// Removes the interpolant: evaluations simulate again.
    pub(crate) fn remove_route_model(&self) {
        *self.route_model.write().expect("no search panicked") = None;
    }

    /// Whether the searches currently read the interpolant.
    pub(crate) fn reads_route_model(&self) -> bool {
        self.route_model
            .read()
            .expect("no search panicked")
            .is_some()
    }

    /// The designs simulated: each of `designs` (found on the interpolant) simulated, in order.
    pub(crate) fn simulate_designs(&self, designs: &[Design]) -> Vec<Design> {
        let us: Vec<[f64; 2]> = designs
            .iter()
            .map(|d| {
                let u = self
                    .bounds
                    .coordinates(d.stiffness_n_per_m, d.damping_n_s_per_m);
                [u[0].clamp(0.0, 1.0), u[1].clamp(0.0, 1.0)]
            })
            .collect();
        // Each at the cushion its coordinates give (within an ulp or two of the one found), so
        // that the values returned are exactly that cushion's.
        self.simulate_many(&us)
            .into_iter()
            .map(|(d, _)| d)
            .collect()
    }

    /// The largest difference between `modelled` and `simulated` values (the same designs) over
    /// the objectives that read the route, each as a multiple of the difference accepted (at
    /// most 1 passes): `options.tolerance` of its scale (module docs), or for the margin against
    /// bottoming out the larger of that and `options.length_resolution_m`. The margin read off
    /// the interpolant gets its allowance back (the interpolant itself is compared), and the
    /// allowance counts on its own against five resolutions (module docs).
    pub(crate) fn route_model_error(
        &self,
        modelled: &[Design],
        simulated: &[Design],
        options: &RouteModelOptions,
    ) -> f64 {
        let minimised = &self.minimise;
        let several = minimised.len() > 1;
        let allowance_m = self
            .route_model
            .read()
            .expect("no search panicked")
            .as_ref()
            .map_or(0.0, |m| m.compression_allowance_m());
        let mut worst = 0.0f64;
        for (j, o) in self.evaluator.objectives.iter().enumerate() {
            if !o.reads_route() {
                continue;
            }
            let (lo, hi) = simulated
                .iter()
                .map(|d| d.values[j])
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
            let limit = self
                .constraints
                .iter()
                .filter(|c| c.objective == j)
                .map(|c| c.limit.abs())
                .fold(f64::INFINITY, f64::min);
            let (shift, floor) = if o.reads_bottoming() {
                // The allowance makes the design found keep more margin than the limit asks:
                // no more than the thickness's own uncertainty (five resolutions, ±0.5 mm).
                worst = worst.max(allowance_m / (5.0 * options.length_resolution_m));
                (allowance_m, options.length_resolution_m)
            } else {
                (0.0, 0.0)
            };
            for (m, s) in modelled.iter().zip(simulated) {
                let (a, b) = (m.values[j] + shift, s.values[j]);
                if !(a.is_finite() && b.is_finite()) {
                    worst = f64::INFINITY;
                    continue;
                }
                let mut scale = if several && minimised.contains(&j) && hi > lo {
                    hi - lo
                } else {
                    b.abs()
                };
                if limit.is_finite() {
                    scale = scale.min(limit);
                }
                let accepted = (options.tolerance * scale).max(floor).max(1e-300);
                worst = worst.max((a - b).abs() / accepted);
            }
        }
        worst
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The (N + 1)² table of ln f at the nodes of N intervals (row-major), and the nodes.
    fn table(n: usize, f: impl Fn(f64, f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let nodes: Vec<f64> = (0..=n).map(|j| node_u(j * (KEYS / n))).collect();
        let t = nodes
            .iter()
            .flat_map(|&x| nodes.iter().map(move |&y| (x, y)))
            .map(|(x, y)| f(x, y).ln())
            .collect();
        (t, nodes)
    }

    #[test]
    fn the_estimate_vanishes_where_the_coarser_interpolant_is_exact() {
        // ln f a polynomial of degree 4 a side: the interpolant of 4 intervals reproduces it.
        let f = |x: f64, y: f64| (0.3 + x - 2.0 * x * x * y + x.powi(4) * y.powi(3)).exp();
        let (t, nodes) = table(8, f);
        let e = coarse_error(&t, &nodes);
        assert!(e < 1e-13, "{e}");
        // One interval a side has no coarser interpolant.
        let (t, nodes) = table(1, f);
        assert_eq!(coarse_error(&t, &nodes), 0.0);
    }

    #[test]
    fn the_estimate_bounds_the_error_of_a_kinked_maximum() {
        // A maximum over two events whose kink crosses the box, like a peak compression.
        let f = |x: f64, y: f64| 0.02 + 0.01 * (x - 0.37).abs() + 0.004 * y * y;
        for n in [8, 16, 32] {
            let (t, nodes) = table(n, f);
            let estimate = coarse_error(&t, &nodes);
            let w = lobatto_weights(n);
            let mut worst = 0.0f64;
            for i in 0..=200 {
                for j in 0..=200 {
                    let (x, y) = (i as f64 / 200.0, j as f64 / 200.0);
                    let read = tensor_read(&t, &basis(&nodes, &w, x), &basis(&nodes, &w, y));
                    worst = worst.max((read.exp() - f(x, y)).abs());
                }
            }
            assert!(
                worst > 0.0 && estimate >= worst,
                "N {n}: {estimate} < {worst}"
            );
            // Not wildly pessimistic either: within a factor 6 (about 2 for a 1/N convergence).
            assert!(estimate < 6.0 * worst, "N {n}: {estimate} against {worst}");
        }
    }
}
