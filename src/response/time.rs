//! Time response to ground motion, exact for a piecewise-linear input (first-order hold).
//!
//! The system M ÿ + C ẏ + K y = Σ_g (k_g u_g + c_g u̇_g) is driven by one ground motion u_g(t) per
//! link to ground ([`crate::model::system::GroundInput`]). In state form, x = (y, ẏ),
//!
//! ```text
//!     ẋ = A x + B_k u + B_c u̇,    A = [0 I; −M⁻¹K −M⁻¹C],  B_k = [0; M⁻¹k_g],  B_c = [0; M⁻¹c_g].
//! ```
//!
//! Between samples t_k = kh the input is linear, so u̇ = (u_{k+1} − u_k)/h is constant and the
//! step is exact: the exponential of the augmented matrix
//!
//! ```text
//!     exp(h [A B_k B_c; 0 0 I; 0 0 0]) = [Φ Γ_u Γ_d; 0 I hI; 0 0 I],
//!     x_{k+1} = Φ x_k + Γ_u u_k + Γ_d (u_{k+1} − u_k)/h,
//! ```
//!
//! takes the ground input through both the tire stiffness and the tire damping. This is the
//! reference ([`Propagation::Dense`], O(states²) a step, nalgebra's Padé matrix exponential).
//!
//! The fast path ([`Propagation::Modal`]) is the same map in the complex modes of
//! [`ModalExpansion`] (poles λ_r, shapes φ_r, constants a_r = φ_rᵀ(2λ_r M + C)φ_r): with
//! x = Σ_r (φ_r, λ_r φ_r) η_r each modal coordinate obeys η̇_r = λ_r η_r + φ_rᵀ f(t)/a_r, so over
//! a step, with z = λh,
//!
//! ```text
//!     η_{k+1} = e^z η_k + (φᵀk_g/a)(γ₀ u_k + γ₁ Δu) + (φᵀc_g/a) γ₀ Δu/h,
//!     γ₀ = h (e^z − 1)/z,   γ₁ = h (e^z − 1 − z)/z²,
//! ```
//!
//! and conjugate modes carry conjugate coordinates, so one of each pair is propagated:
//! O(states) a step. The modal map is checked against the matrix exponential when the
//! integrator is built (every column of Φ, Γ_u and Γ_d, to 1e-9 of their norms), and the
//! dense map is used when they disagree (repeated or defective modes).
//!
//! Outputs at the samples: displacement y = Σ φ η, velocity ẏ = Σ λ φ η, acceleration
//! ÿ = Σ λ² φ η + M⁻¹ f(t_k). The ground velocity u̇ jumps at a sample where the slope of the
//! input changes, and with it the acceleration of a mass on a damped ground link; the value
//! reported there is the mean of its two one-sided limits (u̇ the mean of the slopes on either
//! side). Masses not on a ground link have a continuous acceleration.
//!
//! The state is given at t = 0 with the ground at its height then. A ground height before
//! t = 0 that differs from the first sample is a jump at t = 0: the damping of the link gives the
//! velocity an impulse M⁻¹c_g Δu, and the stiffness acts from then on (an exact step).

#![allow(clippy::needless_range_loop)] // index loops over modes and inputs mirror the formulas

use crate::error::{Error, InputError, Location, Result};
use crate::model::system::System;
use crate::response::frf::Quantity;
use crate::response::modal::ModalExpansion;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// How the discretised system is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Propagation {
    /// In the complex modes: O(states) a step (checked against Dense when built).
    Modal,
    /// The matrix exponential of the augmented state matrix: O(states²) a step (the reference).
    Dense,
}

/// A state: displacement (m) and velocity (m/s) of every DOF, from the static equilibrium on
/// level ground at height 0 (gravity is a constant offset of a linear system and is left out).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Displacement of each DOF, m.
    pub displacement_m: Vec<f64>,
    /// Velocity of each DOF, m/s.
    pub velocity_m_s: Vec<f64>,
}

impl InitialState {
    /// At rest at the static equilibrium with the ground at height 0 under every link.
    pub fn rest(dofs: usize) -> InitialState {
        InitialState {
            displacement_m: vec![0.0; dofs],
            velocity_m_s: vec![0.0; dofs],
        }
    }

    /// At rest at the static equilibrium with the ground at `ground_m[g]` under ground input g:
    /// K y = Σ_g k_g u_g.
    pub fn equilibrium(system: &System, ground_m: &[f64]) -> Result<InitialState> {
        let n = system.dofs();
        let mut load = DVector::zeros(n);
        for (g, input) in system.ground_inputs.iter().enumerate() {
            load[input.dof] += input.stiffness_n_per_m * ground_m[g];
        }
        let y = system
            .stiffness
            .clone()
            .cholesky()
            .ok_or_else(|| {
                Error::Numerical("the stiffness matrix is not positive definite".into())
            })?
            .solve(&load);
        Ok(InitialState {
            displacement_m: y.iter().copied().collect(),
            velocity_m_s: vec![0.0; n],
        })
    }
}

/// The ground motion sampled at t_k = k·step: `samples[g][k]` under ground input g (m), and the
/// height before t = 0 (None: the same as the first sample, no jump). The samples are borrowed,
/// so a long record is not copied to be integrated.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMotion<'a> {
    /// `samples[g][k]`: the ground under input g at t_k, m.
    pub samples: Vec<&'a [f64]>,
    /// The ground under each input just before t = 0, m (None: no jump at t = 0).
    pub before_m: Option<Vec<f64>>,
}

#[derive(Debug, Clone)]
struct Modal {
    /// e^{λh} of each propagated mode (one of each conjugate pair, and every real pole).
    decay: Vec<Complex64>,
    /// Weight of each propagated mode in a real output: 1 for a real pole, 2 for a pair.
    weight: Vec<f64>,
    lambda: Vec<Complex64>,
    /// Shapes φ_r, and modal constants a_r.
    shapes: Vec<DVector<Complex64>>,
    constants: Vec<Complex64>,
    /// `[r][g]`: coefficient of u_k and of u_{k+1} in the update of mode r.
    now: Vec<Vec<Complex64>>,
    next: Vec<Vec<Complex64>>,
    /// `[r][g]`: the jump of η_r per metre of sudden ground motion, φᵀc_g/a.
    impulse: Vec<Vec<Complex64>>,
}

#[derive(Debug, Clone)]
struct Dense {
    phi: DMatrix<f64>,
    gamma_u: DMatrix<f64>,
    gamma_d: DMatrix<f64>,
}

/// A system discretised at one time step.
#[derive(Debug, Clone)]
pub struct TimeIntegrator {
    step_s: f64,
    system: System,
    dense: Dense,
    modal: Option<Modal>,
}

/// The modal coordinates in the hot loop's layout: real poles, then the pairs' real and
/// imaginary parts.
#[derive(Debug, Clone)]
struct ModalState {
    re: Vec<f64>,
    pr: Vec<f64>,
    pi: Vec<f64>,
}

/// Records at least this long are integrated in two halves at once ([`HotLoop::run`]).
const SPLIT_MIN_SAMPLES: usize = 1 << 16;
/// Samples per task of the free response added to the second half.
const FREE_CHUNK: usize = 1 << 14;

/// The modal recurrences of one run, in flat arrays (tables `[group][mode]`).
struct HotLoop<'a> {
    nr: usize,
    nc: usize,
    decay_re: &'a [f64],
    now_re: &'a [f64],
    next_re: &'a [f64],
    decay_r: &'a [f64],
    decay_i: &'a [f64],
    now_r: &'a [f64],
    now_i: &'a [f64],
    next_r: &'a [f64],
    next_i: &'a [f64],
    /// `[output][mode]`: the output's coefficients (for the pairs, Re and −Im).
    coeff_re: &'a [Vec<f64>],
    coeff_cr: &'a [Vec<f64>],
    coeff_ci: &'a [Vec<f64>],
    /// The distinct ground inputs, each `samples` long.
    signals: &'a [&'a [f64]],
    samples: usize,
}

impl HotLoop<'_> {
    fn output(&self, j: usize, s: &ModalState) -> f64 {
        dot(&self.coeff_re[j], &s.re)
            + (dot(&self.coeff_cr[j], &s.pr) + dot(&self.coeff_ci[j], &s.pi))
    }

    /// η ← e^{λh} η, the free part of a step.
    fn decay(&self, s: &mut ModalState) {
        for (e, d) in s.re[..self.nr].iter_mut().zip(&self.decay_re[..self.nr]) {
            *e *= d;
        }
        let (pr, pi) = (&mut s.pr[..self.nc], &mut s.pi[..self.nc]);
        let (dr, di) = (&self.decay_r[..self.nc], &self.decay_i[..self.nc]);
        for i in 0..self.nc {
            let (a, b) = (pr[i], pi[i]);
            pr[i] = dr[i] * a - di[i] * b;
            pi[i] = dr[i] * b + di[i] * a;
        }
    }

    /// The step from sample k to k + 1.
    fn step(&self, s: &mut ModalState, k: usize) {
        let (nr, nc) = (self.nr, self.nc);
        self.decay(s);
        for (g, signal) in self.signals.iter().enumerate() {
            let (u0, u1) = (signal[k], signal[k + 1]);
            let (now, next) = (&self.now_re[g * nr..][..nr], &self.next_re[g * nr..][..nr]);
            for ((e, a), b) in s.re[..nr].iter_mut().zip(now).zip(next) {
                *e += a * u0 + b * u1;
            }
            let (nr_, ni_) = (&self.now_r[g * nc..][..nc], &self.now_i[g * nc..][..nc]);
            let (xr_, xi_) = (&self.next_r[g * nc..][..nc], &self.next_i[g * nc..][..nc]);
            let (pr, pi) = (&mut s.pr[..nc], &mut s.pi[..nc]);
            for i in 0..nc {
                pr[i] += nr_[i] * u0 + xr_[i] * u1;
                pi[i] += ni_[i] * u0 + xi_[i] * u1;
            }
        }
    }

    /// The outputs at samples k0 … k0 + len − 1 into `out[j]` (plus `direct(j, k)`), from the
    /// state `s` at k0; returns the state at k0 + len (or at the last sample).
    fn forced(
        &self,
        k0: usize,
        len: usize,
        mut s: ModalState,
        out: &mut [&mut [f64]],
        direct: &(dyn Fn(usize, usize) -> f64 + Sync),
    ) -> ModalState {
        for i in 0..len {
            let k = k0 + i;
            for (j, o) in out.iter_mut().enumerate() {
                o[i] = self.output(j, &s) + direct(j, k);
            }
            if k + 1 == self.samples {
                break;
            }
            self.step(&mut s, k);
        }
        s
    }

    /// Adds to `out[j]` the free response from the state `s` over `len` samples.
    fn free(&self, len: usize, mut s: ModalState, out: &mut [&mut [f64]]) {
        for i in 0..len {
            for (j, o) in out.iter_mut().enumerate() {
                o[i] += self.output(j, &s);
            }
            self.decay(&mut s);
        }
    }

    /// e^{λhm} η: the free response m steps on.
    fn advanced(&self, s: &ModalState, m: usize) -> ModalState {
        let mut out = s.clone();
        for (e, d) in out.re.iter_mut().zip(self.decay_re) {
            *e *= d.powi(m as i32);
        }
        for i in 0..self.nc {
            let d = Complex64::new(self.decay_r[i], self.decay_i[i]).powu(m as u32);
            let e = d * Complex64::new(s.pr[i], s.pi[i]);
            out.pr[i] = e.re;
            out.pi[i] = e.im;
        }
        out
    }

    /// Every output at every sample from `start`. A long record is integrated as two halves at
    /// once, the second from rest, and then the free response of the true state at the
    /// half-way sample (e^{λh(k−m)} η_m per mode, the first half's end) is added to the second
    /// half, in chunks on all threads: the recurrences are linear, so this is the sequential
    /// result to rounding (tests/simspeed.rs holds it to 1e-12). The split is fixed by the
    /// record's length, never by the number of threads, so a result is the same on any machine.
    fn run(
        &self,
        start: ModalState,
        direct: &(dyn Fn(usize, usize) -> f64 + Sync),
        outputs: usize,
    ) -> Vec<Vec<f64>> {
        use rayon::prelude::*;
        let n = self.samples;
        let mut result: Vec<Vec<f64>> = (0..outputs).map(|_| vec![0.0; n]).collect();
        if outputs == 0 {
            return result;
        }
        if n < SPLIT_MIN_SAMPLES {
            let mut out: Vec<&mut [f64]> = result.iter_mut().map(|o| o.as_mut_slice()).collect();
            self.forced(0, n, start, &mut out, direct);
            return result;
        }
        let half = n / 2;
        let (mut first, mut second): (Vec<&mut [f64]>, Vec<&mut [f64]>) =
            result.iter_mut().map(|o| o.split_at_mut(half)).unzip();
        let zero = ModalState {
            re: vec![0.0; self.nr],
            pr: vec![0.0; self.nc],
            pi: vec![0.0; self.nc],
        };
        let (at_half, _) = rayon::join(
            || self.forced(0, half, start, &mut first, direct),
            || self.forced(half, n - half, zero, &mut second, direct),
        );
        // The second half's free response, chunk by chunk from e^{λh·offset} η_m.
        let mut chunks: Vec<Vec<&mut [f64]>> = Vec::new();
        for o in second.iter_mut() {
            for (c, piece) in o.chunks_mut(FREE_CHUNK).enumerate() {
                if chunks.len() <= c {
                    chunks.push(Vec::new());
                }
                chunks[c].push(piece);
            }
        }
        chunks.par_iter_mut().enumerate().for_each(|(c, out)| {
            let len = out[0].len();
            self.free(len, self.advanced(&at_half, c * FREE_CHUNK), out);
        });
        result
    }
}

/// Σ a_i b_i over the shorter of two slices, in four interleaved partial sums (so the additions
/// of one output are not one chain of dependent adds; the order is fixed, so the result is the
/// same on every run).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let mut chunks = a.chunks_exact(4).zip(b.chunks_exact(4));
    for (x, y) in &mut chunks {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = a[n - n % 4..]
        .iter()
        .zip(&b[n - n % 4..])
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// (e^z − 1)/z and (e^z − 1 − z)/z², by their series near z = 0.
fn hold_factors(z: Complex64) -> (Complex64, Complex64) {
    if z.norm() < 0.5 {
        let (mut term, mut f0, mut f1) = (
            Complex64::new(1.0, 0.0),
            Complex64::default(),
            Complex64::default(),
        );
        // term = z^k / (k+1)!  for f0, z^k/(k+2)! for f1: 30 terms reach 1e-30 at |z| = 0.5.
        let mut factorial_shift = Complex64::new(0.5, 0.0); // z^0/2!
        for k in 0..30 {
            f0 += term;
            f1 += factorial_shift;
            term *= z / (k as f64 + 2.0);
            factorial_shift *= z / (k as f64 + 3.0);
        }
        (f0, f1)
    } else {
        let e = z.exp();
        ((e - 1.0) / z, (e - 1.0 - z) / (z * z))
    }
}

impl TimeIntegrator {
    /// The system discretised at `step_s`, by the modal path when it agrees with the matrix
    /// exponential (else the dense one).
    pub fn new(system: &System, step_s: f64) -> Result<TimeIntegrator> {
        Self::with_propagation(system, step_s, Propagation::Modal)
    }

    /// The same with the method chosen (Modal still falls back to Dense when it disagrees).
    pub fn with_propagation(
        system: &System,
        step_s: f64,
        propagation: Propagation,
    ) -> Result<TimeIntegrator> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(
                InputError::new(format!("the time step must be positive, got {step_s} s"))
                    .at(Location::new("sample_rate_hz"))
                    .hint("give a positive, finite sample rate")
                    .into(),
            );
        }
        let dense = dense_map(system, step_s)?;
        let mut out = TimeIntegrator {
            step_s,
            system: system.clone(),
            dense,
            modal: None,
        };
        if propagation == Propagation::Modal {
            if let Ok(expansion) = ModalExpansion::new(system) {
                let modal = out.modal_map(&expansion);
                out.modal = Some(modal);
                if !out.modal_agrees_with_dense() {
                    out.modal = None;
                }
            }
        }
        Ok(out)
    }

    /// The method in use.
    pub fn propagation(&self) -> Propagation {
        if self.modal.is_some() {
            Propagation::Modal
        } else {
            Propagation::Dense
        }
    }

    /// The time step, s.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }

    fn inputs(&self) -> usize {
        self.system.ground_inputs.len()
    }

    fn modal_map(&self, e: &ModalExpansion) -> Modal {
        let h = self.step_s;
        let mut m = Modal {
            decay: Vec::new(),
            weight: Vec::new(),
            lambda: Vec::new(),
            shapes: Vec::new(),
            constants: Vec::new(),
            now: Vec::new(),
            next: Vec::new(),
            impulse: Vec::new(),
        };
        for r in 0..e.poles.len() {
            let lambda = e.poles[r];
            if lambda.im < 0.0 {
                continue; // its conjugate is propagated
            }
            let (phi, a) = (&e.shapes[r], e.constants[r]);
            let z = lambda * h;
            let (f0, f1) = hold_factors(z);
            let (g0, g1) = (f0 * h, f1 * h);
            let mut now = Vec::new();
            let mut next = Vec::new();
            let mut impulse = Vec::new();
            for g in &self.system.ground_inputs {
                let bk = phi[g.dof] * g.stiffness_n_per_m / a;
                let bc = phi[g.dof] * g.damping_n_s_per_m / a;
                // P u_k + Q Δu with P = bk γ₀ and Q = bk γ₁ + bc γ₀/h.
                let p = bk * g0;
                let q = bk * g1 + bc * g0 / h;
                now.push(p - q);
                next.push(q);
                impulse.push(bc);
            }
            m.decay.push(z.exp());
            m.weight.push(if lambda.im == 0.0 { 1.0 } else { 2.0 });
            m.lambda.push(lambda);
            m.shapes.push(phi.clone());
            m.constants.push(a);
            m.now.push(now);
            m.next.push(next);
            m.impulse.push(impulse);
        }
        m
    }

    /// Modal coordinates of a state.
    fn to_modal(m: &Modal, system: &System, y: &[f64], v: &[f64]) -> Vec<Complex64> {
        let n = system.dofs();
        let yv = DVector::from_column_slice(y);
        let cy = &system.damping * &yv;
        (0..m.lambda.len())
            .map(|r| {
                let phi = &m.shapes[r];
                let mut s = Complex64::default();
                for i in 0..n {
                    let mass = system.mass_kg[i];
                    s += phi[i] * (cy[i] + mass * v[i] + m.lambda[r] * mass * y[i]);
                }
                s / m.constants[r]
            })
            .collect()
    }

    fn from_modal(m: &Modal, n: usize, eta: &[Complex64]) -> (Vec<f64>, Vec<f64>) {
        let mut y = vec![0.0; n];
        let mut v = vec![0.0; n];
        for r in 0..eta.len() {
            for i in 0..n {
                let c = m.shapes[r][i] * eta[r];
                y[i] += m.weight[r] * c.re;
                v[i] += m.weight[r] * (m.lambda[r] * c).re;
            }
        }
        (y, v)
    }

    /// One modal step from state x with inputs u_k, u_{k+1}.
    fn modal_step(&self, m: &Modal, x: &[f64], u0: &[f64], u1: &[f64]) -> Vec<f64> {
        let n = self.system.dofs();
        let mut eta = Self::to_modal(m, &self.system, &x[..n], &x[n..]);
        for (r, e) in eta.iter_mut().enumerate() {
            *e *= m.decay[r];
            for g in 0..self.inputs() {
                *e += m.now[r][g] * u0[g] + m.next[r][g] * u1[g];
            }
        }
        let (y, v) = Self::from_modal(m, n, &eta);
        y.into_iter().chain(v).collect()
    }

    fn dense_step(&self, x: &[f64], u0: &[f64], u1: &[f64]) -> Vec<f64> {
        let d = &self.dense;
        let xv = DVector::from_column_slice(x);
        let u = DVector::from_column_slice(u0);
        let du = DVector::from_iterator(
            u0.len(),
            u0.iter().zip(u1).map(|(a, b)| (b - a) / self.step_s),
        );
        let out = &d.phi * xv + &d.gamma_u * u + &d.gamma_d * du;
        out.iter().copied().collect()
    }

    /// Compares the modal map with the matrix exponential on every basis state and input.
    fn modal_agrees_with_dense(&self) -> bool {
        let Some(m) = &self.modal else { return false };
        let states = 2 * self.system.dofs();
        let inputs = self.inputs();
        let zero_u = vec![0.0; inputs];
        let mut cases: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = Vec::new();
        for j in 0..states {
            let mut x = vec![0.0; states];
            x[j] = 1.0;
            cases.push((x, zero_u.clone(), zero_u.clone()));
        }
        for g in 0..inputs {
            let mut u = zero_u.clone();
            u[g] = 1.0;
            cases.push((vec![0.0; states], u.clone(), u.clone()));
            cases.push((vec![0.0; states], zero_u.clone(), u));
        }
        cases.iter().all(|(x, u0, u1)| {
            let a = self.modal_step(m, x, u0, u1);
            let b = self.dense_step(x, u0, u1);
            let scale = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(
                x.iter()
                    .chain(u0)
                    .chain(u1)
                    .map(|v| v.abs())
                    .fold(0.0, f64::max)
                    * 1e-3,
            );
            let diff = a
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q) * (p - q))
                .sum::<f64>()
                .sqrt();
            diff.is_finite() && diff <= 1e-9 * scale
        })
    }

    /// The motion `quantity` of each DOF in `outputs` at every sample of `ground`, from
    /// `initial`: `result[o][k]` is output o at t_k.
    pub fn run(
        &self,
        initial: &InitialState,
        ground: &GroundMotion<'_>,
        outputs: &[usize],
        quantity: Quantity,
    ) -> Result<Vec<Vec<f64>>> {
        let n = self.system.dofs();
        let inputs = self.inputs();
        if ground.samples.len() != inputs {
            return Err(Error::Numerical(format!(
                "{} ground inputs given for {} ground links",
                ground.samples.len(),
                inputs
            )));
        }
        let samples = ground.samples.first().map_or(0, |s| s.len());
        if samples == 0 || ground.samples.iter().any(|s| s.len() != samples) {
            return Err(Error::Numerical(
                "the ground inputs are empty or of unequal length".into(),
            ));
        }
        if initial.displacement_m.len() != n || initial.velocity_m_s.len() != n {
            return Err(Error::Numerical(
                "the initial state has the wrong size".into(),
            ));
        }
        let h = self.step_s;
        // Ground velocity at each sample: the mean of the slopes on either side.
        let slope = |g: usize, k: usize| -> f64 {
            let u = &ground.samples[g];
            let left = if k > 0 {
                Some((u[k] - u[k - 1]) / h)
            } else {
                None
            };
            let right = if k + 1 < samples {
                Some((u[k + 1] - u[k]) / h)
            } else {
                None
            };
            match (left, right) {
                (Some(a), Some(b)) => 0.5 * (a + b),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => 0.0,
            }
        };
        // M⁻¹ f(t_k) for the acceleration of masses on ground links.
        let ground_acceleration = |o: usize, k: usize| -> f64 {
            let mut f = 0.0;
            for (g, input) in self.system.ground_inputs.iter().enumerate() {
                if input.dof == o {
                    f += input.stiffness_n_per_m * ground.samples[g][k]
                        + input.damping_n_s_per_m * slope(g, k);
                }
            }
            f / self.system.mass_kg[o]
        };
        let mut x0: Vec<f64> = initial
            .displacement_m
            .iter()
            .chain(&initial.velocity_m_s)
            .copied()
            .collect();
        let jumps: Vec<f64> = match &ground.before_m {
            Some(before) => (0..inputs)
                .map(|g| ground.samples[g][0] - before[g])
                .collect(),
            None => vec![0.0; inputs],
        };
        let mut result = vec![Vec::with_capacity(samples); outputs.len()];
        match &self.modal {
            Some(m) => {
                let mut eta = Self::to_modal(m, &self.system, &x0[..n], &x0[n..]);
                for (r, e) in eta.iter_mut().enumerate() {
                    for g in 0..inputs {
                        *e += m.impulse[r][g] * jumps[g];
                    }
                }
                let power = match quantity {
                    Quantity::Displacement => 0,
                    Quantity::Velocity => 1,
                    Quantity::Acceleration => 2,
                };
                // Output coefficients: weight · λ^p · φ_r[o].
                let coeff: Vec<Vec<Complex64>> = outputs
                    .iter()
                    .map(|&o| {
                        (0..eta.len())
                            .map(|r| m.weight[r] * m.lambda[r].powi(power) * m.shapes[r][o])
                            .collect()
                    })
                    .collect();
                let grounded: Vec<bool> = outputs
                    .iter()
                    .map(|&o| {
                        quantity == Quantity::Acceleration
                            && self.system.ground_inputs.iter().any(|g| g.dof == o)
                    })
                    .collect();
                // Inputs with the same samples (every ground link without wheels) act as one.
                let mut distinct: Vec<usize> = Vec::new();
                let group_of: Vec<usize> = (0..inputs)
                    .map(|g| {
                        match distinct
                            .iter()
                            .position(|&d| ground.samples[d] == ground.samples[g])
                        {
                            Some(i) => i,
                            None => {
                                distinct.push(g);
                                distinct.len() - 1
                            }
                        }
                    })
                    .collect();
                let groups = distinct.len();
                let merged = |table: &Vec<Vec<Complex64>>, r: usize| -> Vec<Complex64> {
                    let mut out = vec![Complex64::default(); groups];
                    for g in 0..inputs {
                        out[group_of[g]] += table[r][g];
                    }
                    out
                };
                // Real poles in real arithmetic (their shapes and coordinates are real), pairs
                // in complex with real and imaginary parts apart: the hot loop is a few
                // multiply-adds per mode and sample over contiguous arrays, the modes of one
                // sample independent of each other (so the compiler vectorises across them).
                // Tables are laid out [group][mode].
                let (real, pairs): (Vec<usize>, Vec<usize>) =
                    (0..eta.len()).partition(|&r| m.lambda[r].im == 0.0);
                let (nr, nc) = (real.len(), pairs.len());
                let eta_re: Vec<f64> = real.iter().map(|&r| eta[r].re).collect();
                let decay_re: Vec<f64> = real.iter().map(|&r| m.decay[r].re).collect();
                let by_group = |table: &Vec<Vec<Complex64>>, modes: &[usize]| -> Vec<Complex64> {
                    let per_mode: Vec<Vec<Complex64>> =
                        modes.iter().map(|&r| merged(table, r)).collect();
                    (0..groups)
                        .flat_map(|g| per_mode.iter().map(move |row| row[g]))
                        .collect()
                };
                let now_re: Vec<f64> = by_group(&m.now, &real).iter().map(|z| z.re).collect();
                let next_re: Vec<f64> = by_group(&m.next, &real).iter().map(|z| z.re).collect();
                let pr: Vec<f64> = pairs.iter().map(|&r| eta[r].re).collect();
                let pi: Vec<f64> = pairs.iter().map(|&r| eta[r].im).collect();
                let decay_r: Vec<f64> = pairs.iter().map(|&r| m.decay[r].re).collect();
                let decay_i: Vec<f64> = pairs.iter().map(|&r| m.decay[r].im).collect();
                let now_c = by_group(&m.now, &pairs);
                let next_c = by_group(&m.next, &pairs);
                let (now_r, now_i): (Vec<f64>, Vec<f64>) =
                    now_c.iter().map(|z| (z.re, z.im)).unzip();
                let (next_r, next_i): (Vec<f64>, Vec<f64>) =
                    next_c.iter().map(|z| (z.re, z.im)).unzip();
                let coeff_re: Vec<Vec<f64>> = coeff
                    .iter()
                    .map(|c| real.iter().map(|&r| c[r].re).collect())
                    .collect();
                // Re(c η) = c.re η.re − c.im η.im.
                let coeff_cr: Vec<Vec<f64>> = coeff
                    .iter()
                    .map(|c| pairs.iter().map(|&r| c[r].re).collect())
                    .collect();
                let coeff_ci: Vec<Vec<f64>> = coeff
                    .iter()
                    .map(|c| pairs.iter().map(|&r| -c[r].im).collect())
                    .collect();
                let signals: Vec<&[f64]> = distinct.iter().map(|&d| ground.samples[d]).collect();
                let hot = HotLoop {
                    nr,
                    nc,
                    decay_re: &decay_re,
                    now_re: &now_re,
                    next_re: &next_re,
                    decay_r: &decay_r,
                    decay_i: &decay_i,
                    now_r: &now_r,
                    now_i: &now_i,
                    next_r: &next_r,
                    next_i: &next_i,
                    coeff_re: &coeff_re,
                    coeff_cr: &coeff_cr,
                    coeff_ci: &coeff_ci,
                    signals: &signals,
                    samples,
                };
                let start = ModalState { re: eta_re, pr, pi };
                let direct = |j: usize, k: usize| {
                    if grounded[j] {
                        ground_acceleration(outputs[j], k)
                    } else {
                        0.0
                    }
                };
                result = hot.run(start, &direct, outputs.len());
            }
            None => {
                for (g, input) in self.system.ground_inputs.iter().enumerate() {
                    x0[n + input.dof] +=
                        input.damping_n_s_per_m * jumps[g] / self.system.mass_kg[input.dof];
                }
                let mut x = x0;
                let mut u0 = vec![0.0; inputs];
                let mut u1 = vec![0.0; inputs];
                for k in 0..samples {
                    let acceleration = (quantity == Quantity::Acceleration).then(|| {
                        let y = DVector::from_column_slice(&x[..n]);
                        let v = DVector::from_column_slice(&x[n..]);
                        let f = -(&self.system.stiffness * y) - &self.system.damping * v;
                        f.component_div(&self.system.mass_kg)
                    });
                    for (j, &o) in outputs.iter().enumerate() {
                        result[j].push(match quantity {
                            Quantity::Displacement => x[o],
                            Quantity::Velocity => x[n + o],
                            Quantity::Acceleration => {
                                acceleration.as_ref().expect("computed")[o]
                                    + ground_acceleration(o, k)
                            }
                        });
                    }
                    if k + 1 == samples {
                        break;
                    }
                    for g in 0..inputs {
                        u0[g] = ground.samples[g][k];
                        u1[g] = ground.samples[g][k + 1];
                    }
                    x = self.dense_step(&x, &u0, &u1);
                }
            }
        }
        Ok(result)
    }
}

/// The fast path's recurrences, for callers that fuse their own processing of the outputs (the
/// route objectives run thousands of cushions over one ground input). From rest, with no jump at
/// t = 0 and one propagated mode r per conjugate pair or real pole,
///
/// ```text
///     η_r,0 = 0,   η_r,k+1 = decay_r η_r,k + Σ_g (now_r,g u_g,k + next_r,g u_g,k+1),
///     output o at t_k = Σ_r Re(output_o,r η_r,k),
/// ```
///
/// which is what [`TimeIntegrator::run`] computes for outputs that are not on a ground link.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalRecurrences {
    /// e^{λ_r h} of each propagated mode.
    pub decay: Vec<Complex64>,
    /// `[r][g]`: the coefficient of u_g,k in the update of mode r.
    pub now: Vec<Vec<Complex64>>,
    /// `[r][g]`: the coefficient of u_g,k+1.
    pub next: Vec<Vec<Complex64>>,
    /// `[o][r]`: weight · λ_r^p · φ_r(o), p = 0, 1, 2 for displacement, velocity, acceleration.
    pub output: Vec<Vec<Complex64>>,
    /// Whether mode r is a real pole (its coefficients are real).
    pub real: Vec<bool>,
}

impl TimeIntegrator {
    /// The modal recurrences of `quantity` at `outputs`, when the modal path is in use and no
    /// output is the acceleration of a mass on a ground link (whose direct ground term the
    /// recurrences leave out); None otherwise (use [`TimeIntegrator::run`]).
    pub fn modal_recurrences(
        &self,
        outputs: &[usize],
        quantity: Quantity,
    ) -> Option<ModalRecurrences> {
        let m = self.modal.as_ref()?;
        if quantity == Quantity::Acceleration
            && outputs
                .iter()
                .any(|&o| self.system.ground_inputs.iter().any(|g| g.dof == o))
        {
            return None;
        }
        let power = match quantity {
            Quantity::Displacement => 0,
            Quantity::Velocity => 1,
            Quantity::Acceleration => 2,
        };
        Some(ModalRecurrences {
            decay: m.decay.clone(),
            now: m.now.clone(),
            next: m.next.clone(),
            output: outputs
                .iter()
                .map(|&o| {
                    (0..m.lambda.len())
                        .map(|r| m.weight[r] * m.lambda[r].powi(power) * m.shapes[r][o])
                        .collect()
                })
                .collect(),
            real: m.lambda.iter().map(|l| l.im == 0.0).collect(),
        })
    }
}

/// Φ, Γ_u and Γ_d from the exponential of the augmented state matrix (module documentation).
fn dense_map(system: &System, h: f64) -> Result<Dense> {
    let n = system.dofs();
    let m = system.ground_inputs.len();
    let size = 2 * n + 2 * m;
    let mut aug = DMatrix::<f64>::zeros(size, size);
    for i in 0..n {
        aug[(i, n + i)] = 1.0;
        for j in 0..n {
            aug[(n + i, j)] = -system.stiffness[(i, j)] / system.mass_kg[i];
            aug[(n + i, n + j)] = -system.damping[(i, j)] / system.mass_kg[i];
        }
    }
    for (g, input) in system.ground_inputs.iter().enumerate() {
        let mass = system.mass_kg[input.dof];
        aug[(n + input.dof, 2 * n + g)] = input.stiffness_n_per_m / mass;
        aug[(n + input.dof, 2 * n + m + g)] = input.damping_n_s_per_m / mass;
        aug[(2 * n + g, 2 * n + m + g)] = 1.0;
    }
    let e = (aug * h).exp();
    if e.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "the matrix exponential at a time step of {h} s is not finite"
        )));
    }
    Ok(Dense {
        phi: e.view((0, 0), (2 * n, 2 * n)).into_owned(),
        gamma_u: e.view((0, 2 * n), (2 * n, m)).into_owned(),
        gamma_d: e.view((0, 2 * n + m), (2 * n, m)).into_owned(),
    })
}

// ---- Sampling rules (used by `simulate` and by the route objectives) ----

/// The most samples one simulation may hold (about 1 GB of output text at the limit).
pub const MAX_SAMPLES: usize = 20_000_000;

/// Default sample rate ≥ this many times the top of the band.
pub const BAND_FACTOR_DEFAULT: f64 = 20.0;
/// Refused below this many times the top of the band.
pub const BAND_FACTOR_MIN: f64 = 8.0;
/// Default samples across the shortest feature.
pub const FEATURE_SAMPLES_DEFAULT: f64 = 10.0;
/// Refused below this many samples across the shortest feature.
pub const FEATURE_SAMPLES_MIN: f64 = 4.0;

/// The smallest of 1, 2, 5 × 10^k not below `x`.
fn nice_ceiling(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|&r| r >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade)
}

/// The default sample rate and the lowest one accepted (Hz) for a band top, a speed and the
/// profile's shortest feature.
pub fn sample_rate_rules(
    band_top_hz: f64,
    speed_m_s: f64,
    shortest_feature_m: Option<f64>,
) -> (f64, f64) {
    let crossing = shortest_feature_m.map(|l| speed_m_s / l);
    let default = (BAND_FACTOR_DEFAULT * band_top_hz)
        .max(crossing.map_or(0.0, |c| FEATURE_SAMPLES_DEFAULT * c));
    let minimum =
        (BAND_FACTOR_MIN * band_top_hz).max(crossing.map_or(0.0, |c| FEATURE_SAMPLES_MIN * c));
    (nice_ceiling(default), minimum)
}
