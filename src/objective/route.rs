//! The route objectives' engine: ISO 2631-1 exposure of the seat and the head over a client's
//! route, for many cushions of one model.
//!
//! [`RouteSweep::new`] does, once for every cushion, what `simulate` does before it integrates:
//! it realises the route's profile (the same seed for every cushion), lays the chair's ground
//! links on it with their wheels' envelopes, and samples the ground under each link at one rate.
//! Links that see the same ground (every link without wheels) are merged into one input. It also
//! weights each distinct ground signal with ISO 2631-1 Wk (the pre-warped bilinear sections of
//! [`crate::exposure::filter`] at the route's rate, cascaded): `v = W u`, shared by every cushion.
//! For each cushion, [`RouteSweep::evaluate_many`] then
//!
//! 1. changes the cushion of the time-domain system (the rank-one change of K and C) and
//!    discretises it exactly for the first-order hold ([`TimeIntegrator`], whose modal map is
//!    checked against the matrix exponential when it is built);
//! 2. runs the diagonal modal recurrences over the **weighted** ground `v` and forms the seat and
//!    head outputs at each sample: these are the Wk-weighted accelerations. The modal map G and the
//!    digital Wk are linear time-invariant stages of a chain from the ground, and with zero initial
//!    state `W (G u) = G (W u)` exactly (for several ground signals, Σ_g G_g W u_g): the same
//!    discrete-time system, so nothing is re-discretised and no partial fractions over the
//!    system's and the weighting's poles are formed. Zero state holds because every ground signal
//!    starts at 0 (the path starts at height 0 and is level before it); where one did not, the
//!    reference below would be used. Each mode is kept in the shifted state
//!    `f = η − next·v` (η the modal coordinate, `next` its coefficient of the next input sample),
//!    `f_{k+1} = e^{λh} f_k + (e^{λh}·next + now) v_k`, so it takes one input term a sample and the
//!    output gains a direct term `Σ_r o_r next_r · v_k`;
//! 3. accumulates a_w, the running r.m.s. and MTVV, VDV and the peak sample by sample
//!    ([`LaneAccumulator`], the same arithmetic as [`crate::exposure::metrics::metrics`]),
//!    so nothing of the length of the route is stored per cushion.
//!
//! [`LANES`] cushions run in lock-step: their coefficients and states are laid out across the
//! lanes (`[f64; LANES]`) so the compiler vectorises the lanes (SSE2 at the baseline; an AVX2
//! build of the same function is chosen at run time where the CPU has it: without FMA it changes
//! the vector width only, not the operations or their order, so both give the same bits). A
//! lane runs its own cushion's operations in the same order whichever cushions share the batch
//! (a cushion with fewer real modes keeps zero coefficients in the slots it lacks, which add
//! exact zeros), so a cushion's values are the same to the bit alone or in any batch, at any
//! thread count.
//!
//! The result is what `simulate` followed by the exposure evaluation of its seat and head
//! accelerations gives, without removing the record's mean (a simulation from rest has no sensor
//! offset; the mean of a simulated acceleration is the velocity change over the trip divided by its
//! duration, about zero). [`RouteSweep::evaluate_reference`] computes it that way — the integrator's
//! own run, then the cascaded sections, then [`crate::exposure::metrics::metrics`] — and the tests
//! hold the lock-step kernel to it within 1e-9. Where the fast path does not apply (a model whose
//! modal map disagrees with the matrix exponential, an output on a ground link, a ground that
//! does not start at 0) the reference is used.
//!
//! **Sample rate.** The largest of `simulate`'s default rates over the segments (each at its speed
//! and with its shortest feature; [`crate::load::course::sample_rate_rules`]), and at least the
//! weighting filters' internal rate ([`MIN_INTERNAL_RATE_HZ`]), so the sections run at the route's
//! own rate without interpolation. For the 0.5–80 Hz band that is 2000 Hz, as in `simulate`.

use crate::error::{Error, InputError, Location, Result};
use crate::exposure::filter::{ChannelWeighting, WeightingFilter, MIN_INTERNAL_RATE_HZ};
use crate::exposure::metrics::{metrics, LaneAccumulator, Metrics};
use crate::exposure::BAND_EDGE_FRACTION;
use crate::load::course::{Course, WheelLayout};
use crate::load::route::Route;
use crate::model::system::System;
use crate::model::Model;
use crate::response::time::{GroundMotion, InitialState, ModalRecurrences, TimeIntegrator};
use crate::response::Quantity;
use crate::work::MAX_SAMPLES;
use num_complex::Complex64;

/// Cushions run in lock-step by [`RouteSweep::evaluate_many`] (the lanes of its kernel).
pub const LANES: usize = 4;

/// Exposure at each output DOF of one cushion over the route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteValues {
    /// The DOFs, in the sweep's order.
    pub dofs: Vec<usize>,
    /// The metrics of the Wk-weighted acceleration of each DOF over one trip.
    pub metrics: Vec<Metrics>,
    /// Trips a day.
    pub trips_per_day: f64,
    /// The cushion's largest compression over one trip (static sag plus dynamic travel,
    /// [`crate::response::time::CushionCompression`]), m, when the sweep tracks it
    /// ([`RouteSweep::tracking_compression`]).
    pub peak_compression_m: Option<f64>,
}

impl RouteValues {
    /// The metrics at a DOF the sweep tracks.
    pub fn of(&self, dof: usize) -> &Metrics {
        let k = self
            .dofs
            .iter()
            .position(|&d| d == dof)
            .expect("the evaluator tracks every DOF its route objectives ask for");
        &self.metrics[k]
    }

    /// A(8) (m/s²) at a DOF for the trips of a day: a_w·(trips·T / 8 h)^½ (ISO 2631-1 eq. B.1's
    /// energy equivalence; k = 1 for z).
    pub fn a8_m_s2(&self, dof: usize) -> f64 {
        let m = self.of(dof);
        m.a_w_m_s2
            * (self.trips_per_day * m.duration_s / crate::exposure::daily::EIGHT_HOURS_S).sqrt()
    }

    /// The day's VDV (m/s^1.75) at a DOF: the trip's VDV times trips^¼ (doses add as a⁴).
    pub fn daily_vdv_m_s175(&self, dof: usize) -> f64 {
        self.of(dof).vdv_m_s175 * self.trips_per_day.powf(0.25)
    }
}

/// The shared part of a route evaluation (see the module documentation).
#[derive(Debug, Clone)]
pub struct RouteSweep {
    /// The route.
    pub route: Route,
    /// The sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Samples over the trip.
    pub samples: usize,
    /// The DOFs whose exposure is computed.
    pub dofs: Vec<usize>,
    /// Whether the cushion's peak compression is computed too.
    pub compression: bool,
    /// The time-domain system with the model's own cushion (no wheelbase delays: the wheels
    /// meet the profile through their envelopes).
    system: System,
    /// The realised ground, shared by the sweeps of one route and geometry.
    ground: std::sync::Arc<Ground>,
    /// This model's kept results on the ground ([`RouteSweep::evaluate_many_kept`]).
    kept: Kept,
    /// The signal under each ground input of the system.
    group_of: Vec<usize>,
    /// Wk at the route's rate, cascaded (the reference, and the weighted ground).
    filter: WeightingFilter,
}

impl RouteSweep {
    /// Realises `route` for `model` with the time band `band_hz` (the objectives' band) and
    /// prepares the exposure of the DOFs `dofs`.
    pub fn new(model: &Model, route: &Route, band_hz: (f64, f64), dofs: &[usize]) -> Result<Self> {
        Self::tracking_compression(model, route, band_hz, dofs, false)
    }

    /// [`RouteSweep::new`], also computing each cushion's peak compression over the trip when
    /// `compression` ([`RouteValues::peak_compression_m`]: the integrator's own run of the
    /// cushion's ends, [`TimeIntegrator::cushion_compression`], the rule `simulate` uses).
    pub fn tracking_compression(
        model: &Model,
        route: &Route,
        band_hz: (f64, f64),
        dofs: &[usize],
        compression: bool,
    ) -> Result<Self> {
        let course = Course::of_route(route);
        let rate = route_rate_hz(&course, band_hz.1);
        let system = System::assemble(model);
        let layout = WheelLayout::of(model, &system);
        let key = GroundKey {
            route: route.clone(),
            band_hz,
            lead_m: layout.lead_m,
            geometry: layout.geometry(),
        };
        let ground = cached_ground(key, || realise(route, &course, band_hz, rate, &layout))?;
        let filter = WeightingFilter::design(ChannelWeighting::Wk, rate, BAND_EDGE_FRACTION * rate);
        debug_assert!(filter.interpolator.is_none());
        let kept = {
            let key = format!("{model:?} {dofs:?} {compression}");
            let mut all = ground.kept.lock().unwrap_or_else(|e| e.into_inner());
            match all.iter().find(|(k, _)| *k == key) {
                Some((_, kept)) => kept.clone(),
                None => {
                    let kept = Kept::default();
                    all.push((key, kept.clone()));
                    kept
                }
            }
        };
        Ok(RouteSweep {
            kept,
            route: route.clone(),
            sample_rate_hz: rate,
            samples: ground.samples,
            dofs: dofs.to_vec(),
            compression,
            system,
            group_of: ground.group_of.clone(),
            filter,
            ground,
        })
    }

    /// The trip's duration, s.
    pub fn duration_s(&self) -> f64 {
        self.samples as f64 / self.sample_rate_hz
    }

    /// The ground under each ground input of the model, m, at every sample.
    pub fn ground(&self) -> Vec<&[f64]> {
        self.group_of
            .iter()
            .map(|&g| self.ground.signals[g].as_slice())
            .collect()
    }

    /// The exposure of the sweep's DOFs for a cushion of this stiffness and damping: the fast
    /// path where it applies, else the reference. The same values, to the bit, as
    /// [`RouteSweep::evaluate_many`] gives this cushion in any batch.
    pub fn evaluate(&self, stiffness_n_per_m: f64, damping_n_s_per_m: f64) -> Result<RouteValues> {
        let mut v = self.evaluate_many(&[(stiffness_n_per_m, damping_n_s_per_m)])?;
        Ok(v.remove(0))
    }

    /// [`RouteSweep::evaluate`] of several cushions `(stiffness N/m, damping N·s/m)`, in order:
    /// those on the fast path run [`LANES`] at a time in lock-step over the shared samples.
    /// Each lane does its own cushion's arithmetic in the same order whichever cushions share
    /// the other lanes (an unused lane or mode slot adds exact zeros), so every cushion's values
    /// are the same to the bit in any batch, alone or not, at any thread count (tested).
    pub fn evaluate_many(&self, cushions: &[(f64, f64)]) -> Result<Vec<RouteValues>> {
        let mut out: Vec<Option<Vec<Metrics>>> = vec![None; cushions.len()];
        let mut peaks: Vec<Option<f64>> = vec![None; cushions.len()];
        let mut fast: Vec<(usize, ModalRecurrences)> = Vec::new();
        for (i, &(k, c)) in cushions.iter().enumerate() {
            let integrator = self.integrator(k, c)?;
            peaks[i] = self.peak_compression(&integrator)?;
            match integrator.modal_recurrences(&self.dofs, Quantity::Acceleration) {
                Some(rec) if self.ground.weighted.is_some() => fast.push((i, rec)),
                _ => out[i] = Some(self.reference_metrics(&integrator)?),
            }
        }
        for chunk in fast.chunks(LANES) {
            let recs: Vec<&ModalRecurrences> = chunk.iter().map(|(_, r)| r).collect();
            let metrics = if recs.len() == 1 {
                self.run_lanes::<1>(&recs)
            } else {
                self.run_lanes::<LANES>(&recs)
            };
            for ((i, _), m) in chunk.iter().zip(metrics) {
                out[*i] = Some(m);
            }
        }
        out.into_iter()
            .zip(peaks)
            .map(|(m, p)| self.values(m.expect("every cushion is evaluated on one path"), p))
            .collect()
    }

    /// [`RouteSweep::evaluate_many`], reusing the results of the cushions already evaluated so
    /// by any sweep of the same model on the same ground (the searches of one study: a report's
    /// optimum and front simulate the same designs). The values are the same to the bit as
    /// [`RouteSweep::evaluate_many`]'s, which do not depend on the batch.
    pub fn evaluate_many_kept(&self, cushions: &[(f64, f64)]) -> Result<Vec<RouteValues>> {
        let key = |&(k, c): &(f64, f64)| (k.to_bits(), c.to_bits());
        let mut out: Vec<Option<(Vec<Metrics>, Option<f64>)>> = {
            let kept = self.kept.lock().unwrap_or_else(|e| e.into_inner());
            cushions
                .iter()
                .map(|x| kept.get(&key(x)).cloned())
                .collect()
        };
        let todo: Vec<(f64, f64)> = cushions
            .iter()
            .zip(&out)
            .filter(|(_, o)| o.is_none())
            .map(|(x, _)| *x)
            .collect();
        if !todo.is_empty() {
            let fresh = self.evaluate_many(&todo)?;
            let mut kept = self.kept.lock().unwrap_or_else(|e| e.into_inner());
            let mut fresh = todo.iter().zip(fresh);
            for slot in out.iter_mut().filter(|o| o.is_none()) {
                let (x, v) = fresh.next().expect("one result per cushion to do");
                if kept.len() < KEPT_CUSHIONS {
                    kept.insert(key(x), (v.metrics.clone(), v.peak_compression_m));
                }
                *slot = Some((v.metrics, v.peak_compression_m));
            }
        }
        out.into_iter()
            .map(|m| {
                let (m, p) = m.expect("every cushion is kept or evaluated");
                self.values(m, p)
            })
            .collect()
    }

    /// The same by the reference route: the integrator's own run, the cascaded sections, and
    /// [`crate::exposure::metrics::metrics`] of the stored weighted signals.
    pub fn evaluate_reference(
        &self,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    ) -> Result<RouteValues> {
        let integrator = self.integrator(stiffness_n_per_m, damping_n_s_per_m)?;
        let metrics = self.reference_metrics(&integrator)?;
        let peak = self.peak_compression(&integrator)?;
        self.values(metrics, peak)
    }

    /// The route's time integrator with the cushion (k2, c2) in place of the model's.
    fn integrator(&self, stiffness_n_per_m: f64, damping_n_s_per_m: f64) -> Result<TimeIntegrator> {
        let system = self
            .system
            .with_cushion(stiffness_n_per_m, damping_n_s_per_m);
        TimeIntegrator::new(&system, 1.0 / self.sample_rate_hz)
    }

    /// The route's ground under each ground link, from rest.
    fn motion(&self) -> GroundMotion<'_> {
        GroundMotion {
            samples: self
                .group_of
                .iter()
                .map(|&g| self.ground.signals[g].as_slice())
                .collect(),
            before_m: None,
        }
    }

    /// The cushion's peak compression over the trip, when the sweep tracks it.
    fn peak_compression(&self, integrator: &TimeIntegrator) -> Result<Option<f64>> {
        if !self.compression {
            return Ok(None);
        }
        let motion = self.motion();
        let c = integrator.cushion_compression(&InitialState::rest(self.system.dofs()), &motion)?;
        let peak = c.peak().1;
        if !peak.is_finite() {
            return Err(Error::Numerical(
                "the cushion's compression over the route is not finite".into(),
            ));
        }
        Ok(Some(peak))
    }

    fn values(
        &self,
        metrics: Vec<Metrics>,
        peak_compression_m: Option<f64>,
    ) -> Result<RouteValues> {
        for m in &metrics {
            if !(m.a_w_m_s2.is_finite() && m.vdv_m_s175.is_finite() && m.mtvv_m_s2.is_finite()) {
                return Err(Error::Numerical(
                    "the route's weighted acceleration is not finite".into(),
                ));
            }
        }
        Ok(RouteValues {
            dofs: self.dofs.clone(),
            metrics,
            trips_per_day: self.route.trips_per_day,
            peak_compression_m,
        })
    }

    fn reference_metrics(&self, integrator: &TimeIntegrator) -> Result<Vec<Metrics>> {
        let motion = self.motion();
        let accelerations = integrator.run(
            &InitialState::rest(self.system.dofs()),
            &motion,
            &self.dofs,
            Quantity::Acceleration,
        )?;
        Ok(accelerations
            .into_iter()
            .map(|a| metrics(&self.filter.apply(&a), self.sample_rate_hz))
            .collect())
    }

    /// The lock-step kernel for up to `L` cushions (module documentation): the modal recurrences
    /// of each cushion driven by the Wk-weighted ground, in the shifted state f = η − next·v so
    /// that each mode takes one input term a sample, the outputs as sums over the modes, and the
    /// metrics. Dispatches to an AVX2 build of the same code where [`crate::simd::avx2`]
    /// allows it (the same bits as the baseline build: tests/suite/simd.rs).
    fn run_lanes<const L: usize>(&self, recs: &[&ModalRecurrences]) -> Vec<Vec<Metrics>> {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2() {
            // SAFETY: `simd::avx2` is true only where the CPU supports AVX2.
            return unsafe { self.run_lanes_avx2::<L>(recs) };
        }
        self.run_lanes_body::<L>(recs)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_lanes_avx2<const L: usize>(&self, recs: &[&ModalRecurrences]) -> Vec<Vec<Metrics>> {
        self.run_lanes_body::<L>(recs)
    }

    #[inline(always)]
    fn run_lanes_body<const L: usize>(&self, recs: &[&ModalRecurrences]) -> Vec<Vec<Metrics>> {
        debug_assert!(!recs.is_empty() && recs.len() <= L);
        let v = self
            .ground
            .weighted
            .as_ref()
            .expect("the lock-step kernel runs on the weighted ground");
        let groups = v.len();
        let outputs = self.dofs.len();
        let parts: Vec<(Vec<usize>, Vec<usize>)> = recs
            .iter()
            .map(|rec| (0..rec.decay.len()).partition(|&r| rec.real[r]))
            .collect();
        let nr = parts.iter().map(|p| p.0.len()).max().unwrap_or(0);
        let nc = parts.iter().map(|p| p.1.len()).max().unwrap_or(0);
        // Coefficients laid out across the lanes; a lane with fewer modes keeps zeros.
        let z = [0.0f64; L];
        let mut d_re = vec![z; nr];
        let mut c_re = vec![z; nr * groups];
        let mut o_re = vec![z; outputs * nr];
        let (mut dc_re, mut dc_im) = (vec![z; nc], vec![z; nc]);
        let (mut cc_re, mut cc_im) = (vec![z; nc * groups], vec![z; nc * groups]);
        let (mut oc_re, mut oc_im) = (vec![z; outputs * nc], vec![z; outputs * nc]);
        let mut direct = vec![z; outputs * groups];
        for (l, rec) in recs.iter().enumerate() {
            let merged = |table: &Vec<Vec<Complex64>>, r: usize| -> Vec<Complex64> {
                let mut out = vec![Complex64::default(); groups];
                for (g, &grp) in self.group_of.iter().enumerate() {
                    out[grp] += table[r][g];
                }
                out
            };
            let (real, pairs) = &parts[l];
            let mut dsum = vec![0.0f64; outputs * groups];
            for (i, &r) in real.iter().enumerate() {
                let d = rec.decay[r].re;
                let (now, next) = (merged(&rec.now, r), merged(&rec.next, r));
                d_re[i][l] = d;
                for g in 0..groups {
                    c_re[i * groups + g][l] = d * next[g].re + now[g].re;
                }
                for o in 0..outputs {
                    let w = rec.output[o][r].re;
                    o_re[o * nr + i][l] = w;
                    for g in 0..groups {
                        dsum[o * groups + g] += w * next[g].re;
                    }
                }
            }
            for (i, &r) in pairs.iter().enumerate() {
                let d = rec.decay[r];
                let (now, next) = (merged(&rec.now, r), merged(&rec.next, r));
                dc_re[i][l] = d.re;
                dc_im[i][l] = d.im;
                for g in 0..groups {
                    let c = d * next[g] + now[g];
                    cc_re[i * groups + g][l] = c.re;
                    cc_im[i * groups + g][l] = c.im;
                }
                for o in 0..outputs {
                    let w = rec.output[o][r];
                    oc_re[o * nc + i][l] = w.re;
                    oc_im[o * nc + i][l] = w.im;
                    for g in 0..groups {
                        dsum[o * groups + g] += (w * next[g]).re;
                    }
                }
            }
            for (slot, s) in direct.iter_mut().zip(&dsum) {
                slot[l] = *s;
            }
        }
        let mut fr = vec![z; nr];
        let (mut fc_re, mut fc_im) = (vec![z; nc], vec![z; nc]);
        let mut acc: Vec<LaneAccumulator<L>> = (0..outputs)
            .map(|_| LaneAccumulator::new(self.sample_rate_hz))
            .collect();
        let mut vk = vec![0.0f64; groups];
        for k in 0..self.samples {
            for (g, s) in v.iter().enumerate() {
                vk[g] = s[k];
            }
            for (o, a) in acc.iter_mut().enumerate() {
                let mut y = z;
                for (dg, &u) in direct[o * groups..(o + 1) * groups].iter().zip(&vk) {
                    for l in 0..L {
                        y[l] += dg[l] * u;
                    }
                }
                for (c, f) in o_re[o * nr..(o + 1) * nr].iter().zip(&fr) {
                    for l in 0..L {
                        y[l] += c[l] * f[l];
                    }
                }
                let oc = oc_re[o * nc..(o + 1) * nc]
                    .iter()
                    .zip(&oc_im[o * nc..(o + 1) * nc]);
                for ((cr, ci), (er, ei)) in oc.zip(fc_re.iter().zip(&fc_im)) {
                    for l in 0..L {
                        y[l] += cr[l] * er[l] - ci[l] * ei[l];
                    }
                }
                a.push(&y);
            }
            for ((f, d), c) in fr
                .iter_mut()
                .zip(&d_re)
                .zip(c_re.chunks_exact(groups.max(1)))
            {
                let mut x = z;
                for l in 0..L {
                    x[l] = d[l] * f[l];
                }
                for (cg, &u) in c.iter().zip(&vk) {
                    for l in 0..L {
                        x[l] += cg[l] * u;
                    }
                }
                *f = x;
            }
            for i in 0..nc {
                let (dr, di) = (&dc_re[i], &dc_im[i]);
                let (er, ei) = (fc_re[i], fc_im[i]);
                let (mut xr, mut xi) = (z, z);
                for l in 0..L {
                    xr[l] = dr[l] * er[l] - di[l] * ei[l];
                    xi[l] = dr[l] * ei[l] + di[l] * er[l];
                }
                for g in 0..groups {
                    let u = vk[g];
                    let (cr, ci) = (&cc_re[i * groups + g], &cc_im[i * groups + g]);
                    for l in 0..L {
                        xr[l] += cr[l] * u;
                        xi[l] += ci[l] * u;
                    }
                }
                fc_re[i] = xr;
                fc_im[i] = xi;
            }
        }
        (0..recs.len())
            .map(|l| acc.iter().map(|a| a.finish(l)).collect())
            .collect()
    }
}

/// The part of a route evaluation that does not depend on the model's masses, links or cushion:
/// the realised ground under each distinct wheel (position, radius) and its Wk weighting.
#[derive(Debug)]
struct Ground {
    samples: usize,
    /// The distinct ground signals, m.
    signals: Vec<Vec<f64>>,
    /// The signal under each ground input of the system.
    group_of: Vec<usize>,
    /// Wk applied to each distinct ground signal, when every signal starts at 0 (the lock-step
    /// kernel's condition; module documentation).
    weighted: Option<Vec<Vec<f64>>>,
    /// Results kept by [`RouteSweep::evaluate_many_kept`], per model (its description as
    /// written by `Debug`, every number to the bit, and the DOFs).
    kept: std::sync::Mutex<Vec<(String, Kept)>>,
}

/// A model's kept results on a ground: metrics (and the peak compression, when tracked) by the
/// cushion's (k, c) bits.
type Kept = std::sync::Arc<
    std::sync::Mutex<std::collections::HashMap<(u64, u64), (Vec<Metrics>, Option<f64>)>>,
>;

/// At most this many cushions kept per model and ground (each a few hundred bytes).
const KEPT_CUSHIONS: usize = 100_000;

/// What a [`Ground`] is determined by: the route (with its seed), the band, the leading
/// position and each ground input's wheel (position, radius).
#[derive(Debug, Clone, PartialEq)]
struct GroundKey {
    route: Route,
    band_hz: (f64, f64),
    lead_m: f64,
    geometry: Vec<(f64, f64)>,
}

/// Grounds kept for reuse. A study builds several evaluators on one route and model geometry
/// (a report's ranking, optimum and front; every sample of a ranking under uncertainty, whose
/// masses and links change but not its wheels), and realising, enveloping and weighting the
/// ground is most of what building one costs. Each is a few MB (the clinic route: 2 signals of
/// 1.9e5 samples, twice); the least recently used goes first.
const KEPT_GROUNDS: usize = 4;

static GROUNDS: std::sync::Mutex<Vec<(GroundKey, std::sync::Arc<Ground>)>> =
    std::sync::Mutex::new(Vec::new());

/// The ground for `key`, realised by `make` unless kept (the same bits either way: `make` is
/// deterministic in the key).
fn cached_ground(
    key: GroundKey,
    make: impl FnOnce() -> Result<Ground>,
) -> Result<std::sync::Arc<Ground>> {
    if let Ok(mut kept) = GROUNDS.lock() {
        if let Some(i) = kept.iter().position(|(k, _)| *k == key) {
            let entry = kept.remove(i);
            let ground = entry.1.clone();
            kept.push(entry);
            return Ok(ground);
        }
    }
    let ground = std::sync::Arc::new(make()?);
    if let Ok(mut kept) = GROUNDS.lock() {
        if !kept.iter().any(|(k, _)| *k == key) {
            if kept.len() >= KEPT_GROUNDS {
                kept.remove(0);
            }
            kept.push((key, ground.clone()));
        }
    }
    Ok(ground)
}

/// Realises the route's profile and lays the ground inputs' wheels on it (the module
/// documentation's first step).
fn realise(
    route: &Route,
    course: &Course,
    band_hz: (f64, f64),
    rate: f64,
    layout: &WheelLayout,
) -> Result<Ground> {
    let h = 1.0 / rate;
    let path = course
        .realise(band_hz, h)
        .map_err(|e| locate_in_route(e, route))?;
    let duration = course.duration_s(layout.wheelbase_m());
    let samples = (duration * rate).floor() as usize + 1;
    if samples > MAX_SAMPLES {
        return Err(InputError::new(format!(
            "the route takes {} s, {samples} samples at {} Hz: more than cushionopt evaluates in one run ({MAX_SAMPLES})",
            crate::units::significant(duration, 6),
            crate::units::significant(rate, 6)
        ))
        .at(Location::given(crate::error::Input::Route, route.source.clone()))
        .hint("shorten the route, or split it into shorter trips made more often (trips_per_day)")
        .into());
    }
    let laid = course.lay(&path, layout, samples, h);
    let signals = laid.traces;
    let filter = WeightingFilter::design(ChannelWeighting::Wk, rate, BAND_EDGE_FRACTION * rate);
    let weighted = signals
        .iter()
        .all(|s| s.first() == Some(&0.0))
        .then(|| signals.iter().map(|s| filter.apply(s)).collect());
    Ok(Ground {
        samples,
        signals,
        group_of: laid.trace_of,
        weighted,
        kept: std::sync::Mutex::new(Vec::new()),
    })
}

/// A profile fault while realising a route, located at the route file.
fn locate_in_route(e: Error, route: &Route) -> Error {
    match e {
        Error::Input(mut i) => {
            if i.location.is_none() {
                i.location = Some(Location::given(
                    crate::error::Input::Route,
                    route.source.clone(),
                ));
            }
            Error::Input(i)
        }
        other => other,
    }
}

/// The sample rate of a route's evaluation, Hz: what its fastest, shortest feature asks
/// ([`Course::sample_rate_rules`]), at least the weighting filters' internal rate.
fn route_rate_hz(course: &Course, band_top_hz: f64) -> f64 {
    course
        .sample_rate_rules(band_top_hz)
        .0
        .max(MIN_INTERNAL_RATE_HZ)
}

/// A route's time samples as the route objectives evaluate it (the rate every segment's speed and
/// shortest feature ask, at least the weighting filters' internal rate; the trip until the last
/// wheel has left the ground), estimated before anything is built: (samples, rate Hz, duration s,
/// distinct ground traces).
pub fn route_samples(
    model: &crate::model::Model,
    route: &crate::load::route::Route,
    band_top_hz: f64,
) -> (f64, f64, f64, usize) {
    let course = Course::of_route(route);
    let rate = route_rate_hz(&course, band_top_hz);
    let layout = WheelLayout::of(model, &System::assemble(model));
    let duration = course.duration_s(layout.wheelbase_m());
    (
        (duration * rate).floor() + 1.0,
        rate,
        duration,
        layout.distinct_traces(),
    )
}

/// Refuses, before it is realised, a route whose evaluation would hold more than the time
/// domain's limits ([`crate::work::check_time_run`]: its lead positions, each ground trace and its weighted
/// copy, the weighted response); returns its sample count.
pub fn check_route(
    model: &crate::model::Model,
    route: &crate::load::route::Route,
    band_top_hz: f64,
) -> std::result::Result<usize, InputError> {
    let (_, rate, duration, traces) = route_samples(model, route, band_top_hz);
    crate::work::check_sample_rate(
        rate,
        crate::error::Input::Route,
        " (what the route's fastest, shortest feature asks)",
    )
    .map_err(|e| {
        e.at(Location::given(
            crate::error::Input::Route,
            route.source.clone(),
        ))
    })?;
    crate::work::check_time_run(duration, rate, 2 + 2 * traces, crate::error::Input::Route, |longest| {
        format!(
            "a trip of at most {} s: shorten the route, or split it into shorter trips made more often (trips_per_day)",
            crate::units::significant(longest, 3)
        )
    })
    .map_err(|e| e.at(Location::given(crate::error::Input::Route, route.source.clone())))
}

#[cfg(test)]
mod tests {
    use super::*;

    // The lock-step kernel (`RouteSweep::evaluate_many`: Wk applied once to the shared ground,
    // LANES cushions in lock-step) against the reference (integrator run, cascaded sections,
    // stored-signal metrics). Both are the same discrete-time system — the FOH modal map followed
    // by the bilinear Wk — so they differ by rounding only: swapping the two linear time-invariant
    // stages of a single-input chain (ground → W → modes instead of ground → modes → W) is exact
    // when both start from zero state, which they do because the ground starts at 0. Rounding
    // enters through the modal sum's cancellation (the acceleration is a difference of modal
    // terms about 10³ times larger at the seed model's slow real poles): a few 1e-13 relative on
    // the metrics; the tests allow 1e-9. And the batching: a cushion's values do not depend on
    // the cushions beside it, nor on how many there are.

    fn route(text: &str) -> Route {
        Route::from_toml_str(text, "test route", |_| unreachable!("no file segments")).unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a / b - 1.0).abs()
        }
    }

    /// Cushions over and beyond the catalogue's range, a simple deterministic spread (LCG), plus the
    /// extremes where the cushion's mode changes from a pair to two real poles.
    fn cushions(n: usize) -> Vec<(f64, f64)> {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut v: Vec<(f64, f64)> = (0..n)
            .map(|_| (20e3 + 180e3 * next(), 200.0 + 1800.0 * next()))
            .collect();
        v.extend([(5e3, 20.0), (5e5, 20.0), (5e3, 2e4), (5e5, 2e4)]);
        v
    }

    fn worst(a: &RouteValues, b: &RouteValues) -> f64 {
        a.metrics
            .iter()
            .zip(&b.metrics)
            .flat_map(|(x, y)| {
                assert_eq!(x.duration_s, y.duration_s);
                [
                    rel(x.a_w_m_s2, y.a_w_m_s2),
                    rel(x.vdv_m_s175, y.vdv_m_s175),
                    rel(x.mtvv_m_s2, y.mtvv_m_s2),
                    rel(x.mtvv_exponential_m_s2, y.mtvv_exponential_m_s2),
                    rel(x.peak_m_s2, y.peak_m_s2),
                ]
            })
            .fold(0.0, f64::max)
    }

    fn check(model: &Model, r: &Route, n: usize) {
        let dofs = [model.seat_dof().unwrap(), model.head_dof().unwrap()];
        let sweep = RouteSweep::new(model, r, (0.5, 80.0), &dofs).unwrap();
        let list = cushions(n);
        // The mode count differs across the batch (a lane keeps zeros in the slots it lacks).
        let real_modes: Vec<usize> = list
            .iter()
            .map(|&(k, c)| {
                let system = System::assemble(model).with_cushion(k, c);
                let rec = TimeIntegrator::new(&system, 1.0 / sweep.sample_rate_hz)
                    .unwrap()
                    .modal_recurrences(&dofs, Quantity::Acceleration)
                    .expect("the seed models run on the modal path");
                rec.real.iter().filter(|&&x| x).count()
            })
            .collect();
        assert!(
            real_modes.iter().any(|&m| m != real_modes[0]),
            "{real_modes:?}"
        );
        let many = sweep.evaluate_many(&list).unwrap();
        let mut to_reference = 0.0f64;
        for (i, &(k, c)) in list.iter().enumerate() {
            // Alone (one lane), and in a batch that starts with it: the same bits.
            assert_eq!(sweep.evaluate(k, c).unwrap(), many[i], "cushion {i}");
            if i % 2 == 0 {
                let reference = sweep.evaluate_reference(k, c).unwrap();
                to_reference = to_reference.max(worst(&many[i], &reference));
            }
        }
        eprintln!("lock-step against the reference {to_reference:.1e}");
        assert!(to_reference < 1e-9);
        // Another batching of the same cushions (reversed, so every cushion has other neighbours and
        // the last batch is partial): the same bits.
        let reversed: Vec<(f64, f64)> = list.iter().rev().copied().collect();
        let again = sweep.evaluate_many(&reversed).unwrap();
        for (i, v) in again.iter().rev().enumerate() {
            assert_eq!(*v, many[i], "cushion {i} in another batch");
        }
        assert!(list.len() % LANES != 0, "a partial batch is exercised");
    }

    #[test]
    fn lock_step_agrees_with_the_reference() {
        // A mixed route: road, a curb drop, a threshold, gaps, at three speeds.
        let r = route(
            "[route]\ntrips_per_day = 3\nseed = 11\n\
             [[segment]]\nprofile = \"iso8608:C:12m\"\nspeed = \"1.1m/s\"\n\
             [[segment]]\nprofile = \"step:-40mm\"\nspeed = \"0.7m/s\"\n\
             [[segment]]\nprofile = \"bump:13mm:60mm\"\nspeed = \"0.7m/s\"\n\
             [[segment]]\nprofile = \"gaps:10mm:100mm:2m\"\nspeed = \"1.4m/s\"\n",
        );
        let model = Model::built_in("weerapong2021").unwrap();
        let dofs = [model.seat_dof().unwrap(), model.head_dof().unwrap()];
        let sweep = RouteSweep::new(&model, &r, (0.5, 80.0), &dofs).unwrap();
        assert_eq!(sweep.sample_rate_hz, 2000.0);
        check(&model, &r, 21);
    }

    #[test]
    fn lock_step_agrees_on_wheels() {
        // Wheels: front and rear see different ground (two input groups).
        let r = route(
            "[route]\ntrips_per_day = 1\n\
             [[segment]]\nprofile = \"flat:0.5m\"\nspeed = \"1m/s\"\n\
             [[segment]]\nprofile = \"bump:20mm:100mm\"\nspeed = \"1m/s\"\n\
             [[segment]]\nprofile = \"iso8608:D:3m\"\nspeed = \"0.8m/s\"\n",
        );
        let model = Model::built_in("weerapong2021-wheels").unwrap();
        let dofs = [model.seat_dof().unwrap(), model.head_dof().unwrap()];
        let sweep = RouteSweep::new(&model, &r, (0.5, 80.0), &dofs).unwrap();
        let ground = sweep.ground();
        assert!(
            ground.len() >= 2 && ground[0] != ground[1],
            "front and rear see different ground"
        );
        check(&model, &r, 9);
    }
}
