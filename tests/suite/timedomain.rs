//! The time domain against independent references: 1-DOF step and ramp in closed form, energy of
//! an undamped model in free vibration, a steady sine against the frequency response, an ISO 8608
//! road against the spectral method and its class PSD, the wheel envelope against geometry, the
//! second impact at L/v, the modal map against the matrix exponential, and the command line.

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

use crate::common;

use common::{run, simulate_with};
use cushionopt::design::catalog::Cushion;
use cushionopt::load::profile::{iso8608_realisation, Segment};
use cushionopt::load::quadrature::BandQuadrature;
use cushionopt::load::road::RoadClass;
use cushionopt::model::system::System;
use cushionopt::model::wheel;
use cushionopt::model::Model;
use cushionopt::objective::{objective_by_name, Evaluator, Setting};
use cushionopt::response::frf::{self, Excitation};
use cushionopt::response::modal::ModalExpansion;
use cushionopt::response::time::{GroundMotion, InitialState, Propagation, TimeIntegrator};
use cushionopt::response::Quantity;
use cushionopt::study::simulate::{simulate, SimulateOptions};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::path::PathBuf;

fn one_dof(m: f64, k: f64, c: f64) -> Model {
    let text = format!(
        "[model]\nid = \"one\"\ncushion_link = \"spring\"\n\
         [[mass]]\nid = \"m\"\nmass_kg = {m}\n\
         [[link]]\nid = \"spring\"\nfrom = \"ground\"\nto = \"m\"\nstiffness_n_per_m = {k}\ndamping_n_s_per_m = {c}\n"
    );
    Model::from_toml_str(&text, "one-dof").unwrap()
}

fn seed() -> Model {
    Model::built_in("weerapong2021").unwrap()
}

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

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

// ---------------------------------------------------------------------------------------------
// 1-DOF closed forms
// ---------------------------------------------------------------------------------------------

/// m ÿ + c ẏ + k y = c ż + k z. Step z = H at t = 0 from rest:
/// y = H[1 − e^{−at}(cos bt + (a/b) sin bt)] + (cH/(mb)) e^{−at} sin bt, a = ζω, b = ω_d.
#[test]
fn one_dof_step_and_ramp_match_the_closed_forms() {
    let (m, k, c) = (12.0, 30000.0, 150.0);
    let system = System::assemble(&one_dof(m, k, c));
    let w = (k / m).sqrt();
    let a = c / (2.0 * m);
    let b = (w * w - a * a).sqrt();
    let h = 1e-3;
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
    let height = 0.02;
    let step_y: Vec<f64> = t
        .iter()
        .map(|&t| {
            let e = (-a * t).exp();
            height * (1.0 - e * ((b * t).cos() + a / b * (b * t).sin()))
                + c * height / (m * b) * e * (b * t).sin()
        })
        .collect();
    let step_v: Vec<f64> = t
        .iter()
        .map(|&t| {
            let e = (-a * t).exp();
            // d/dt of the above.
            height * e * (w * w / b) * (b * t).sin()
                + c * height / (m * b) * e * (b * (b * t).cos() - a * (b * t).sin())
        })
        .collect();
    // Ramp z = V t from rest: y = V t − (V/b) e^{−at} sin bt.
    let rate = 0.05;
    let ramp_y: Vec<f64> = t
        .iter()
        .map(|&t| rate * t - rate / b * (-a * t).exp() * (b * t).sin())
        .collect();
    let ramp_v: Vec<f64> = t
        .iter()
        .map(|&t| rate - rate * (-a * t).exp() * ((b * t).cos() - a / b * (b * t).sin()))
        .collect();
    for propagation in [Propagation::Modal, Propagation::Dense] {
        let integrator = TimeIntegrator::with_propagation(&system, h, propagation).unwrap();
        assert_eq!(integrator.propagation(), propagation);
        let rest = InitialState::rest(1);
        let step_u = vec![height; n];
        let ramp_u: Vec<f64> = t.iter().map(|t| rate * t).collect();
        let step = GroundMotion {
            samples: vec![&step_u],
            before_m: Some(vec![0.0]),
        };
        let ramp = GroundMotion {
            samples: vec![&ramp_u],
            before_m: None,
        };
        for (motion, y_ref, v_ref, what) in [
            (&step, &step_y, &step_v, "step"),
            (&ramp, &ramp_y, &ramp_v, "ramp"),
        ] {
            let y = integrator
                .run(&rest, motion, &[0], Quantity::Displacement)
                .unwrap();
            let v = integrator
                .run(&rest, motion, &[0], Quantity::Velocity)
                .unwrap();
            let (ys, vs) = (max_abs(y_ref), max_abs(v_ref));
            for i in 0..n {
                assert!(
                    (y[0][i] - y_ref[i]).abs() <= 1e-10 * ys,
                    "{what} {propagation:?} y at {}: {} vs {}",
                    t[i],
                    y[0][i],
                    y_ref[i]
                );
                assert!(
                    (v[0][i] - v_ref[i]).abs() <= 1e-10 * vs,
                    "{what} {propagation:?} v at {}: {} vs {}",
                    t[i],
                    v[0][i],
                    v_ref[i]
                );
            }
        }
        // The ramp's acceleration: ÿ = (k(z − y) + c(ż − ẏ))/m, ż = V (the ramp never bends
        // after t = 0, where the one-sided slope is taken).
        let acc = integrator
            .run(&rest, &ramp, &[0], Quantity::Acceleration)
            .unwrap();
        for i in 1..n - 1 {
            let expected = (k * (rate * t[i] - ramp_y[i]) + c * (rate - ramp_v[i])) / m;
            assert!(
                (acc[0][i] - expected).abs() <= 1e-9 * rate * w,
                "ramp acceleration at {}: {} vs {expected}",
                t[i],
                acc[0][i]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Energy of an undamped model in free vibration
// ---------------------------------------------------------------------------------------------

#[test]
fn an_undamped_model_keeps_its_energy_over_ten_thousand_periods() {
    let text = "[model]\nid = \"undamped\"\ncushion_link = \"b\"\n\
        [[mass]]\nid = \"x1\"\nmass_kg = 10.0\n[[mass]]\nid = \"x2\"\nmass_kg = 4.0\n[[mass]]\nid = \"x3\"\nmass_kg = 2.0\n\
        [[link]]\nid = \"a\"\nfrom = \"ground\"\nto = \"x1\"\nstiffness_n_per_m = 40000.0\ndamping_n_s_per_m = 0.0\n\
        [[link]]\nid = \"b\"\nfrom = \"x1\"\nto = \"x2\"\nstiffness_n_per_m = 20000.0\ndamping_n_s_per_m = 0.0\n\
        [[link]]\nid = \"c\"\nfrom = \"x2\"\nto = \"x3\"\nstiffness_n_per_m = 8000.0\ndamping_n_s_per_m = 0.0\n";
    let model = Model::from_toml_str(text, "undamped").unwrap();
    let system = System::assemble(&model);
    let lowest_hz = ModalExpansion::new(&system)
        .unwrap()
        .poles
        .iter()
        .map(|p| p.im.abs() / (2.0 * PI))
        .fold(f64::INFINITY, f64::min);
    let periods = 1e4;
    let h = 1.0 / (40.0 * 14.0); // ≥ 20 samples per period of the highest mode (≈ 14 Hz)
    let n = (periods / lowest_hz / h).ceil() as usize + 1;
    let initial = InitialState {
        displacement_m: vec![0.003, -0.002, 0.004],
        velocity_m_s: vec![0.05, 0.0, -0.1],
    };
    let integrator = TimeIntegrator::new(&system, h).unwrap();
    assert_eq!(integrator.propagation(), Propagation::Modal);
    let still = vec![0.0; n];
    let ground = GroundMotion {
        samples: vec![&still],
        before_m: None,
    };
    let y = integrator
        .run(&initial, &ground, &[0, 1, 2], Quantity::Displacement)
        .unwrap();
    let v = integrator
        .run(&initial, &ground, &[0, 1, 2], Quantity::Velocity)
        .unwrap();
    let energy = |i: usize| {
        let mut e = 0.0;
        for a in 0..3 {
            e += 0.5 * system.mass_kg[a] * v[a][i] * v[a][i];
            for b in 0..3 {
                e += 0.5 * y[a][i] * system.stiffness[(a, b)] * y[b][i];
            }
        }
        e
    };
    let e0 = energy(0);
    let worst = (0..n)
        .map(|i| ((energy(i) - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= 1e-9,
        "energy drifts by {worst:e} over {periods} periods ({n} steps)"
    );
}

// ---------------------------------------------------------------------------------------------
// A steady sine against the frequency response
// ---------------------------------------------------------------------------------------------

/// After the transient, the amplitude and phase of head and seat displacement and acceleration
/// equal the frequency response to 1e-6. The first-order hold passes the sine itself with the
/// gain sinc²(f/fs) (1 − 1e-10 here) but adds images at k·fs ± f, which the samples alias back
/// onto f; the damped links pass them to the seat's acceleration with a flat high-frequency
/// transmissibility, an error of order (f/fs)² × that plateau (3.7e-6 at 2 Hz with fs = 20 kHz,
/// the size of this test's tolerance). At fs = 100 kHz it is 25 times smaller.
#[test]
fn a_steady_sine_profile_reproduces_the_frequency_response() {
    let model = seed();
    let system = System::assemble(&model);
    let expansion = ModalExpansion::new(&system).unwrap();
    let slowest = expansion
        .poles
        .iter()
        .map(|p| -p.re)
        .fold(f64::INFINITY, f64::min);
    let head = model.mass_index("head").unwrap();
    let seat = model.mass_index("seat").unwrap();
    let speed = 1.0;
    let fs = 100_000.0;
    let amplitude = 0.005;
    for frequency in [2.0, 5.0] {
        // The transient decays as e^{−σt} with σ the slowest decay rate: wait 35/σ (e^{−35} ≈ 6e-16).
        let settle = 35.0 / slowest;
        let periods = 20.0;
        let duration = settle + periods / frequency;
        let samples = (duration * fs).ceil() as usize + 1;
        let dx = speed / fs;
        let points: Vec<(f64, f64)> = (0..samples)
            .map(|j| {
                let x = j as f64 * dx;
                (x, amplitude * (2.0 * PI * frequency * x / speed).sin())
            })
            .collect();
        let profile = [Segment::File {
            source: "sine".into(),
            points,
        }];
        for quantity in [Quantity::Displacement, Quantity::Acceleration] {
            let mut options = SimulateOptions::new(vec![head, seat], quantity);
            options.sample_rate_hz = Some(fs);
            let r = simulate_with(&model, &cushion_of(&model), &profile, speed, &options).unwrap();
            let per_period = (fs / frequency).round() as usize;
            let window = periods as usize * per_period;
            let start = r.time_s.len() - window - 1;
            let exact = frf::direct_response(&system, Excitation::Ground, frequency).unwrap();
            for (k, dof) in [head, seat].into_iter().enumerate() {
                let (mut s, mut c) = (0.0, 0.0);
                for i in start..start + window {
                    let phase = 2.0 * PI * frequency * r.time_s[i];
                    s += r.responses[k].values[i] * phase.sin();
                    c += r.responses[k].values[i] * phase.cos();
                }
                // y = A|H| sin(ωt + φ): s = A|H|cosφ·N/2, c = A|H|sinφ·N/2.
                let measured = Complex64::new(s, c) * (2.0 / window as f64) / amplitude;
                let expected = exact[dof] * quantity.factor(2.0 * PI * frequency);
                let rel = (measured - expected).norm() / expected.norm();
                eprintln!(
                    "sine {frequency} Hz {} {}: rel {rel:.2e}",
                    r.responses[k].output,
                    quantity.name()
                );
                assert!(
                    rel <= 1e-6,
                    "{} {} at {frequency} Hz: |H| {} vs {}, phase {}° vs {}° (rel {rel:e})",
                    r.responses[k].output,
                    quantity.name(),
                    measured.norm(),
                    expected.norm(),
                    measured.arg().to_degrees(),
                    expected.arg().to_degrees()
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// An ISO 8608 road against the spectral method, and its PSD against the class
// ---------------------------------------------------------------------------------------------

/// Σ over the band of |H(f)|² (2πf)⁴ G(f) df by the objectives' quadrature.
fn spectral_mean_square(system: &System, dof: usize, class: RoadClass, speed: f64) -> f64 {
    let q = BandQuadrature::default_for_band(0.5, 80.0).unwrap();
    q.frequency_hz
        .iter()
        .zip(&q.weight_hz)
        .map(|(&f, &w)| {
            let h = frf::direct_response(system, Excitation::Ground, f).unwrap()[dof];
            let g = class.spatial_psd_m3(f / speed) / speed;
            w * h.norm_sqr() * (2.0 * PI * f).powi(4) * g
        })
        .sum()
}

/// Mean-square head and seat accelerations of a realisation against the spectral method.
///
/// The realisation has deterministic amplitudes √(2GdΔn) at the harmonics i/ℓ and random phases,
/// so over the whole record (one period of every harmonic) the cross terms vanish and the mean
/// square is Σ|H_i|²A_i²/2 exactly, whatever the phases; what remains is (i) the transient from
/// rest at the start, about τ/T of the record (τ ≲ 1 s of the body's slowest decay over T =
/// 300 s: ≤ 0.5 %), (ii) the first-order hold, which passes f with gain sinc²(f/fs) (0.13 % at
/// 80 Hz for fs = 4 kHz, less below), and (iii) the sum at Δf = v/ℓ against the quadrature
/// (resonances are ≥ 0.5 Hz wide, Δf = 1/300 Hz: well below 0.1 %). Tolerance: 1 %.
#[test]
fn an_iso8608_road_gives_the_spectral_mean_squares() {
    for (name, speed) in [("weerapong2021", 1.0), ("weerapong2021-wheels", 1.2)] {
        // Point contacts at the wheels' positions: the wheelbase delay alone. A rigid disc also
        // bridges the road's short waves (its envelope is not linear in the profile), which the
        // spectral method cannot carry; docs/validation.md gives its size.
        let model = Model::built_in(name).unwrap().with_point_contacts();
        let head = model.mass_index("head").unwrap();
        let seat = model.mass_index("seat").unwrap();
        let length = 300.0 * speed;
        let mut options = SimulateOptions::new(vec![head, seat], Quantity::Acceleration);
        options.sample_rate_hz = Some(4000.0);
        options.seed = 11;
        let profile = [Segment::Iso8608 {
            class: RoadClass::C,
            length_m: length,
        }];
        let r = simulate_with(&model, &cushion_of(&model), &profile, speed, &options).unwrap();
        // The spectral side: the objectives' evaluator (with the wheelbase delay for wheels).
        let setting = Setting::new(
            0.5,
            80.0,
            cushionopt::load::road::Surface::Iso8608(RoadClass::C),
            speed,
        )
        .unwrap();
        let objectives = vec![
            objective_by_name("head-weighted", &model).unwrap(),
            objective_by_name("seat-weighted", &model).unwrap(),
        ];
        let evaluator = Evaluator::new(&model, setting, objectives).unwrap();
        let response = evaluator.sweep.response(
            model.cushion().stiffness_n_per_m,
            model.cushion().damping_n_s_per_m,
        );
        let s = &evaluator.setting;
        let tracked = |dof: usize| evaluator.sweep.outputs.iter().position(|&d| d == dof);
        for (k, which) in [(0, tracked(head)), (1, tracked(seat))] {
            let h = &response.dof[which.unwrap()];
            let spectral: f64 = (0..s.frequency_hz.len())
                .map(|i| {
                    s.weight_hz[i]
                        * s.ground_psd_m2_per_hz[i]
                        * h[i].norm_sqr()
                        * (2.0 * PI * s.frequency_hz[i]).powi(4)
                })
                .sum();
            // The wheel-less path checked once more against a direct solve.
            if name == "weerapong2021" {
                let direct = spectral_mean_square(
                    &System::assemble(&model),
                    r.responses[k].dof,
                    RoadClass::C,
                    speed,
                );
                assert!(((direct - spectral) / direct).abs() < 1e-9);
            }
            // The time record after the rear wheel has entered the road (before that only the
            // casters are on it): the whole record is one period of every harmonic only
            // without wheels, so with wheels the first wheelbase is skipped.
            let values = &r.responses[k].values;
            let skip = ((model.lead_position_m()
                - model
                    .wheels()
                    .iter()
                    .map(|w| w.position_m)
                    .fold(0.0, f64::min))
                / speed
                * r.sample_rate_hz)
                .ceil() as usize;
            let end = ((length / speed) * r.sample_rate_hz) as usize;
            let time_ms =
                values[skip..end].iter().map(|v| v * v).sum::<f64>() / (end - skip) as f64;
            let rel = (time_ms - spectral) / spectral;
            eprintln!(
                "{name} {}: time {time_ms:.6} spectral {spectral:.6} rel {rel:+.5}",
                r.responses[k].output
            );
            assert!(
                rel.abs() <= 0.01,
                "{name} {}: time-domain {time_ms} vs spectral {spectral} (rel {rel:+.4})",
                r.responses[k].output
            );
        }
    }
}

/// A Welch estimate (Hann windows of 2^12 points, half overlap) of a realisation against the
/// class, averaged over octave bands. With K segments and B bins per band the estimate's
/// relative standard deviation is about 1/√(K·B/2) (Hann halves the independent bins), ≤ 3.5 %
/// for the bands below; the tolerance is 12 % (3.5σ). The realisation itself is sampled on a
/// grid ≥ 4 points per shortest wavelength, whose linear interpolation is not involved here.
#[test]
fn an_iso8608_realisation_has_the_class_psd() {
    let length = 400.0;
    let class = RoadClass::D;
    let z = iso8608_realisation(class, length, (0.5, 80.0), 2.5e-3, 3, 0);
    let n = z.len() - 1;
    let dx = length / n as f64;
    let seg = 4096;
    let window: Vec<f64> = (0..seg)
        .map(|j| 0.5 - 0.5 * (2.0 * PI * j as f64 / seg as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let starts: Vec<usize> = (0..)
        .map(|k| k * seg / 2)
        .take_while(|s| s + seg <= n)
        .collect();
    let dn = 1.0 / (seg as f64 * dx);
    for (lo, hi) in [(1.0, 2.0), (4.0, 8.0), (16.0, 32.0), (32.0, 64.0)] {
        let bins: Vec<usize> = (1..seg / 2)
            .filter(|&b| b as f64 * dn >= lo && (b as f64) * dn < hi)
            .collect();
        let (mut estimate, mut class_mean) = (0.0, 0.0);
        for &b in &bins {
            let mut p = 0.0;
            for &s in &starts {
                let mut acc = Complex64::default();
                for j in 0..seg {
                    acc += Complex64::from_polar(
                        z[s + j] * window[j],
                        -2.0 * PI * (b * j) as f64 / seg as f64,
                    );
                }
                p += 2.0 * acc.norm_sqr() * dx / power;
            }
            estimate += p / starts.len() as f64;
            class_mean += class.spatial_psd_m3(b as f64 * dn);
        }
        let ratio = estimate / class_mean;
        eprintln!(
            "Welch {lo}-{hi} cycles/m: {ratio:.4} ({} bins, {} segments)",
            bins.len(),
            starts.len()
        );
        assert!(
            (ratio - 1.0).abs() <= 0.12,
            "Welch PSD over {lo}–{hi} cycles/m is {ratio} of class {class}'s ({} bins, {} segments)",
            bins.len(),
            starts.len()
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Wheels: envelope against geometry, the second impact at L/v
// ---------------------------------------------------------------------------------------------

#[test]
fn a_wheel_envelope_matches_the_geometry_of_gaps_and_steps() {
    let r = 0.1016;
    // A gap of width w from x = 1: the hub drops R − √(R² − w²/4) at its centre.
    for w in [0.005, 0.02, 0.05] {
        let p = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, -w / 2.0),
            (1.0 + w, -w / 2.0),
            (1.0 + w, 0.0),
            (3.0, 0.0),
        ];
        let e = wheel::envelope(&p, r, &[1.0 + w / 2.0, 1.0 + w / 4.0, 0.9, 1.0 + w + 0.2]);
        let drop = r - (r * r - w * w / 4.0).sqrt();
        assert!(
            (e[0] + drop).abs() <= 1e-14,
            "centre of a {w} m gap: {} vs {}",
            e[0],
            -drop
        );
        // A quarter in: held by the nearer edge, √(R² − (w/4)²) − R.
        let quarter = (r * r - w * w / 16.0).sqrt() - r;
        assert!((e[1] - quarter).abs() <= 1e-14);
        assert_eq!(e[2], 0.0);
        assert_eq!(e[3], 0.0);
    }
    // A step up of H at x = 1: the hub meets the edge at d = √(R² − (R − H)²) before it and
    // then rises as H − R + √(R² − d²).
    let height = 0.03;
    let p = [(0.0, 0.0), (1.0, 0.0), (1.0, height), (3.0, height)];
    let contact = (r * r - (r - height).powi(2)).sqrt();
    for d in [contact * 1.01, contact * 0.99, contact * 0.5, 0.0, -0.01] {
        let e = wheel::envelope(&p, r, &[1.0 - d])[0];
        let expected = if d >= contact {
            0.0
        } else if d <= 0.0 {
            height
        } else {
            height - r + (r * r - d * d).sqrt()
        };
        assert!(
            (e - expected).abs() <= 1e-14,
            "step up, {d} m before: {e} vs {expected}"
        );
    }
    // A drop of D at x = 1: over the edge the hub follows √(R² − d²) − R down to −D.
    let depth = 0.05;
    let p = [(0.0, 0.0), (1.0, 0.0), (1.0, -depth), (3.0, -depth)];
    for d in [-0.01, 0.0, 0.02, 0.05, 0.09] {
        let e = wheel::envelope(&p, r, &[1.0 + d])[0];
        let expected = if d <= 0.0 {
            0.0
        } else {
            ((r * r - d * d).max(0.0).sqrt() - r).max(-depth)
        };
        assert!(
            (e - expected).abs() <= 1e-14,
            "drop, {d} m past the edge: {e} vs {expected}"
        );
    }
}

#[test]
fn the_rear_wheels_meet_a_curb_drop_a_wheelbase_later() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let chassis = model.mass_index("chassis").unwrap();
    let speed = 1.0;
    let segments = [
        Segment::Flat { length_m: 0.5 },
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.5 },
    ];
    let options = SimulateOptions::new(vec![chassis], Quantity::Acceleration);
    let r = simulate_with(&model, &cushion_of(&model), &segments, speed, &options).unwrap();
    let front = r.ground.iter().find(|g| g.link == "front-tires").unwrap();
    let rear = r.ground.iter().find(|g| g.link == "rear-tires").unwrap();
    let wheelbase = front.position_m - rear.position_m;
    let first_drop = |h: &[f64]| r.time_s[h.iter().position(|&z| z < -1e-12).unwrap()];
    let dt = first_drop(&rear.height_m) - first_drop(&front.height_m);
    assert!(
        (dt - wheelbase / speed).abs() <= 1.0 / r.sample_rate_hz,
        "second drop {dt} s after the first, expected L/v = {} s",
        wheelbase / speed
    );
    // Each wheel lands on the lower level 50 mm down.
    assert!((front.height_m.last().unwrap() + 0.05).abs() < 1e-12);
    // The chassis feels two impacts: one when the casters drop, one L/v later.
    let a = &r.responses[0].values;
    let t_front = first_drop(&front.height_m);
    let peak_in = |from: f64, to: f64| {
        (0..a.len())
            .filter(|&i| r.time_s[i] >= from && r.time_s[i] < to)
            .map(|i| a[i].abs())
            .fold(0.0, f64::max)
    };
    let first = peak_in(t_front, t_front + 0.2);
    let second = peak_in(
        t_front + wheelbase / speed,
        t_front + wheelbase / speed + 0.2,
    );
    let between = peak_in(
        t_front + wheelbase / speed - 0.1,
        t_front + wheelbase / speed,
    );
    assert!(
        first > 5.0 && second > 5.0,
        "impacts of {first} and {second} m/s²"
    );
    assert!(
        second > 2.0 * between,
        "the second impact ({second}) stands out of the decay ({between})"
    );
}

#[test]
fn the_paper_model_has_no_wheels_and_every_ground_link_sees_the_same_input() {
    let model = seed();
    assert!(model.wheels().is_empty());
    let text = Model::built_in_text("weerapong2021").unwrap();
    assert!(!text.contains("[[wheel]]"));
    let r = simulate_with(
        &model,
        &cushion_of(&model),
        &[Segment::Bump {
            height_m: 0.013,
            length_m: 0.06,
        }],
        1.0,
        &SimulateOptions::new(vec![0], Quantity::Displacement),
    )
    .unwrap();
    assert_eq!(r.ground.len(), 2);
    assert_eq!(r.ground[0].height_m, r.ground[1].height_m);
    // With wheels the spectral response carries the wheelbase delay; without, none.
    let wheeled = Model::built_in("weerapong2021-wheels").unwrap();
    let sys = System::assemble(&wheeled).at_speed(&wheeled, 1.0);
    assert!(sys.has_ground_delays());
    assert!(!System::assemble(&model)
        .at_speed(&model, 1.0)
        .has_ground_delays());
}

// ---------------------------------------------------------------------------------------------
// The two propagations agree on the paper's model over a rough road
// ---------------------------------------------------------------------------------------------

#[test]
fn the_modal_map_agrees_with_the_matrix_exponential_over_a_road() {
    let model = seed();
    let system = System::assemble(&model);
    let h = 1.0 / 2000.0;
    let n = 20000;
    let z = iso8608_realisation(RoadClass::D, 10.0, (0.5, 80.0), 5e-4, 5, 0);
    let u: Vec<f64> = (0..n).map(|k| z[k % z.len()]).collect();
    let ground = GroundMotion {
        samples: vec![&u, &u],
        before_m: None,
    };
    let outputs: Vec<usize> = (0..9).collect();
    let modal = TimeIntegrator::with_propagation(&system, h, Propagation::Modal).unwrap();
    let dense = TimeIntegrator::with_propagation(&system, h, Propagation::Dense).unwrap();
    assert_eq!(modal.propagation(), Propagation::Modal);
    for q in [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::Acceleration,
    ] {
        let a = modal
            .run(&InitialState::rest(9), &ground, &outputs, q)
            .unwrap();
        let b = dense
            .run(&InitialState::rest(9), &ground, &outputs, q)
            .unwrap();
        for o in 0..9 {
            let scale = max_abs(&b[o]);
            let diff = a[o]
                .iter()
                .zip(&b[o])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(
                diff <= 1e-9 * scale,
                "{} {}: {diff:e} of {scale:e}",
                model.masses()[o].id,
                q.name()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The command line
// ---------------------------------------------------------------------------------------------

struct TempFile(PathBuf);
impl TempFile {
    fn new(stem: &str, ext: &str, text: &str) -> TempFile {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!(
            "cushionopt-timedomain-{}-{n}-{stem}.{ext}",
            std::process::id()
        ));
        std::fs::write(&path, text).unwrap();
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().unwrap()
    }
}
impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn assert_bad(args: &[&str], needles: &[&str]) {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 2, "{args:?} should exit 2:\n{stderr}");
    assert!(stdout.is_empty(), "{args:?} printed to stdout: {stdout}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: `{n}` not in:\n{stderr}");
    }
    assert!(stderr.contains("hint:"), "{args:?}: no hint in:\n{stderr}");
}

#[test]
fn bad_input_exits_2_with_the_culprit_and_the_fix() {
    let empty = TempFile::new("empty", "csv", "");
    let backwards = TempFile::new("backwards", "csv", "x_m,z_m\n0,0\n0.5,0.01\n0.4,0\n");
    let nan = TempFile::new("nan", "csv", "x_m,z_m\n0,0\n0.5,NaN\n");
    let init = TempFile::new(
        "init",
        "csv",
        "dof,displacement_m,velocity_m_s\nhead,0.01,0\nneck,0,0\n",
    );
    let base = Model::built_in_text("weerapong2021").unwrap();
    let wheel_on_cushion = TempFile::new(
        "wheel",
        "toml",
        &format!("{base}\n[[wheel]]\nlink = \"cushion\"\nposition_m = 0.0\nradius_m = 0.3\n"),
    );
    let s = |f: &TempFile| format!("file:{}", f.path());
    let (e, b, n) = (s(&empty), s(&backwards), s(&nan));
    let wheel_model = wheel_on_cushion.path().to_string();
    assert_bad(
        &["simulate", "--profile", &e, "--speed", "1m/s"],
        &["empty", "x_m,z_m"],
    );
    assert_bad(
        &["simulate", "--profile", &b, "--speed", "1m/s"],
        &[":4", "x_m", "does not increase", "sort"],
    );
    assert_bad(
        &["simulate", "--profile", &n, "--speed", "1m/s"],
        &[":3", "z_m", "finite"],
    );
    assert_bad(
        &[
            "simulate",
            "--profile",
            "bump:NaNmm:60mm",
            "--speed",
            "1m/s",
        ],
        &["--profile", "finite"],
    );
    assert_bad(
        &["simulate", "--profile", "flat:-2m", "--speed", "1m/s"],
        &["--profile", "positive"],
    );
    assert_bad(
        &["simulate", "--profile", "flat:2m", "--speed", "-1m/s"],
        &["--speed", "positive"],
    );
    assert_bad(
        &["simulate", "--profile", "flat:2m", "--speed", "1"],
        &["--speed", "no unit", "1m/s"],
    );
    assert_bad(
        &[
            "simulate",
            "--profile",
            "flat:2m",
            "--speed",
            "1m/s",
            "--sample-rate",
            "300",
        ],
        &["--sample-rate", "band", "at least 640 Hz"],
    );
    assert_bad(
        &[
            "simulate",
            "--profile",
            "gaps:5mm:50mm:1m",
            "--speed",
            "3m/s",
            "--sample-rate",
            "1000",
        ],
        &[
            "--sample-rate",
            "shortest profile feature",
            "at least 2400 Hz",
        ],
    );
    assert_bad(
        &[
            "simulate",
            "--model",
            &wheel_model,
            "--profile",
            "flat:1m",
            "--speed",
            "1m/s",
        ],
        &[
            "wheel[0].link",
            "not a ground link",
            "front-tires, rear-tires",
        ],
    );
    assert_bad(
        &[
            "simulate",
            "--profile",
            "flat:1m",
            "--speed",
            "1m/s",
            "--initial",
            init.path(),
        ],
        &[":3", "`neck` is not a DOF", "head"],
    );
    assert_bad(
        &["simulate", "--profile", "hill:2m", "--speed", "1m/s"],
        &["unknown profile segment", "bump:13mm:60mm"],
    );
    assert_bad(
        &[
            "simulate",
            "--model",
            "weerapong2021",
            "--set",
            "rear-tires.radius=0.3m",
            "--profile",
            "flat:1m",
            "--speed",
            "1m/s",
        ],
        &["no wheel"],
    );
}

#[test]
fn simulate_writes_csv_json_and_table_and_a_seed_is_reproducible() {
    let args = [
        "simulate",
        "--profile",
        "iso8608:C:5m",
        "--speed",
        "1m/s",
        "--seed",
        "42",
        "--format",
        "csv",
        "--output",
        "head,seat,ground",
    ];
    let (code, a, err) = run(&args);
    assert_eq!(code, 0, "{err}");
    let (_, b, _) = run(&args);
    assert_eq!(a, b, "the same seed gives the same output");
    let mut other = args;
    other[6] = "43";
    assert_ne!(run(&other).1, a);
    let header = a.lines().next().unwrap();
    assert_eq!(
        header,
        "time_s,ground_front-tires_m,ground_rear-tires_m,head_acceleration_m_s2,seat_acceleration_m_s2"
    );
    assert_eq!(a.lines().count(), 1 + 5 * 2000 + 1);

    let (code, json, err) = run(&[
        "simulate",
        "--model",
        "weerapong2021-wheels",
        "--profile",
        "flat:0.5m",
        "--profile",
        "step:-50mm",
        "--profile",
        "flat:1m",
        "--speed",
        "1m/s",
        "--format",
        "json",
        "--quantity",
        "displacement",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["schema"], "cushionopt.simulate/1");
    assert_eq!(v["cushionopt_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(v["model"], "weerapong2021-wheels");
    assert_eq!(v["sample_rate_hz"], 2000.0);
    let t = v["time_s"].as_array().unwrap();
    assert_eq!(v["ground"]["rear-tires"].as_array().unwrap().len(), t.len());
    let head = &v["responses"][0];
    assert_eq!(head["output"], "head");
    assert_eq!(head["quantity"], "displacement");
    // After the drop the occupant settles 50 mm lower.
    let last = head["values"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    assert!((last + 0.05).abs() < 2e-3, "head ends at {last}");

    // Free vibration from --initial.
    let init = TempFile::new(
        "free",
        "csv",
        "dof,displacement_m,velocity_m_s\nhead,0.01,0\n",
    );
    let (code, table, err) = run(&[
        "simulate",
        "--profile",
        "flat:2m",
        "--speed",
        "1m/s",
        "--initial",
        init.path(),
        "--quantity",
        "displacement",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(table.contains("peak") && table.contains("(mm)"), "{table}");
    let row = table
        .lines()
        .find(|l| l.trim_start().starts_with("head"))
        .unwrap();
    // output, peak (mm), at (s), r.m.s. (mm): the initial displacement is the peak, at time 0.
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(cells[1], "10", "{row}");
    assert_eq!(cells[2], "0", "{row}");
}

#[test]
fn simulate_judges_accelerations_by_iso_2631_and_nothing_else() {
    let run = |quantity: &str| -> serde_json::Value {
        common::json(&[
            "simulate",
            "--profile",
            "flat:1m",
            "--profile",
            "bump:13mm:60mm",
            "--profile",
            "flat:2m",
            "--speed",
            "1m/s",
            "--output",
            "seat,head",
            "--quantity",
            quantity,
            "--format",
            "json",
        ])
    };
    let doc = run("acceleration");
    let rate = doc["sample_rate_hz"].as_f64().unwrap();
    for r in doc["responses"].as_array().unwrap() {
        let values: Vec<f64> = r["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let e = cushionopt::exposure::evaluate(
            &values,
            rate,
            cushionopt::exposure::ChannelWeighting::Wk,
            cushionopt::exposure::Options { remove_mean: false },
        )
        .unwrap();
        let x = &r["exposure"];
        assert_eq!(x["weighting"], "Wk");
        assert_eq!(x["a_w_m_s2"].as_f64().unwrap(), e.metrics.a_w_m_s2);
        assert_eq!(x["vdv_m_s175"].as_f64().unwrap(), e.metrics.vdv_m_s175);
        // A threshold is a shock: the r.m.s. method underestimates it.
        assert_eq!(x["rms_underestimates"], true, "{x}");
    }
    let doc = run("displacement");
    for r in doc["responses"].as_array().unwrap() {
        assert!(r.get("exposure").is_none(), "only accelerations are judged");
    }
}

// ---------------------------------------------------------------------------------------------
// A model with wheels: `frf --speed` against a steady sine through `simulate`
// ---------------------------------------------------------------------------------------------

/// The wheeled model at 1 m/s: the rear wheels meet the sine L/v = 0.42 s after the casters, so
/// the steady response is the frequency response with the rear input delayed by e^(−jωL/v), which
/// `frf --speed` computes. Point contacts (the frequency response is of the linear system; a
/// rolling disc filters the profile before it reaches the tire). The window ends when the casters
/// leave the sine and starts after the transient of the rear wheels' start has died (35/σ), so
/// both inputs are steady sines in it; the tolerance is the steady-sine test's (the hold's
/// aliasing, about (f/fs)² × the seat's high-frequency plateau).
#[test]
fn frf_at_speed_and_a_steady_sine_through_simulate_agree_on_a_wheeled_model() {
    let model = Model::built_in("weerapong2021-wheels")
        .unwrap()
        .with_point_contacts();
    let speed = 1.0;
    let fs = 100_000.0;
    let amplitude = 0.005;
    // fs/f a whole number, so the window holds whole periods (else leakage of order 1e-5).
    // And ωL/v = 5.28 rad (−1.0 rad modulo 2π): the delay moves the answer far.
    let frequency: f64 = 2.0;
    assert_eq!((fs / frequency).fract(), 0.0);
    let unwheeled = System::assemble(&model);
    let delayed = System::assemble(&model).at_speed(&model, speed);
    assert!(delayed.has_ground_delays());
    let slowest = ModalExpansion::new(&unwheeled)
        .unwrap()
        .poles
        .iter()
        .map(|p| -p.re)
        .fold(f64::INFINITY, f64::min);
    let wheelbase = model.lead_position_m()
        - model
            .wheels()
            .iter()
            .map(|w| w.position_m)
            .fold(f64::INFINITY, f64::min);
    assert!((wheelbase - 0.42).abs() < 1e-12, "{wheelbase}");
    let periods = 20.0;
    let length = wheelbase + speed * (35.0 / slowest + periods / frequency);
    let dx = speed / fs;
    let points: Vec<(f64, f64)> = (0..=(length / dx).ceil() as usize)
        .map(|j| {
            let x = j as f64 * dx;
            (x, amplitude * (2.0 * PI * frequency * x / speed).sin())
        })
        .collect();
    let length = points.last().unwrap().0;
    let profile = [Segment::File {
        source: "sine".into(),
        points,
    }];
    let head = model.mass_index("head").unwrap();
    let seat = model.mass_index("seat").unwrap();
    // The same frequency through the command line (JSON: magnitude and phase of y/z at 2 Hz).
    let doc = common::json(&[
        "frf",
        "--model",
        "weerapong2021-wheels",
        "--speed",
        "1m/s",
        "--output",
        "head,seat",
        "--fmin",
        "2",
        "--fmax",
        "3",
        "--points",
        "2",
        "--spacing",
        "linear",
        "--format",
        "json",
    ]);
    let exact = frf::direct_response(&delayed, Excitation::Ground, frequency).unwrap();
    let in_phase = frf::direct_response(&unwheeled, Excitation::Ground, frequency).unwrap();
    for (k, dof) in [head, seat].into_iter().enumerate() {
        let r = &doc["responses"][k];
        let cli = Complex64::from_polar(
            r["magnitude"][0].as_f64().unwrap(),
            r["phase_deg"][0].as_f64().unwrap().to_radians(),
        );
        let rel = (cli - exact[dof]).norm() / exact[dof].norm();
        assert!(
            rel < 1e-12,
            "frf --speed {dof}: {cli} vs {} ({rel:e})",
            exact[dof]
        );
        // The delay matters at this frequency: without it the answer is far off.
        assert!((in_phase[dof] - exact[dof]).norm() > 0.05 * exact[dof].norm());
    }
    let mut options = SimulateOptions::new(vec![head, seat], Quantity::Displacement);
    options.sample_rate_hz = Some(fs);
    for quantity in [Quantity::Displacement, Quantity::Acceleration] {
        options.quantity = quantity;
        let r = simulate_with(&model, &cushion_of(&model), &profile, speed, &options).unwrap();
        let per_period = (fs / frequency).round() as usize;
        let window = periods as usize * per_period;
        let end = (length / speed * fs).floor() as usize;
        let start = end - window;
        for (k, dof) in [head, seat].into_iter().enumerate() {
            let (mut s, mut c) = (0.0, 0.0);
            for i in start..end {
                let phase = 2.0 * PI * frequency * r.time_s[i];
                s += r.responses[k].values[i] * phase.sin();
                c += r.responses[k].values[i] * phase.cos();
            }
            let measured = Complex64::new(s, c) * (2.0 / window as f64) / amplitude;
            let expected = exact[dof] * quantity.factor(2.0 * PI * frequency);
            let rel = (measured - expected).norm() / expected.norm();
            eprintln!(
                "wheels {} {}: rel {rel:.2e}",
                r.responses[k].output,
                quantity.name()
            );
            assert!(
                rel <= 1e-6,
                "{} {}: {measured} vs {expected} (rel {rel:e})",
                r.responses[k].output,
                quantity.name()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The batch API: several cushions on one course
// ---------------------------------------------------------------------------------------------

/// `simulate_cushions` lays the course once and integrates the cushions in parallel; each result
/// is bit for bit the single-cushion `simulate` (every f64 compared with ==), on the wheeled model
/// over a threshold and a curb drop and on the paper's model over an ISO 8608 road.
#[test]
fn the_batch_of_cushions_equals_the_single_cushion_path_bit_for_bit() {
    use cushionopt::design::catalog::Catalog;
    use cushionopt::study::simulate::simulate_cushions;
    let cushions = Catalog::built_in().cushions;
    assert!(cushions.len() >= 7);
    let courses: [(Model, Vec<&str>); 2] = [
        (
            Model::built_in("weerapong2021-wheels").unwrap(),
            vec![
                "flat:0.5m",
                "bump:13mm:60mm",
                "flat:1m",
                "step:-50mm",
                "flat:1m",
            ],
        ),
        (seed(), vec!["iso8608:C:20m"]),
    ];
    for (model, specs) in courses {
        let profile: Vec<Segment> = specs
            .iter()
            .enumerate()
            .map(|(i, s)| {
                cushionopt::load::profile::parse_segment(s, i, |_| unreachable!()).unwrap()
            })
            .collect();
        let mut options = SimulateOptions::new(vec![0, 3, 8], Quantity::Acceleration);
        options.seed = 11;
        let scenario =
            cushionopt::study::Scenario::new(model.clone(), Catalog::built_in(), None, &[])
                .unwrap();
        let batch = simulate_cushions(&scenario, &cushions, &profile, 1.2, &options).unwrap();
        assert_eq!(batch.len(), cushions.len());
        for (c, b) in cushions.iter().zip(&batch) {
            // The single-cushion study, on the scenario that chooses this cushion.
            let one = cushionopt::study::Scenario::new(
                model.clone(),
                Catalog::built_in(),
                Some(&c.id),
                &[],
            )
            .unwrap();
            let single = simulate(&one, &profile, 1.2, &options).unwrap();
            assert_eq!(&single, b, "cushion {}", c.id);
            assert_eq!(b.cushion, c.id);
        }
        // Different cushions give different responses (the batch is not one result repeated).
        assert_ne!(batch[0].responses, batch[1].responses);
    }
}

/// `simulate` of a scenario integrates its cushion as it stands in the model: a changed damping
/// is the damping simulated (the same bits as that cushion given to the batch), under the
/// catalogue cushion's id.
#[test]
fn a_scenario_simulates_its_cushion_with_the_changes() {
    use cushionopt::design::catalog::{Catalog, Cushion};
    use cushionopt::study::simulate::simulate_cushions;
    use cushionopt::study::Scenario;
    let base = Model::built_in("weerapong2021").unwrap();
    let changed = Scenario::new(
        base.clone(),
        Catalog::built_in(),
        Some("jay-j2"),
        &["cushion.damping=5000Ns/m".to_string()],
    )
    .unwrap();
    let plain = Scenario::new(base, Catalog::built_in(), Some("jay-j2"), &[]).unwrap();
    let profile = [
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.0 },
    ];
    let options = SimulateOptions::new(vec![8], Quantity::Acceleration);
    let got = simulate(&changed, &profile, 1.0, &options).unwrap();
    assert_eq!(got.cushion, "jay-j2");
    let jay = Cushion {
        damping_n_s_per_m: 5000.0,
        ..plain.cushion.clone()
    };
    let expected = simulate_cushions(&plain, &[jay], &profile, 1.0, &options)
        .unwrap()
        .remove(0);
    assert_eq!(got, expected);
    let undamped = simulate(&plain, &profile, 1.0, &options).unwrap();
    assert_ne!(got.responses, undamped.responses);
}
