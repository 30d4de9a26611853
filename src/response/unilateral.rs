//! Time response with the contacts that only push: every ground link (a tyre) and the cushion,
//! integrated exactly piece by piece between the instants where a contact engages or releases.
//!
//! The linear model ([`crate::response::time`]) lets a tyre pull the wheel down and the cushion
//! pull the seat down. Here each contact j (a link with stiffness k_j and damping c_j, its
//! incidence e_j: +1 on its upper mass, −1 on its lower mass, the ground under a ground link
//! entering as the input u_g) has the total indentation and force
//!
//! ```text
//!     δ_j = δ_j,static + u_g − e_jᵀ y,   δ̇_j = u̇_g − e_jᵀ ẏ,   F_j = k_j δ_j + c_j δ̇_j,
//! ```
//!
//! (y the deviation from the static equilibrium under gravity, δ_j,static the link's static
//! compression, k_j δ_j,static its static share of the weight) and is **engaged** iff δ_j > 0 and
//! F_j > 0: the unilateral Kelvin–Voigt rule of the cushion drop test ([`crate::identify::drop`];
//! force max(0, k x + c ẋ) while x > 0, none otherwise). Both conditions are one switching
//! function, φ_j = min(δ_j, F_j/k_j) > 0. An engaged contact acts as in the linear model; a
//! released one carries no force, which in deviation coordinates is the constant force
//! −k_j δ_j,static e_j (the share of the weight it held is gone, and the masses above it fall).
//!
//! Within one engagement pattern P the system is linear with a constant force,
//!
//! ```text
//!     M ÿ + C_P ẏ + K_P y = Σ_{g engaged} (k_g u_g + c_g u̇_g) + f_P,
//!     C_P = C − Σ_{j released} c_j e_j e_jᵀ,  K_P likewise,  f_P = −Σ_{j released} k_j δ_j,static e_j,
//! ```
//!
//! and with the piecewise-linear ground (u̇ constant between samples) the augmented state
//! w = (y, ẏ, u, u̇, 1) obeys ẇ = A_P w exactly, so w(t + τ) = exp(τ A_P) w(t) for any τ inside
//! a step. The matrices exp(2⁻ʲ h A_P), j = 0 … [`SWITCH_LEVELS`], are built lazily, once per
//! pattern met, each by its own matrix exponential. After each step the pattern is judged
//! again; where it differs, the switching instant in the step is located by bisection on the
//! exact sub-step propagation, to 2⁻³⁰ of the step: the bisection advances by the halving
//! sub-steps 2⁻ʲ h, one matrix-vector product each, never a new exponential. The state is
//! propagated exactly to just past the switch, the pattern switched, and the rest of the step
//! (a sum of the same sub-steps) propagated in the new pattern. The pattern is also judged at
//! the middle of each step, so a contact that releases and engages again within one step is not
//! missed unless both happen within the same half step.
//!
//! At a release (F_j = 0) the accelerations are continuous; at an engagement (δ_j = 0 with
//! δ̇_j > 0) the damper's force jumps to c_j δ̇_j: the landing is inelastic only through the
//! damper. Contact surfaces are massless (the model's masses are all there is). A contact that
//! would switch more than [`MAX_SWITCHES_PER_STEP`] times within one step (a sliding contact,
//! chattering) is refused with an error, never integrated on.
//!
//! Outputs at the samples are those of the linear integrator: displacement, velocity and
//! acceleration, the acceleration with the ground velocity the mean of the slopes either side
//! and with each contact's force as the rule gives it at the sample (a released contact's
//! missing share of the weight included). With every contact engaged throughout, the run is the
//! linear [`crate::response::time::Propagation::Dense`] integrator's to rounding.

use crate::error::{Error, Input, InputError, Location, Result};
use crate::model::system::System;
use crate::response::time::{GroundMotion, InitialState};
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;

/// The switching instant is located to 2^−SWITCH_LEVELS of the step (9.3e-10 of it: 0.47 ps of
/// a 0.5 ms step), just after the instant.
pub const SWITCH_LEVELS: usize = 30;

/// More switches than this within one step are refused as chattering.
pub const MAX_SWITCHES_PER_STEP: usize = 32;

/// Estimated seconds per sample and per entry of the augmented step matrix of a unilateral run
/// (its step is a matrix-vector product of the augmented size squared, and the switching
/// functions, and the rare switches): an upper estimate for the budget check, 4.2 µs a sample
/// for the 9-DOF model with two tyres against 2.5–2.7 µs measured (docs/performance.md).
pub const SECONDS_PER_SAMPLE_ENTRY: f64 = 8e-9;

/// One contact that only pushes.
#[derive(Debug, Clone, PartialEq)]
pub struct UnilateralContact {
    /// Index into the model's links.
    pub link: usize,
    /// The ground input under it (index into [`System::ground_inputs`]), for a ground link.
    pub ground: Option<usize>,
    /// Its incidence: +1 on the upper mass, −1 on the lower mass.
    pub incidence: DVector<f64>,
    /// Stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping, N·s/m.
    pub damping_n_s_per_m: f64,
    /// Static compression under gravity, m.
    pub static_indentation_m: f64,
}

impl UnilateralContact {
    /// Its static share of the weight, N (k δ_static).
    pub fn static_force_n(&self) -> f64 {
        self.stiffness_n_per_m * self.static_indentation_m
    }
}

/// The contacts of a system: each ground link in order, then the cushion when it is not one.
pub fn contacts_of(system: &System) -> Result<Vec<UnilateralContact>> {
    let n = system.dofs();
    let statics = system
        .static_deflection()
        .ok_or_else(|| Error::Numerical("the model has no static equilibrium".into()))?;
    let mut out = Vec::new();
    for (g, input) in system.ground_inputs.iter().enumerate() {
        let mut e = DVector::zeros(n);
        e[input.dof] = 1.0;
        out.push(UnilateralContact {
            link: input.link,
            ground: Some(g),
            incidence: e,
            stiffness_n_per_m: input.stiffness_n_per_m,
            damping_n_s_per_m: input.damping_n_s_per_m,
            static_indentation_m: -statics[input.dof],
        });
    }
    if system.cushion.lower.is_some() && system.cushion.upper.is_some() {
        let e = system.cushion_incidence();
        out.push(UnilateralContact {
            link: system.cushion.link,
            ground: None,
            static_indentation_m: -e.dot(&statics),
            incidence: e,
            stiffness_n_per_m: system.cushion.stiffness_n_per_m,
            damping_n_s_per_m: system.cushion.damping_n_s_per_m,
        });
    }
    Ok(out)
}

/// One switch of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Switch {
    /// Index into the run's contacts.
    pub contact: usize,
    /// When, s.
    pub time_s: f64,
    /// True when it engages, false when it releases.
    pub engaged: bool,
}

/// A run with unilateral contacts: every DOF's motion and every contact's force at the samples,
/// and the switches in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct UnilateralRun {
    /// The contacts, in the order of [`contacts_of`].
    pub contacts: Vec<UnilateralContact>,
    /// `displacement_m[dof][k]`, m.
    pub displacement_m: Vec<Vec<f64>>,
    /// `velocity_m_s[dof][k]`, m/s.
    pub velocity_m_s: Vec<Vec<f64>>,
    /// `acceleration_m_s2[dof][k]`, m/s².
    pub acceleration_m_s2: Vec<Vec<f64>>,
    /// `indentation_m[contact][k]`: total indentation δ (static plus dynamic; negative: a gap).
    pub indentation_m: Vec<Vec<f64>>,
    /// `force_n[contact][k]`: the force it carries, N (≥ 0; zero when released).
    pub force_n: Vec<Vec<f64>>,
    /// Whether each contact is engaged at t = 0 (before any switch).
    pub engaged_at_start: Vec<bool>,
    /// The switches, in time order.
    pub switches: Vec<Switch>,
}

impl UnilateralRun {
    /// The spells each contact is released: (start, duration), s, over a run of `duration_s`.
    pub fn released_spells(&self, contact: usize, duration_s: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut since = (!self.engaged_at_start[contact]).then_some(0.0);
        for s in self.switches.iter().filter(|s| s.contact == contact) {
            match (s.engaged, since) {
                (false, None) => since = Some(s.time_s),
                (true, Some(t0)) => {
                    out.push((t0, s.time_s - t0));
                    since = None;
                }
                _ => {}
            }
        }
        if let Some(t0) = since {
            out.push((t0, (duration_s - t0).max(0.0)));
        }
        out
    }
}

/// One engagement pattern's matrices.
struct Pattern {
    /// exp(2⁻ʲ h A_P), j = 0 … [`SWITCH_LEVELS`]: the step, its half, and so on.
    sub_steps: Vec<DMatrix<f64>>,
    stiffness: DMatrix<f64>,
    damping: DMatrix<f64>,
    force: DVector<f64>,
}

/// The piecewise-linear integrator with unilateral contacts at one time step.
pub struct UnilateralIntegrator {
    system: System,
    step_s: f64,
    contacts: Vec<UnilateralContact>,
    patterns: HashMap<Vec<bool>, Pattern>,
    link_ids: Vec<String>,
}

/// The estimated seconds of a unilateral run of `samples` samples on `system` (for the budget).
pub fn estimated_seconds(system: &System, samples: usize) -> f64 {
    let size = augmented_size(system) as f64;
    samples as f64 * size * size * SECONDS_PER_SAMPLE_ENTRY
}

fn augmented_size(system: &System) -> usize {
    2 * system.dofs() + 2 * system.ground_inputs.len() + 1
}

impl UnilateralIntegrator {
    /// The integrator of `system` at `step_s`; refused when the system has no ground link or a
    /// contact without stiffness. `link_ids` name the model's links in messages (by index).
    pub fn new(
        system: &System,
        step_s: f64,
        link_ids: Vec<String>,
    ) -> Result<UnilateralIntegrator> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(
                InputError::new(format!("the time step must be positive, got {step_s} s"))
                    .at(Location::of(Input::SampleRate))
                    .hint("give a positive, finite sample rate")
                    .into(),
            );
        }
        if system.ground_inputs.is_empty() {
            return Err(InputError::new(
                "unilateral contacts need a link to the ground, and this model has none",
            )
            .at(Location::of(Input::Contact))
            .hint("use the linear contacts, or a model with its tyres linked to the ground")
            .into());
        }
        let contacts = contacts_of(system)?;
        if let Some(c) = contacts
            .iter()
            .find(|c| !(c.stiffness_n_per_m > 0.0 && c.stiffness_n_per_m.is_finite()))
        {
            return Err(InputError::new(format!(
                "a unilateral contact needs a positive stiffness, and link `{}` has {} N/m",
                link_ids
                    .get(c.link)
                    .cloned()
                    .unwrap_or_else(|| c.link.to_string()),
                c.stiffness_n_per_m
            ))
            .at(Location::of(Input::Contact))
            .hint("use the linear contacts, or give the link a stiffness")
            .into());
        }
        Ok(UnilateralIntegrator {
            system: system.clone(),
            step_s,
            contacts,
            patterns: HashMap::new(),
            link_ids,
        })
    }

    /// The contacts, in the order of [`contacts_of`].
    pub fn contacts(&self) -> &[UnilateralContact] {
        &self.contacts
    }

    /// The augmented matrix A_P of a pattern (module documentation) and its pieces.
    fn pattern(&self, engaged: &[bool]) -> Result<Pattern> {
        let s = &self.system;
        let n = s.dofs();
        let m = s.ground_inputs.len();
        let size = augmented_size(s);
        let mut k = s.stiffness.clone();
        let mut c = s.damping.clone();
        let mut force = DVector::zeros(n);
        let mut grounded = vec![true; m];
        for (j, contact) in self.contacts.iter().enumerate() {
            if engaged[j] {
                continue;
            }
            let e = &contact.incidence;
            k -= (e * e.transpose()) * contact.stiffness_n_per_m;
            c -= (e * e.transpose()) * contact.damping_n_s_per_m;
            force -= e * contact.static_force_n();
            if let Some(g) = contact.ground {
                grounded[g] = false;
            }
        }
        let mut a = DMatrix::<f64>::zeros(size, size);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -k[(i, j)] / s.mass_kg[i];
                a[(n + i, n + j)] = -c[(i, j)] / s.mass_kg[i];
            }
            a[(n + i, size - 1)] = force[i] / s.mass_kg[i];
        }
        for (g, input) in s.ground_inputs.iter().enumerate() {
            let mass = s.mass_kg[input.dof];
            if grounded[g] {
                a[(n + input.dof, 2 * n + g)] = input.stiffness_n_per_m / mass;
                a[(n + input.dof, 2 * n + m + g)] = input.damping_n_s_per_m / mass;
            }
            a[(2 * n + g, 2 * n + m + g)] = 1.0;
        }
        let sub_steps = (0..=SWITCH_LEVELS)
            .map(|j| exponential(&a, self.step_s / (1u64 << j) as f64))
            .collect::<Result<Vec<_>>>()?;
        Ok(Pattern {
            sub_steps,
            stiffness: k,
            damping: c,
            force,
        })
    }

    /// The switching function φ_j = min(δ_j, F_j/k_j) of each contact, at augmented state `w`.
    fn switching(&self, w: &DVector<f64>) -> Vec<(f64, f64, f64)> {
        let n = self.system.dofs();
        let m = self.system.ground_inputs.len();
        self.contacts
            .iter()
            .map(|c| {
                let (mut d, mut v) = (c.static_indentation_m, 0.0);
                if let Some(g) = c.ground {
                    d += w[2 * n + g];
                    v += w[2 * n + m + g];
                }
                for i in 0..n {
                    let e = c.incidence[i];
                    if e != 0.0 {
                        d -= e * w[i];
                        v -= e * w[n + i];
                    }
                }
                let f = c.stiffness_n_per_m * d + c.damping_n_s_per_m * v;
                (d.min(f / c.stiffness_n_per_m), d, f)
            })
            .collect()
    }

    fn engaged(&self, w: &DVector<f64>) -> Vec<bool> {
        self.switching(w).iter().map(|s| s.0 > 0.0).collect()
    }

    fn ensure(&mut self, engaged: &[bool]) -> Result<()> {
        if !self.patterns.contains_key(engaged) {
            let p = self.pattern(engaged)?;
            self.patterns.insert(engaged.to_vec(), p);
        }
        Ok(())
    }

    /// Every DOF's motion and every contact's force at the samples of `ground`, from `initial`
    /// (a state from the static equilibrium; a lifted one starts with its contacts released).
    pub fn run(
        &mut self,
        initial: &InitialState,
        ground: &GroundMotion<'_>,
    ) -> Result<UnilateralRun> {
        let n = self.system.dofs();
        let m = self.system.ground_inputs.len();
        let nc = self.contacts.len();
        let size = augmented_size(&self.system);
        let samples = ground.checked_samples(m, initial, n)?;
        let h = self.step_s;
        let slope = |g: usize, k: usize| ground.velocity_m_s(g, k, h);
        let mut w = DVector::<f64>::zeros(size);
        for i in 0..n {
            w[i] = initial.displacement_m[i];
            w[n + i] = initial.velocity_m_s[i];
        }
        w[size - 1] = 1.0;
        for g in 0..m {
            w[2 * n + g] = ground.samples[g][0];
            w[2 * n + m + g] = if samples > 1 {
                (ground.samples[g][1] - ground.samples[g][0]) / h
            } else {
                0.0
            };
        }
        let mut engaged = self.engaged(&w);
        let engaged_at_start = engaged.clone();
        // A ground height before t = 0 that differs from the first sample: the damping of each
        // engaged ground link gives the velocity an impulse (as the linear integrator).
        if let Some(before) = &ground.before_m {
            for (j, c) in self.contacts.iter().enumerate() {
                if let (Some(g), true) = (c.ground, engaged[j]) {
                    let dof = self.system.ground_inputs[g].dof;
                    w[n + dof] += c.damping_n_s_per_m * (ground.samples[g][0] - before[g])
                        / self.system.mass_kg[dof];
                }
            }
        }
        let mut out = UnilateralRun {
            contacts: self.contacts.clone(),
            displacement_m: vec![Vec::with_capacity(samples); n],
            velocity_m_s: vec![Vec::with_capacity(samples); n],
            acceleration_m_s2: vec![Vec::with_capacity(samples); n],
            indentation_m: vec![Vec::with_capacity(samples); nc],
            force_n: vec![Vec::with_capacity(samples); nc],
            engaged_at_start,
            switches: Vec::new(),
        };
        // Time within a step in ticks of 2⁻³⁰ h: every sub-step is a whole number of them.
        let whole_step: u64 = 1 << SWITCH_LEVELS;
        let tick = h / whole_step as f64;
        for k in 0..samples {
            // The outputs at t_k, with the ground velocity the mean of the slopes either side.
            let mut at = w.clone();
            for g in 0..m {
                at[2 * n + g] = ground.samples[g][k];
                at[2 * n + m + g] = slope(g, k);
            }
            let judged = self.switching(&at);
            let here: Vec<bool> = judged.iter().map(|s| s.0 > 0.0).collect();
            self.ensure(&here)?;
            let p = &self.patterns[&here];
            let y = DVector::from_column_slice(&w.as_slice()[..n]);
            let v = DVector::from_column_slice(&w.as_slice()[n..2 * n]);
            let f = -(&p.stiffness * y) - &p.damping * v + &p.force;
            let acc = f.component_div(&self.system.mass_kg);
            for i in 0..n {
                let mut ga = 0.0;
                for (j, c) in self.contacts.iter().enumerate() {
                    if let (Some(g), true) = (c.ground, here[j]) {
                        let input = &self.system.ground_inputs[g];
                        if input.dof == i {
                            ga += input.stiffness_n_per_m * ground.samples[g][k]
                                + input.damping_n_s_per_m * slope(g, k);
                        }
                    }
                }
                out.displacement_m[i].push(w[i]);
                out.velocity_m_s[i].push(w[n + i]);
                out.acceleration_m_s2[i].push(acc[i] + ga / self.system.mass_kg[i]);
            }
            for (j, &(_, d, f)) in judged.iter().enumerate() {
                out.indentation_m[j].push(d);
                out.force_n[j].push(if here[j] { f } else { 0.0 });
            }
            if k + 1 == samples {
                break;
            }
            // The step from t_k to t_k+1: the ground at u_k with the slope of the step.
            for g in 0..m {
                w[2 * n + g] = ground.samples[g][k];
                w[2 * n + m + g] = (ground.samples[g][k + 1] - ground.samples[g][k]) / h;
            }
            let t0 = k as f64 * h;
            let mut elapsed: u64 = 0;
            let mut located = 0;
            let mut switched = vec![false; nc];
            loop {
                let now = self.engaged(&w);
                for j in 0..nc {
                    if now[j] != engaged[j] {
                        switched[j] = true;
                        out.switches.push(Switch {
                            contact: j,
                            time_s: t0 + elapsed as f64 * tick,
                            engaged: now[j],
                        });
                    }
                }
                engaged = now;
                self.ensure(&engaged)?;
                let p = &self.patterns[&engaged];
                let remaining = whole_step - elapsed;
                let end = propagate(p, &w, remaining);
                let whole = elapsed == 0;
                let half = whole.then(|| &p.sub_steps[1] * &w);
                let mid_bad = half.as_ref().is_some_and(|x| self.engaged(x) != engaged);
                if !mid_bad && self.engaged(&end) == engaged {
                    w = end;
                    break;
                }
                located += 1;
                if located > MAX_SWITCHES_PER_STEP {
                    return Err(self.chatter(&switched, t0 + elapsed as f64 * tick));
                }
                // The switch: the last tick before it, from the start of the known-good part by
                // the halving sub-steps (bisection; the pattern is judged where it differs).
                let (mut lo, mut w_lo, bound) = match half {
                    Some(x) if !mid_bad => (whole_step / 2, x, whole_step),
                    Some(_) => (0, w.clone(), whole_step / 2),
                    None => (0, w.clone(), remaining),
                };
                for j in 1..=SWITCH_LEVELS {
                    let s = whole_step >> j;
                    if lo + s < bound {
                        let probe = &p.sub_steps[j] * &w_lo;
                        if self.engaged(&probe) == engaged {
                            lo += s;
                            w_lo = probe;
                        }
                    }
                }
                // Just past it, one tick on.
                if lo + 1 >= remaining {
                    w = end;
                    break;
                }
                w = &p.sub_steps[SWITCH_LEVELS] * &w_lo;
                elapsed += lo + 1;
            }
        }
        if out
            .displacement_m
            .iter()
            .chain(&out.velocity_m_s)
            .chain(&out.acceleration_m_s2)
            .any(|s| s.iter().any(|v| !v.is_finite()))
        {
            return Err(Error::Numerical(
                "the unilateral integration gave a value that is not finite".into(),
            ));
        }
        Ok(out)
    }

    /// The refusal of a step in which the contacts marked in `switched` switched more than
    /// [`MAX_SWITCHES_PER_STEP`] times, at `t` s.
    fn chatter(&self, switched: &[bool], t: f64) -> Error {
        let which: Vec<String> = (0..self.contacts.len())
            .filter(|&j| switched[j])
            .map(|j| {
                let l = self.contacts[j].link;
                format!(
                    "`{}`",
                    self.link_ids
                        .get(l)
                        .cloned()
                        .unwrap_or_else(|| l.to_string())
                )
            })
            .collect();
        InputError::new(format!(
            "the unilateral contacts chatter at {} s: {} switched more than {} times within one sample step, so the contact neither holds nor releases (a sliding contact the piecewise-linear integration cannot follow)",
            crate::units::significant(t, 6),
            which.join(", "),
            MAX_SWITCHES_PER_STEP
        ))
        .at(Location::of(Input::Contact))
        .hint("use the linear contacts for this profile, or a profile whose steps are not as sharp")
        .into()
    }
}

/// The state `w` propagated by `ticks` of 2⁻³⁰ h in pattern `p`: the sub-steps of the binary
/// expansion of `ticks`, largest first.
fn propagate(p: &Pattern, w: &DVector<f64>, ticks: u64) -> DVector<f64> {
    let mut out = w.clone();
    for (j, sub) in p.sub_steps.iter().enumerate() {
        if ticks & (1u64 << (SWITCH_LEVELS - j)) != 0 {
            out = sub * out;
        }
    }
    out
}

/// exp(τ A), checked finite.
fn exponential(a: &DMatrix<f64>, tau: f64) -> Result<DMatrix<f64>> {
    let e = (a * tau).exp();
    if e.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "the matrix exponential at a time step of {tau} s is not finite"
        )));
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelBuilder;
    use crate::STANDARD_GRAVITY_M_S2 as G;

    /// One mass of `m` kg on one ground link (k, c), which is also the cushion link.
    fn one_mass(m: f64, k: f64, c: f64) -> (System, Vec<String>) {
        let model = ModelBuilder::new("bouncer")
            .mass("body", None, m)
            .link("contact", "ground", "body", k, c)
            .cushion_link("contact")
            .build()
            .unwrap();
        let ids = model.links().iter().map(|l| l.id.clone()).collect();
        (System::assemble(&model), ids)
    }

    #[test]
    fn a_mass_dropped_on_one_contact_follows_the_closed_forms_through_landing_and_lift_off() {
        // 1 kg on k = 10 kN/m, c = 20 N·s/m (ω = 100 rad/s, ζ = 0.1), dropped from 5 mm above
        // the ground with its contact relaxed. In flight y = y0 − g t²/2 until the touch at
        // t_c = √(2 h0/g); in contact the indentation δ = mg/k − y obeys
        // δ̈ + 2ζω δ̇ + ω² δ = g from δ = 0, δ̇ = g t_c; it lifts off where k δ + c δ̇ = 0
        // (found here by bisection on the closed form), and flies freely again.
        let (m, k, c, h0) = (1.0, 1e4, 20.0, 5e-3);
        let (system, ids) = one_mass(m, k, c);
        let sag = m * G / k;
        let step = 5e-4;
        let samples = 200;
        let flat = vec![0.0; samples];
        let motion = GroundMotion {
            samples: vec![&flat],
            before_m: None,
        };
        let y0 = sag + h0;
        let initial = InitialState {
            displacement_m: vec![y0],
            velocity_m_s: vec![0.0],
        };
        let mut integrator = UnilateralIntegrator::new(&system, step, ids).unwrap();
        let run = integrator.run(&initial, &motion).unwrap();
        assert_eq!(run.contacts.len(), 1);
        assert!((run.contacts[0].static_force_n() - m * G).abs() < 1e-12 * m * G);

        let omega = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let t_c = (2.0 * h0 / G).sqrt();
        let v_c = G * t_c;
        let a = -G / (omega * omega);
        let b = (v_c + zeta * omega * a) / omega_d;
        // δ and δ̇ a time τ after the touch.
        let contact = |tau: f64| -> (f64, f64) {
            let (e, cs, sn) = (
                (-zeta * omega * tau).exp(),
                (omega_d * tau).cos(),
                (omega_d * tau).sin(),
            );
            let d = G / (omega * omega) + e * (a * cs + b * sn);
            let v = e
                * ((-zeta * omega * a + omega_d * b) * cs - (zeta * omega * b + omega_d * a) * sn);
            (d, v)
        };
        // The lift-off: the first root of k δ + c δ̇ after the touch, past the force's peak.
        let force = |tau: f64| {
            let (d, v) = contact(tau);
            k * d + c * v
        };
        let (mut lo, mut hi) = (
            0.5 * std::f64::consts::PI / omega_d,
            1.5 * std::f64::consts::PI / omega_d,
        );
        assert!(force(lo) > 0.0 && force(hi) < 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if force(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let t_r = t_c + lo;
        let (d_r, v_r) = contact(lo);
        let (y_r, vy_r) = (sag - d_r, -v_r);
        assert!(t_r < (samples - 1) as f64 * step);

        // The switches: engaged at the touch, released at the lift-off.
        assert_eq!(run.engaged_at_start, vec![false]);
        assert_eq!(run.switches.len(), 2, "{:?}", run.switches);
        let (on, off) = (run.switches[0], run.switches[1]);
        assert!(on.engaged && !off.engaged);
        // Each located within one tick of 2⁻³⁰ of the step, just after the instant.
        let tick = step / (1u64 << SWITCH_LEVELS) as f64;
        for (s, t) in [(on, t_c), (off, t_r)] {
            let late = s.time_s - t;
            assert!(
                (-1e-15..=tick + 1e-15).contains(&late),
                "{late:e} of {tick:e}"
            );
        }
        let end = (samples - 1) as f64 * step;
        let spells = run.released_spells(0, end);
        assert_eq!(spells.len(), 2);
        assert!(spells[0].0 == 0.0 && (spells[0].1 - on.time_s).abs() < 1e-15);
        assert!(spells[1].0 == off.time_s && (spells[1].0 + spells[1].1 - end).abs() < 1e-15);

        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        for kk in 0..samples {
            let t = kk as f64 * step;
            let (y, v, acc, f) = if t < t_c {
                (y0 - 0.5 * G * t * t, -G * t, -G, 0.0)
            } else if t < t_r {
                let (d, dv) = contact(t - t_c);
                (sag - d, -dv, (k * d + c * dv) / m - G, k * d + c * dv)
            } else {
                let s = t - t_r;
                (y_r + vy_r * s - 0.5 * G * s * s, vy_r - G * s, -G, 0.0)
            };
            worst.0 = worst.0.max((run.displacement_m[0][kk] - y).abs());
            worst.1 = worst.1.max((run.velocity_m_s[0][kk] - v).abs());
            worst.2 = worst.2.max((run.acceleration_m_s2[0][kk] - acc).abs());
            assert!(
                (run.force_n[0][kk] - f).abs() < 1e-9 * m * G,
                "force at {t}"
            );
            assert!(
                (run.indentation_m[0][kk] - (sag - y)).abs() < 1e-12,
                "δ at {t}"
            );
        }
        // The map is exact: what remains is the landing's location, one tick late at most, in
        // which the damper's force c v_c (6.3 N) is missing, c v_c tick / m = 2.9e-12 m/s
        // (measured 1.8e-12), its displacement tenfold smaller, and ω² times that in the
        // acceleration.
        assert!(
            worst.0 < 1e-13 && worst.1 < 5e-12 && worst.2 < 1e-9,
            "{worst:?}"
        );
    }

    #[test]
    fn a_chattering_contact_is_refused_as_bad_input_naming_the_link() {
        let (system, ids) = one_mass(1.0, 1e4, 20.0);
        let integrator = UnilateralIntegrator::new(&system, 1e-3, ids).unwrap();
        let Error::Input(e) = integrator.chatter(&[true], 0.25) else {
            panic!("not an input error");
        };
        assert!(e.message.contains("`contact`") && e.message.contains("chatter at 0.25 s"));
        assert_eq!(e.location.and_then(|l| l.input), Some(Input::Contact));
    }

    #[test]
    fn the_step_must_be_positive_and_the_ground_inputs_match() {
        let (system, ids) = one_mass(1.0, 1e4, 20.0);
        for step in [0.0, -1e-3, f64::NAN] {
            let refused = UnilateralIntegrator::new(&system, step, ids.clone());
            assert!(matches!(refused, Err(e) if e.is_input()), "{step}");
        }
        let mut integrator = UnilateralIntegrator::new(&system, 1e-3, ids).unwrap();
        let motion = GroundMotion {
            samples: vec![],
            before_m: None,
        };
        assert!(integrator.run(&InitialState::rest(1), &motion).is_err());
    }
}
