//! Unilateral contacts in the time domain (tyres and cushion push, never pull), held by an
//! independent integrator: an event-driven fourth-order Runge–Kutta on the equations of motion
//! written here from the model's masses and links (total link forces, gravity, the unilateral
//! Kelvin–Voigt rule), with the switching instants located by bisection on the RK step. Beside
//! it: with every contact engaged the piecewise-exact integrator is the linear one, and a chair
//! dropped from above the ground falls freely in closed form until its tyres touch.

use crate::common;

use common::simulate_with;

use cushionopt::design::catalog::Cushion;
use cushionopt::load::profile::Segment;
use cushionopt::model::system::System;
use cushionopt::model::{End, Model};
use cushionopt::response::time::{GroundMotion, InitialState, Propagation, TimeIntegrator};
use cushionopt::response::unilateral::{UnilateralIntegrator, SWITCH_LEVELS};
use cushionopt::response::Quantity;
use cushionopt::study::simulate::{Contact, SimulateOptions, TimeResponse};
use cushionopt::STANDARD_GRAVITY_M_S2 as G;
use nalgebra::{DMatrix, DVector};

fn cushion_of(model: &Model) -> Cushion {
    Cushion {
        id: "model".into(),
        name: "the model's".into(),
        category: None,
        stiffness_n_per_m: model.cushion().stiffness_n_per_m,
        damping_n_s_per_m: model.cushion().damping_n_s_per_m,
        extra: Vec::new(),
    }
}

/// The curb drop that shows where the linear contacts stop being true (docs/methods.md,
/// "Unilateral contacts in the time domain"): 50 mm down at 1 m/s.
fn curb_drop() -> Vec<Segment> {
    vec![
        Segment::Flat { length_m: 0.5 },
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.5 },
    ]
}

fn curb_run(model: &Model, contact: Contact, quantity: Quantity) -> TimeResponse {
    let all: Vec<usize> = (0..model.masses().len()).collect();
    let mut options = SimulateOptions::new(all, quantity);
    options.contacts = true;
    options.contact = contact;
    simulate_with(model, &cushion_of(model), &curb_drop(), 1.0, &options).unwrap()
}

fn link_ids(model: &Model) -> Vec<String> {
    model.links().iter().map(|l| l.id.clone()).collect()
}

/// The independent integrator: state (y, ẏ) from the static equilibrium, every link's total
/// force from its own static compression, gravity on every mass.
struct Reference {
    mass: Vec<f64>,
    links: Vec<RefLink>,
}

/// One link of the reference.
#[derive(Clone, Copy)]
struct RefLink {
    /// The lower end's mass (None: the ground).
    lower: Option<usize>,
    upper: usize,
    k: f64,
    c: f64,
    /// The static compression under gravity, m.
    static_compression: f64,
    /// A tyre or the cushion: pushes, never pulls.
    unilateral: bool,
    /// The ground input under a ground link.
    ground: Option<usize>,
}

/// Switches: (index among the unilateral links, time, engaged).
type Events = Vec<(usize, f64, bool)>;

impl Reference {
    fn new(model: &Model) -> Reference {
        let n = model.masses().len();
        let mass: Vec<f64> = model.masses().iter().map(|m| m.mass_kg).collect();
        // The static deflection from the links alone: K x = −M g, K assembled here.
        let mut k = DMatrix::<f64>::zeros(n, n);
        for l in model.links() {
            let kl = l.stiffness_n_per_m;
            match (l.from, l.to) {
                (End::Mass(i), End::Mass(j)) => {
                    k[(i, i)] += kl;
                    k[(j, j)] += kl;
                    k[(i, j)] -= kl;
                    k[(j, i)] -= kl;
                }
                (End::Ground, End::Mass(i)) | (End::Mass(i), End::Ground) => k[(i, i)] += kl,
                _ => unreachable!(),
            }
        }
        let load = DVector::from_iterator(n, mass.iter().map(|m| -m * G));
        let xs = k.lu().solve(&load).unwrap();
        let cushion = model.cushion_link_index();
        let mut ground = 0;
        let links = model
            .links()
            .iter()
            .enumerate()
            .map(|(index, l)| {
                let (lower, upper) = match (l.from, l.to) {
                    (End::Mass(i), End::Mass(j)) => (Some(i), j),
                    (End::Ground, End::Mass(i)) | (End::Mass(i), End::Ground) => (None, i),
                    _ => unreachable!(),
                };
                let g = lower.is_none().then(|| {
                    ground += 1;
                    ground - 1
                });
                let static_compression = lower.map_or(0.0, |i| xs[i]) - xs[upper];
                let unilateral = lower.is_none() || index == cushion;
                RefLink {
                    lower,
                    upper,
                    k: l.stiffness_n_per_m,
                    c: l.damping_n_s_per_m,
                    static_compression,
                    unilateral,
                    ground: g,
                }
            })
            .collect();
        Reference { mass, links }
    }

    /// Indentation and force of each unilateral link (in link order) at state `x`, ground `u`, `du`.
    fn contacts(&self, x: &[f64], u: &[f64], du: &[f64]) -> Vec<(f64, f64)> {
        let n = self.mass.len();
        self.links
            .iter()
            .filter(|l| l.unilateral)
            .map(
                |&RefLink {
                     lower,
                     upper,
                     k,
                     c,
                     static_compression: s,
                     ground: g,
                     ..
                 }| {
                    let (yl, vl) = match (lower, g) {
                        (Some(i), _) => (x[i], x[n + i]),
                        (None, Some(g)) => (u[g], du[g]),
                        _ => unreachable!(),
                    };
                    let d = s + yl - x[upper];
                    let v = vl - x[n + upper];
                    (d, k * d + c * v)
                },
            )
            .collect()
    }

    /// The unilateral rule: engaged iff indented and pushing.
    fn pattern(&self, x: &[f64], u: &[f64], du: &[f64]) -> Vec<bool> {
        self.contacts(x, u, du)
            .iter()
            .map(|&(d, f)| d > 0.0 && f > 0.0)
            .collect()
    }

    /// ẋ with the pattern held (an engaged link acts whatever the sign of its force).
    fn rhs(&self, x: &[f64], u: &[f64], du: &[f64], engaged: &[bool]) -> Vec<f64> {
        let n = self.mass.len();
        let mut f: Vec<f64> = self.mass.iter().map(|m| -m * G).collect();
        let mut j = 0;
        for &RefLink {
            lower,
            upper,
            k,
            c,
            static_compression: s,
            unilateral,
            ground: g,
        } in &self.links
        {
            let on = if unilateral {
                j += 1;
                engaged[j - 1]
            } else {
                true
            };
            if !on {
                continue;
            }
            let (yl, vl) = match (lower, g) {
                (Some(i), _) => (x[i], x[n + i]),
                (None, Some(g)) => (u[g], du[g]),
                _ => unreachable!(),
            };
            let force = k * (s + yl - x[upper]) + c * (vl - x[n + upper]);
            f[upper] += force;
            if let Some(i) = lower {
                f[i] -= force;
            }
        }
        (0..2 * n)
            .map(|i| {
                if i < n {
                    x[n + i]
                } else {
                    f[i - n] / self.mass[i - n]
                }
            })
            .collect()
    }

    /// One RK4 step of `dt` from `x` at ground `u0` moving at `du` (constant in the step).
    fn rk4(&self, x: &[f64], u0: &[f64], du: &[f64], dt: f64, engaged: &[bool]) -> Vec<f64> {
        let at = |t: f64| -> Vec<f64> { u0.iter().zip(du).map(|(u, d)| u + d * t).collect() };
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(p, q)| p + s * q).collect()
        };
        let k1 = self.rhs(x, &at(0.0), du, engaged);
        let k2 = self.rhs(&add(x, &k1, dt / 2.0), &at(dt / 2.0), du, engaged);
        let k3 = self.rhs(&add(x, &k2, dt / 2.0), &at(dt / 2.0), du, engaged);
        let k4 = self.rhs(&add(x, &k3, dt), &at(dt), du, engaged);
        (0..x.len())
            .map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    }

    /// The displacements at the samples of `ground` (sample step `h`, `substeps` RK steps a
    /// sample), and the switching instants (contact, time, engaged).
    fn run(
        &self,
        x0: &[f64],
        ground: &[&[f64]],
        h: f64,
        substeps: usize,
    ) -> (Vec<Vec<f64>>, Events) {
        let n = self.mass.len();
        let samples = ground[0].len();
        let mut x = x0.to_vec();
        let mut out = vec![Vec::with_capacity(samples); n];
        let mut events = Vec::new();
        let u_at = |k: usize| -> Vec<f64> { ground.iter().map(|g| g[k]).collect() };
        let slope = |k: usize| -> Vec<f64> {
            ground
                .iter()
                .map(|g| {
                    if k + 1 < samples {
                        (g[k + 1] - g[k]) / h
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        let mut engaged = self.pattern(&x, &u_at(0), &slope(0));
        for k in 0..samples {
            for i in 0..n {
                out[i].push(x[i]);
            }
            if k + 1 == samples {
                break;
            }
            let du = slope(k);
            let dt = h / substeps as f64;
            let mut t = 0.0; // within the sample step
            let ground_at =
                |t: f64| -> Vec<f64> { u_at(k).iter().zip(&du).map(|(u, d)| u + d * t).collect() };
            while t < h - 1e-15 {
                let now = self.pattern(&x, &ground_at(t), &du);
                for (j, (&a, &b)) in engaged.iter().zip(&now).enumerate() {
                    if a != b {
                        events.push((j, k as f64 * h + t, b));
                    }
                }
                engaged = now;
                let step = dt.min(h - t);
                let end = self.rk4(&x, &ground_at(t), &du, step, &engaged);
                if self.pattern(&end, &ground_at(t + step), &du) == engaged {
                    x = end;
                    t += step;
                    continue;
                }
                // Bisection on the RK step's length for the switching instant.
                let (mut lo, mut hi) = (0.0, step);
                while hi - lo > 1e-13 {
                    let mid = 0.5 * (lo + hi);
                    let probe = self.rk4(&x, &ground_at(t), &du, mid, &engaged);
                    if self.pattern(&probe, &ground_at(t + mid), &du) == engaged {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                x = self.rk4(&x, &ground_at(t), &du, hi, &engaged);
                t += hi;
            }
        }
        (out, events)
    }
}

#[test]
fn with_every_contact_engaged_it_is_the_linear_integrator() {
    // A 5 mm bump under the casters and, 0.42 s later, under the rear wheels: nothing leaves
    // the ground or the cushion, so the piecewise integration never switches and must be the
    // linear Dense integrator's map to rounding, for displacement, velocity and acceleration
    // (measured: bit for bit, the same exponential with a zero constant-force column).
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let system = System::assemble(&model);
    let h = 1.0 / 2000.0;
    let bump = |t: f64| {
        let s = (t - 0.1) / 0.2;
        if (0.0..1.0).contains(&s) {
            0.005 * (std::f64::consts::PI * s).sin().powi(2)
        } else {
            0.0
        }
    };
    let front: Vec<f64> = (0..1600).map(|k| bump(k as f64 * h)).collect();
    let rear: Vec<f64> = (0..1600).map(|k| bump(k as f64 * h - 0.42)).collect();
    let motion = GroundMotion {
        samples: vec![&front, &rear],
        before_m: None,
    };
    let initial = InitialState::rest(system.dofs());
    let mut uni = UnilateralIntegrator::new(&system, h, link_ids(&model)).unwrap();
    let run = uni.run(&initial, &motion).unwrap();
    assert!(run.switches.is_empty() && run.engaged_at_start.iter().all(|&e| e));
    let linear = TimeIntegrator::with_propagation(&system, h, Propagation::Dense).unwrap();
    let all: Vec<usize> = (0..system.dofs()).collect();
    for (q, ours) in [
        (Quantity::Displacement, &run.displacement_m),
        (Quantity::Velocity, &run.velocity_m_s),
        (Quantity::Acceleration, &run.acceleration_m_s2),
    ] {
        let theirs = linear.run(&initial, &motion, &all, q).unwrap();
        let scale = theirs.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = ours
            .iter()
            .flatten()
            .zip(theirs.iter().flatten())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            scale > 0.0 && worst <= 1e-14 * scale,
            "{q:?}: {worst:e} of {scale:e}"
        );
    }
}

#[test]
fn a_chair_dropped_from_above_the_ground_falls_freely_until_its_tyres_touch() {
    // Every link relaxed (the static deflection undone: y = −x_static), the chassis 20 mm above
    // the ground and the seat and body 1 mm above the cushion, at rest on level ground: every
    // contact released and every body link without force, so every mass falls at g
    // (y_i = y_i(0) − g t²/2, ÿ = −g, the missing shares of the weight included) until the tyres
    // touch at t_c = √(2 · 20 mm / g).
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let system = System::assemble(&model);
    let n = system.dofs();
    let chassis = model.mass_index("chassis").unwrap();
    let statics = system.static_deflection().unwrap();
    let h = 1.0 / 2000.0;
    let lift = 0.02;
    let flat = vec![0.0; 200];
    let motion = GroundMotion {
        samples: vec![&flat, &flat],
        before_m: None,
    };
    let y0: Vec<f64> = (0..n)
        .map(|i| lift - statics[i] + if i == chassis { 0.0 } else { 1e-3 })
        .collect();
    let initial = InitialState {
        displacement_m: y0.clone(),
        velocity_m_s: vec![0.0; n],
    };
    let mut uni = UnilateralIntegrator::new(&system, h, link_ids(&model)).unwrap();
    let run = uni.run(&initial, &motion).unwrap();
    let total: f64 = model.masses().iter().map(|m| m.mass_kg).sum();
    let shares = run.contacts[0].static_force_n() + run.contacts[1].static_force_n();
    assert!((shares / (total * G) - 1.0).abs() < 1e-12);
    assert_eq!(run.engaged_at_start, vec![false, false, false]);
    let t_c = (2.0 * lift / G).sqrt();
    // Both tyres hold the chassis: they engage together, first, at t_c, located within one
    // tick of 2⁻³⁰ of the step just after it (measured 1.1e-13 s late).
    let first: Vec<_> = run.switches.iter().take(2).collect();
    assert!(
        first.len() == 2 && first.iter().all(|s| s.engaged && s.contact < 2),
        "{first:?}"
    );
    let tick = h / (1u64 << SWITCH_LEVELS) as f64;
    for s in &first {
        let late = s.time_s - t_c;
        assert!(
            (-1e-15..=tick + 1e-15).contains(&late),
            "{late:e} of {tick:e}"
        );
    }
    // The map is exact: rounding only (measured 1.3e-14 m, 2.2e-13 m/s, 4.6e-12 m/s²).
    let mut checked = 0;
    for k in 0..200 {
        let t = k as f64 * h;
        if t >= t_c {
            break;
        }
        for (i, &y_start) in y0.iter().enumerate() {
            let y = y_start - 0.5 * G * t * t;
            assert!((run.displacement_m[i][k] - y).abs() < 1e-13, "{i} at {t}");
            assert!((run.velocity_m_s[i][k] + G * t).abs() < 2e-12, "{i} at {t}");
            assert!(
                (run.acceleration_m_s2[i][k] + G).abs() < 5e-11,
                "{i} at {t}"
            );
        }
        assert!(run.force_n.iter().all(|f| f[k] == 0.0));
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn the_curb_drop_in_flight_agrees_with_an_event_driven_runge_kutta() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let r = curb_run(&model, Contact::Unilateral, Quantity::Displacement);
    let c = r.contacts.as_ref().unwrap();
    // The casters leave the ground at the curb (the chair is briefly airborne on them), and
    // the rear wheels 0.42 m later; the seat stays on the cushion.
    for (link, from, to) in [("front-tires", 0.5, 0.6), ("rear-tires", 0.92, 1.1)] {
        let t = c.tyres.iter().find(|t| t.link == link).unwrap();
        assert!(t.force_n.iter().all(|&f| f >= 0.0));
        assert_eq!(t.lift_offs.len(), 1, "{link}: {:?}", t.lift_offs);
        let (start, duration) = t.lift_offs[0];
        assert!(
            start > from && start < to && duration > 0.03 && duration < 0.05,
            "{link}: {start} {duration}"
        );
    }
    assert!(c.cushion.released.is_empty());

    let h = 1.0 / r.sample_rate_hz;
    let ground: Vec<&[f64]> = r.ground.iter().map(|g| g.height_m.as_slice()).collect();
    let reference = Reference::new(&model);
    let x0 = vec![0.0; 2 * model.masses().len()];
    let scale = r
        .responses
        .iter()
        .flat_map(|s| &s.values)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let mut errors = Vec::new();
    for substeps in [2usize, 4] {
        let (ys, events) = reference.run(&x0, &ground, h, substeps);
        let worst = r
            .responses
            .iter()
            .map(|s| {
                s.values
                    .iter()
                    .zip(&ys[s.dof])
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            })
            .fold(0.0f64, f64::max);
        // The same flights, contact by contact (the reference's unilateral links in link
        // order: front tyres, rear tyres, cushion): each release and landing within 0.1 ns
        // (measured: the releases at the same sample, where the envelope's slope steps; the
        // landings 4.0e-12 s apart at h/2, 4.1e-13 s at h/4).
        let spells = c
            .tyres
            .iter()
            .map(|t| &t.lift_offs)
            .chain([&c.cushion.released]);
        let mut compared = 0;
        for (j, spells) in spells.enumerate() {
            let ours = switches_of(spells, *r.time_s.last().unwrap());
            let theirs: Vec<(f64, bool)> = events
                .iter()
                .filter(|e| e.0 == j)
                .map(|e| (e.1, e.2))
                .collect();
            assert_eq!(ours.len(), theirs.len(), "{j}: {ours:?} {theirs:?}");
            for (a, b) in ours.iter().zip(&theirs) {
                assert!(a.1 == b.1 && (a.0 - b.0).abs() < 1e-10, "{j}: {a:?} {b:?}");
            }
            compared += ours.len();
        }
        assert_eq!(compared, 4);
        errors.push(worst / scale);
    }
    // RK4 is fourth order: halving its step divides its error by 16 (measured 1.03e-9 of the
    // largest displacement at h/2, 5.98e-11 at h/4: 17.2). The library is the limit it
    // converges to: the ratio at least 12, and the finer error below 2e-10 of the motion.
    assert!(errors[1] < errors[0] / 12.0, "{errors:?}");
    assert!(errors[1] < 2e-10, "{errors:?}");
}

/// Switches (time, engaged) from release spells (start, duration) over a run ending at `end`.
fn switches_of(spells: &[(f64, f64)], end: f64) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    for &(s, d) in spells {
        out.push((s, false));
        if s + d < end {
            out.push((s + d, true));
        }
    }
    out
}

#[test]
fn the_flight_lightens_the_linear_tyre_pull_and_the_cli_says_when() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    // The linear tyre pulls the casters down; released, they do not, so the chassis drops later
    // and less sharply at the curb: the two runs differ where the linear force was negative.
    let lin = curb_run(&model, Contact::Linear, Quantity::Acceleration);
    let uni = curb_run(&model, Contact::Unilateral, Quantity::Acceleration);
    let lin_front = &lin.contacts.as_ref().unwrap().tyres[0];
    assert!(lin_front.min_force_n < 0.0);
    assert_eq!(uni.contacts.as_ref().unwrap().model, Contact::Unilateral);
    // Before the curb both are at rest: identical.
    let k0 = (0.3 * uni.sample_rate_hz) as usize;
    for (a, b) in lin.responses.iter().zip(&uni.responses) {
        assert!(a.values[..k0] == b.values[..k0]);
    }
    let dof = model.mass_index("chassis").unwrap();
    assert!(uni.responses[dof].values != lin.responses[dof].values);

    let args = |contact: &'static str, format: &'static str| {
        vec![
            "simulate",
            "--model",
            "weerapong2021-wheels",
            "--profile",
            "flat:0.5m",
            "--profile",
            "step:-50mm",
            "--profile",
            "flat:1.5m",
            "--speed",
            "1m/s",
            "--contact",
            contact,
            "--format",
            format,
        ]
    };
    let (code, out, err) = common::run(&args("unilateral", "table"));
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("turns negative"), "{err}");
    assert!(
        out.contains("contacts unilateral")
            && out.contains("front-tires wheel leaves the ground at"),
        "{out}"
    );
    let doc = common::json(&args("unilateral", "json"));
    assert_eq!(doc["inputs"]["contact"], "unilateral");
    assert_eq!(doc["contacts"]["model"], "unilateral");
    assert_eq!(doc["contacts"]["tyres"][0]["leaves_ground"], true);
    assert!(doc["contacts"]["cushion"]["released"].is_array());
    let doc = common::json(&args("linear", "json"));
    assert_eq!(doc["inputs"]["contact"], "linear");
    assert!(doc["contacts"]["cushion"].get("released").is_none());
    let e = common::refused(&args("sticky", "table"));
    assert!(e.contains("--contact"), "{e}");
}
