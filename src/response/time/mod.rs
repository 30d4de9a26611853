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
use crate::response::modal::ModalExpansion;
use crate::response::Quantity;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

mod kernel;

use kernel::{lanes, HotLoop, ModalState};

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

impl GroundMotion<'_> {
    /// The samples under each input, after checking that there is one series per ground input
    /// of the system (`inputs`), all of one length and not empty, and that `initial` is a state
    /// of its `dofs` DOFs: the integrators' one check of what they are given.
    pub(crate) fn checked_samples(
        &self,
        inputs: usize,
        initial: &InitialState,
        dofs: usize,
    ) -> Result<usize> {
        if self.samples.len() != inputs {
            return Err(Error::Numerical(format!(
                "{} ground inputs given for {} ground links",
                self.samples.len(),
                inputs
            )));
        }
        let samples = self.samples.first().map_or(0, |s| s.len());
        if samples == 0 || self.samples.iter().any(|s| s.len() != samples) {
            return Err(Error::Numerical(
                "the ground inputs are empty or of unequal length".into(),
            ));
        }
        if initial.displacement_m.len() != dofs || initial.velocity_m_s.len() != dofs {
            return Err(Error::Numerical(
                "the initial state has the wrong size".into(),
            ));
        }
        Ok(samples)
    }

    /// The ground's velocity under input `g` at sample `k` of step `step_s`, m/s: the mean of
    /// the slopes on either side (the one side at the ends, 0 for a single sample). The velocity
    /// of a first-order hold jumps at a sample; its mean is what the damper of a ground link
    /// sees there in every output of the time domain.
    pub fn velocity_m_s(&self, g: usize, k: usize, step_s: f64) -> f64 {
        let u = self.samples[g];
        match (k > 0, k + 1 < u.len()) {
            (true, true) => 0.5 * ((u[k] - u[k - 1]) / step_s + (u[k + 1] - u[k]) / step_s),
            (true, false) => (u[k] - u[k - 1]) / step_s,
            (false, true) => (u[k + 1] - u[k]) / step_s,
            (false, false) => 0.0,
        }
    }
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
                    .at(Location::of(crate::error::Input::SampleRate))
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
        let inputs = self.inputs();
        let samples = ground.checked_samples(inputs, initial, self.system.dofs())?;
        // The ground's jump at t = 0 under each input, from its height before.
        let jumps: Vec<f64> = match &ground.before_m {
            Some(before) => (0..inputs)
                .map(|g| ground.samples[g][0] - before[g])
                .collect(),
            None => vec![0.0; inputs],
        };
        let run = Run {
            initial,
            ground,
            jumps: &jumps,
            outputs,
            quantity,
            samples,
        };
        Ok(match &self.modal {
            Some(m) => self.run_modal(m, &run),
            None => self.run_dense(&run),
        })
    }

    /// M⁻¹ f(t_k) at DOF `o`: the ground links' force on its mass at sample k, over its mass
    /// (the part of a grounded mass's acceleration that the modal sum does not carry).
    fn ground_acceleration(&self, ground: &GroundMotion<'_>, o: usize, k: usize) -> f64 {
        let mut f = 0.0;
        for (g, input) in self.system.ground_inputs.iter().enumerate() {
            if input.dof == o {
                f += input.stiffness_n_per_m * ground.samples[g][k]
                    + input.damping_n_s_per_m * ground.velocity_m_s(g, k, self.step_s);
            }
        }
        f / self.system.mass_kg[o]
    }

    /// The modal path: the start in modal coordinates (with the jump's impulse), the hot loop's
    /// tables, its run, and M⁻¹ f(t_k) added to the accelerations of masses on ground links.
    fn run_modal(&self, m: &Modal, run: &Run<'_, '_>) -> Vec<Vec<f64>> {
        let (ground, outputs, initial) = (run.ground, run.outputs, run.initial);
        let mut eta = Self::to_modal(
            m,
            &self.system,
            &initial.displacement_m,
            &initial.velocity_m_s,
        );
        for (r, e) in eta.iter_mut().enumerate() {
            for (g, jump) in run.jumps.iter().enumerate() {
                *e += m.impulse[r][g] * jump;
            }
        }
        let power = match run.quantity {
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
        let (distinct, group_of) = distinct_inputs(ground);
        let signals: Vec<&[f64]> = distinct.iter().map(|&d| ground.samples[d]).collect();
        let (hot, start) = hot_loop(m, &eta, &coeff, &group_of, &signals, run.samples);
        let mut result = hot.run(start, outputs.len());
        // M⁻¹ f(t_k) of the outputs on ground links, added after the modal sum.
        if run.quantity == Quantity::Acceleration {
            for (j, o) in result.iter_mut().enumerate() {
                if self
                    .system
                    .ground_inputs
                    .iter()
                    .any(|g| g.dof == outputs[j])
                {
                    for (k, v) in o.iter_mut().enumerate() {
                        *v += self.ground_acceleration(ground, outputs[j], k);
                    }
                }
            }
        }
        result
    }

    /// The dense path: the state stepped by the matrix exponential's map, one sample at a time.
    fn run_dense(&self, run: &Run<'_, '_>) -> Vec<Vec<f64>> {
        let (n, ground, outputs, quantity) =
            (self.system.dofs(), run.ground, run.outputs, run.quantity);
        let inputs = self.inputs();
        let mut x: Vec<f64> = run
            .initial
            .displacement_m
            .iter()
            .chain(&run.initial.velocity_m_s)
            .copied()
            .collect();
        // A jump of the ground at t = 0: the links' damping gives the velocity an impulse.
        for (g, input) in self.system.ground_inputs.iter().enumerate() {
            x[n + input.dof] +=
                input.damping_n_s_per_m * run.jumps[g] / self.system.mass_kg[input.dof];
        }
        let mut result = vec![Vec::with_capacity(run.samples); outputs.len()];
        let mut u0 = vec![0.0; inputs];
        let mut u1 = vec![0.0; inputs];
        for k in 0..run.samples {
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
                            + self.ground_acceleration(ground, o, k)
                    }
                });
            }
            if k + 1 == run.samples {
                break;
            }
            for g in 0..inputs {
                u0[g] = ground.samples[g][k];
                u1[g] = ground.samples[g][k + 1];
            }
            x = self.dense_step(&x, &u0, &u1);
        }
        result
    }
}

/// What one [`TimeIntegrator::run`] is asked, checked.
struct Run<'r, 'g> {
    initial: &'r InitialState,
    ground: &'r GroundMotion<'g>,
    /// The ground's jump at t = 0 under each input, m.
    jumps: &'r [f64],
    outputs: &'r [usize],
    quantity: Quantity,
    samples: usize,
}

/// The ground inputs with distinct samples (every ground link without wheels shares one), and
/// the index among them of each input's samples.
fn distinct_inputs(ground: &GroundMotion<'_>) -> (Vec<usize>, Vec<usize>) {
    let mut distinct: Vec<usize> = Vec::new();
    let group_of: Vec<usize> = (0..ground.samples.len())
        .map(|g| {
            let same = |d: usize| {
                let (a, b) = (ground.samples[d], ground.samples[g]);
                std::ptr::eq(a, b) || a == b
            };
            match distinct.iter().position(|&d| same(d)) {
                Some(i) => i,
                None => {
                    distinct.push(g);
                    distinct.len() - 1
                }
            }
        })
        .collect();
    (distinct, group_of)
}

/// The hot loop's tables from the modal map `m`: real poles in real arithmetic (their shapes
/// and coordinates are real), pairs in complex with real and imaginary parts apart, each in
/// lane groups, the inputs with the same samples merged (`group_of`, one group per signal of
/// `signals`), and each output's coefficients `coeff[j][r]`; and the start `eta` in the same
/// layout. The loop is then a few multiply-adds per mode and sample over contiguous arrays, the
/// modes of one sample independent of each other.
fn hot_loop<'a>(
    m: &Modal,
    eta: &[Complex64],
    coeff: &[Vec<Complex64>],
    group_of: &[usize],
    signals: &'a [&'a [f64]],
    samples: usize,
) -> (HotLoop<'a>, ModalState) {
    let groups = signals.len();
    let count = m.decay.len();
    let merged = |table: &Vec<Vec<Complex64>>, r: usize, group: usize| -> Complex64 {
        (0..group_of.len())
            .filter(|&g| group_of[g] == group)
            .map(|g| table[r][g])
            .sum()
    };
    let (real, pairs): (Vec<usize>, Vec<usize>) = (0..count).partition(|&r| m.lambda[r].im == 0.0);
    // e^{λh} next + now, the input coefficient in the shifted coordinates.
    let input =
        |r: usize, group: usize| m.decay[r] * merged(&m.next, r, group) + merged(&m.now, r, group);
    let per_group = |value: &dyn Fn(usize, usize) -> f64, modes: &[usize]| {
        (0..groups)
            .map(|group| lanes(modes.iter().map(|&r| value(r, group))))
            .collect::<Vec<_>>()
    };
    let per_output = |value: &dyn Fn(usize, usize) -> f64, modes: &[usize]| {
        (0..coeff.len())
            .map(|j| lanes(modes.iter().map(|&r| value(r, j))))
            .collect::<Vec<_>>()
    };
    // Re(c η) = c.re η.re − c.im η.im.
    let feed: Vec<Vec<f64>> = coeff
        .iter()
        .map(|c| {
            (0..groups)
                .map(|group| {
                    (0..count)
                        .map(|r| (c[r] * merged(&m.next, r, group)).re)
                        .sum()
                })
                .collect()
        })
        .collect();
    let start = ModalState {
        re: lanes(real.iter().map(|&r| eta[r].re)),
        pr: lanes(pairs.iter().map(|&r| eta[r].re)),
        pi: lanes(pairs.iter().map(|&r| eta[r].im)),
    };
    let hot = HotLoop {
        decay_re: lanes(real.iter().map(|&r| m.decay[r].re)),
        decay_r: lanes(pairs.iter().map(|&r| m.decay[r].re)),
        decay_i: lanes(pairs.iter().map(|&r| m.decay[r].im)),
        input_re: per_group(&|r, g| input(r, g).re, &real),
        input_r: per_group(&|r, g| input(r, g).re, &pairs),
        input_i: per_group(&|r, g| input(r, g).im, &pairs),
        next_re: per_group(&|r, g| merged(&m.next, r, g).re, &real),
        next_r: per_group(&|r, g| merged(&m.next, r, g).re, &pairs),
        next_i: per_group(&|r, g| merged(&m.next, r, g).im, &pairs),
        out_re: per_output(&|r, j| coeff[j][r].re, &real),
        out_cr: per_output(&|r, j| coeff[j][r].re, &pairs),
        out_ci: per_output(&|r, j| -coeff[j][r].im, &pairs),
        feed,
        signals,
        samples,
    };
    (hot, start)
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
pub(crate) struct ModalRecurrences {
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

/// The cushion's compression over a run, m: its static sag under the seat and occupant (the
/// system's static equilibrium, `sag = −e·x_static` with `e` the cushion's incidence) plus the
/// dynamic travel at each sample, the lower end's displacement (a DOF, or the ground under the
/// cushion's own link when it stands on the ground) minus the upper end's. The one rule of the
/// time domain's compression: `simulate` reports its peak beside the cushion's thickness, and
/// the route objective `bottoming-margin` subtracts its peak from the thickness.
#[derive(Debug, Clone, PartialEq)]
pub struct CushionCompression {
    /// The static sag, m.
    pub static_sag_m: f64,
    /// The compression at each sample (sag plus dynamic travel), m.
    pub series_m: Vec<f64>,
}

impl CushionCompression {
    /// The largest compression and its sample index (the first on a tie).
    pub fn peak(&self) -> (usize, f64) {
        self.series_m
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |b, (i, &v)| if v > b.1 { (i, v) } else { b },
            )
    }
}

impl TimeIntegrator {
    /// The cushion's compression ([`CushionCompression`]) from `initial` over `ground`.
    pub fn cushion_compression(
        &self,
        initial: &InitialState,
        ground: &GroundMotion<'_>,
    ) -> Result<CushionCompression> {
        let system = &self.system;
        let static_sag_m = system.static_sag_m()?;
        let (upper, lower) = (system.cushion.upper, system.cushion.lower);
        let upper = upper.ok_or_else(|| {
            Error::Numerical("the cushion link has no mass at its upper end".into())
        })?;
        let mut shown = vec![upper];
        shown.extend(lower);
        let disp = self.run(initial, ground, &shown, Quantity::Displacement)?;
        let under: &[f64] = match lower {
            Some(_) => &disp[1],
            None => {
                let g = system
                    .ground_inputs
                    .iter()
                    .position(|g| g.link == system.cushion.link)
                    .ok_or_else(|| {
                        Error::Numerical(
                            "the cushion's lower end is neither a mass nor the ground".into(),
                        )
                    })?;
                ground.samples[g]
            }
        };
        let top = &disp[0];
        let series_m = top
            .iter()
            .zip(under)
            .map(|(t, u)| static_sag_m + u - t)
            .collect();
        Ok(CushionCompression {
            static_sag_m,
            series_m,
        })
    }
}

impl TimeIntegrator {
    /// The modal recurrences of `quantity` at `outputs`, when the modal path is in use and no
    /// output is the acceleration of a mass on a ground link (whose direct ground term the
    /// recurrences leave out); None otherwise (use [`TimeIntegrator::run`]).
    pub(crate) fn modal_recurrences(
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

#[cfg(test)]
mod tests {
    use super::*;

    // The modal hot loop (split into two halves run at once) against the plain sequential
    // recurrences and the matrix exponential.
    use crate::load::profile::iso8608_realisation;
    use crate::load::road::RoadClass;
    use crate::model::Model;

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |a, x| a.max(x.abs()))
    }

    fn worst_relative(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        let diff = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        diff / max_abs(b)
    }

    /// The recurrences of `modal_recurrences` stepped one sample at a time in complex arithmetic,
    /// every input on its own (no merging, no split, no reordering): the reference.
    #[allow(clippy::needless_range_loop)] // index loops mirror the recurrences
    fn sequential(
        integrator: &TimeIntegrator,
        inputs: &[&[f64]],
        outputs: &[usize],
        quantity: Quantity,
    ) -> Vec<Vec<f64>> {
        let rec = integrator.modal_recurrences(outputs, quantity).unwrap();
        let modes = rec.decay.len();
        let samples = inputs[0].len();
        let mut eta = vec![Complex64::default(); modes];
        let mut out = vec![Vec::with_capacity(samples); outputs.len()];
        for k in 0..samples {
            for (o, series) in out.iter_mut().enumerate() {
                series.push((0..modes).map(|r| (rec.output[o][r] * eta[r]).re).sum());
            }
            if k + 1 == samples {
                break;
            }
            for r in 0..modes {
                let mut v = rec.decay[r] * eta[r];
                for (g, u) in inputs.iter().enumerate() {
                    v += rec.now[r][g] * u[k] + rec.next[r][g] * u[k + 1];
                }
                eta[r] = v;
            }
        }
        out
    }

    /// A rough road long enough to be split (2^17 + 123 samples at 2 kHz), and the same road a
    /// wheelbase later as a second, different input.
    fn road(samples: usize) -> (Vec<f64>, Vec<f64>) {
        let z = iso8608_realisation(RoadClass::D, 20.0, (0.5, 80.0), 5e-4, 11, 0);
        let u: Vec<f64> = (0..samples).map(|k| z[k % z.len()]).collect();
        let delay = 977;
        let w: Vec<f64> = (0..samples)
            .map(|k| if k < delay { 0.0 } else { u[k - delay] })
            .collect();
        (u, w)
    }

    #[test]
    fn the_split_hot_loop_is_the_sequential_recurrence_to_rounding() {
        let model = Model::built_in("weerapong2021").unwrap();
        let system = System::assemble(&model);
        let integrator = TimeIntegrator::new(&system, 1.0 / 2000.0).unwrap();
        assert_eq!(integrator.propagation(), Propagation::Modal);
        let samples = (1 << 17) + 123;
        let (u, w) = road(samples);
        // The masses off the ground links (their accelerations have no direct ground term).
        let free: Vec<usize> = (0..system.dofs())
            .filter(|&o| system.ground_inputs.iter().all(|g| g.dof != o))
            .collect();
        assert!(free.len() >= 7);
        // Both tires on one trace (merged into one input) and on two different ones.
        for inputs in [
            vec![u.as_slice(), u.as_slice()],
            vec![u.as_slice(), w.as_slice()],
        ] {
            let ground = GroundMotion {
                samples: inputs.clone(),
                before_m: None,
            };
            for q in [
                Quantity::Displacement,
                Quantity::Velocity,
                Quantity::Acceleration,
            ] {
                let fast = integrator
                    .run(&InitialState::rest(system.dofs()), &ground, &free, q)
                    .unwrap();
                let reference = sequential(&integrator, &inputs, &free, q);
                for (o, (a, b)) in free.iter().zip(fast.iter().zip(&reference)) {
                    // Two summation orders of the same ~20 terms over 10^5 steps of a stable
                    // recurrence: rounding is a few hundred ε of the signal; 1e-12 allows 4500 ε.
                    let e = worst_relative(a, b);
                    assert!(e <= 1e-12, "{} {}: {e:e}", model.masses()[*o].id, q.name());
                }
            }
        }
    }

    #[test]
    fn the_split_is_invisible_at_the_half_way_sample_and_from_an_initial_state() {
        // All outputs (the chassis' acceleration has the direct ground term), from a displaced and
        // moving start: the long (split) record's first samples equal a short (unsplit) record's,
        // and the whole long record agrees with the matrix exponential.
        let model = Model::built_in("weerapong2021").unwrap();
        let system = System::assemble(&model);
        let h = 1.0 / 2000.0;
        let modal = TimeIntegrator::new(&system, h).unwrap();
        let dense = TimeIntegrator::with_propagation(&system, h, Propagation::Dense).unwrap();
        let n = system.dofs();
        let initial = InitialState {
            displacement_m: (0..n).map(|i| 1e-3 * (i as f64 - 3.0)).collect(),
            velocity_m_s: (0..n).map(|i| 2e-2 * (0.7 * i as f64).sin()).collect(),
        };
        let samples = (1 << 17) + 1;
        let (u, w) = road(samples);
        let all: Vec<usize> = (0..n).collect();
        let short = 40_000;
        for q in [Quantity::Displacement, Quantity::Acceleration] {
            let long_ground = GroundMotion {
                samples: vec![&u, &w],
                before_m: Some(vec![0.004, -0.002]),
            };
            let short_ground = GroundMotion {
                samples: vec![&u[..short], &w[..short]],
                before_m: Some(vec![0.004, -0.002]),
            };
            let long = modal.run(&initial, &long_ground, &all, q).unwrap();
            let part = modal.run(&initial, &short_ground, &all, q).unwrap();
            let reference = dense.run(&initial, &long_ground, &all, q).unwrap();
            for o in 0..n {
                // The last sample of the short record is its end (a one-sided ground slope in
                // the chassis' acceleration), so it is left out.
                let e = worst_relative(&long[o][..short - 1], &part[o][..short - 1]);
                assert!(
                    e <= 1e-12,
                    "{} {} split vs unsplit: {e:e}",
                    model.masses()[o].id,
                    q.name()
                );
                // The modal and dense maps differ by their own discretisation rounding (the modal
                // map is checked against the dense one to 1e-9 when built).
                let e = worst_relative(&long[o], &reference[o]);
                assert!(
                    e <= 1e-9,
                    "{} {} vs dense: {e:e}",
                    model.masses()[o].id,
                    q.name()
                );
            }
        }
    }
}
