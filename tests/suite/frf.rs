//! The frequency-response core against independent references: closed-form 1- and 2-DOF
//! results, reciprocity, the static and high-frequency limits, and the modal fast path against
//! the direct solve.

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

use cushionopt::model::system::System;
use cushionopt::model::{Change, Model, Parameter};
use cushionopt::response::frf::{self, Excitation, Method, Spacing};
use cushionopt::response::modal::{self, ModalExpansion};
use num_complex::Complex64;
use std::f64::consts::PI;

fn seed() -> Model {
    Model::built_in("weerapong2021").unwrap()
}

fn one_dof(m: f64, k: f64, c: f64) -> Model {
    let text = format!(
        "[model]\nid = \"one\"\ncushion_link = \"spring\"\n\
         [[mass]]\nid = \"m\"\nmass_kg = {m}\n\
         [[link]]\nid = \"spring\"\nfrom = \"ground\"\nto = \"m\"\nstiffness_n_per_m = {k}\ndamping_n_s_per_m = {c}\n"
    );
    Model::from_toml_str(&text, "one-dof").unwrap()
}

fn two_dof(m1: f64, m2: f64, k1: f64, c1: f64, k2: f64, c2: f64) -> Model {
    let text = format!(
        "[model]\nid = \"two\"\ncushion_link = \"upper\"\n\
         [[mass]]\nid = \"a\"\nmass_kg = {m1}\n[[mass]]\nid = \"b\"\nmass_kg = {m2}\n\
         [[link]]\nid = \"lower\"\nfrom = \"ground\"\nto = \"a\"\nstiffness_n_per_m = {k1}\ndamping_n_s_per_m = {c1}\n\
         [[link]]\nid = \"upper\"\nfrom = \"a\"\nto = \"b\"\nstiffness_n_per_m = {k2}\ndamping_n_s_per_m = {c2}\n"
    );
    Model::from_toml_str(&text, "two-dof").unwrap()
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    frf::frequency_grid(lo, hi, n, Spacing::Log).unwrap()
}

#[test]
fn one_dof_matches_closed_form_base_excitation_and_receptance() {
    let (m, k, c) = (80.0, 60000.0, 900.0);
    let sys = System::assemble(&one_dof(m, k, c));
    let f = log_grid(0.01, 1000.0, 301);
    for method in [Method::Direct, Method::Modal] {
        let t = frf::frequency_response(&sys, Excitation::Ground, &[0], &f, method).unwrap();
        let r = frf::frequency_response(&sys, Excitation::Force(0), &[0], &f, method).unwrap();
        for (i, &fi) in f.iter().enumerate() {
            let w = 2.0 * PI * fi;
            let den = Complex64::new(k - m * w * w, c * w);
            let transmissibility = Complex64::new(k, c * w) / den;
            let receptance = 1.0 / den;
            // Both are a handful of rounded operations away from the closed form.
            assert!(
                rel(t[0][i], transmissibility) < 1e-12,
                "{method:?} T at {fi} Hz"
            );
            assert!(rel(r[0][i], receptance) < 1e-12, "{method:?} R at {fi} Hz");
        }
    }
}

#[test]
fn two_dof_matches_cramer_rule() {
    let (m1, m2, k1, c1, k2, c2) = (16.5, 80.0, 66000.0, 1000.0, 40000.0, 600.0);
    let sys = System::assemble(&two_dof(m1, m2, k1, c1, k2, c2));
    let f = log_grid(0.05, 200.0, 401);
    for method in [Method::Direct, Method::Modal] {
        let t = frf::frequency_response(&sys, Excitation::Ground, &[0, 1], &f, method).unwrap();
        let r = frf::frequency_response(&sys, Excitation::Force(1), &[0, 1], &f, method).unwrap();
        for (i, &fi) in f.iter().enumerate() {
            let w = 2.0 * PI * fi;
            let z1 = Complex64::new(k1, c1 * w);
            let z2 = Complex64::new(k2, c2 * w);
            let d11 = z1 + z2 - m1 * w * w;
            let d22 = z2 - m2 * w * w;
            let det = d11 * d22 - z2 * z2;
            // Ground input: F = (z1, 0).
            assert!(
                rel(t[0][i], z1 * d22 / det) < 1e-10,
                "{method:?} T_a at {fi}"
            );
            assert!(
                rel(t[1][i], z1 * z2 / det) < 1e-10,
                "{method:?} T_b at {fi}"
            );
            // Unit force on b: receptances H_ab and H_bb.
            assert!(rel(r[0][i], z2 / det) < 1e-10, "{method:?} H_ab at {fi}");
            assert!(rel(r[1][i], d11 / det) < 1e-10, "{method:?} H_bb at {fi}");
        }
    }
}

#[test]
fn receptance_is_reciprocal() {
    let sys = System::assemble(&seed());
    for &f in &[0.3, 2.0, 4.7, 11.0, 60.0] {
        let columns: Vec<Vec<Complex64>> = (0..9)
            .map(|j| frf::direct_response(&sys, Excitation::Force(j), f).unwrap())
            .collect();
        for i in 0..9 {
            for j in 0..i {
                let (hij, hji) = (columns[j][i], columns[i][j]);
                assert!(rel(hij, hji) < 1e-11, "H_{i}{j} != H_{j}{i} at {f} Hz");
            }
        }
    }
}

#[test]
fn transmissibility_tends_to_one_at_low_frequency() {
    // K·1 = k_g and C·1 = c_g (internal links cancel on a rigid translation), so
    // D(s)·1 = s²M·1 + F(s) and T = 1 − s² D(s)⁻¹ M·1 = 1 − s² K⁻¹ M·1 + O(s³).
    let sys = System::assemble(&seed());
    let f = 1e-4;
    let s2 = -(2.0 * PI * f).powi(2);
    let second_order = sys
        .stiffness
        .clone()
        .lu()
        .solve(&sys.mass_kg)
        .unwrap()
        .map(|x| -s2 * x);
    for method in [Method::Direct, Method::Modal] {
        let t = frf::frequency_response(
            &sys,
            Excitation::Ground,
            &(0..9).collect::<Vec<_>>(),
            &[f],
            method,
        )
        .unwrap();
        for i in 0..9 {
            let deviation = t[i][0] - 1.0;
            // The O(s³) term is O(ω c/k) ≈ 1e-4 relative here; rounding is ~1e-7 of the deviation.
            assert!(
                (deviation.re / second_order[i] - 1.0).abs() < 1e-3,
                "{method:?} DOF {i}: {deviation}"
            );
            assert!(deviation.norm() < 1e-7);
        }
    }
}

#[test]
fn chassis_transmissibility_follows_its_high_frequency_asymptote() {
    // Far above every resonance the chassis sees only the tires' dampers against its own
    // inertia: |T| → (c1f + c1r) / (m1 ω).
    let sys = System::assemble(&seed());
    let f = 1e5;
    let t = frf::direct_response(&sys, Excitation::Ground, f).unwrap()[0].norm();
    let asymptote = 1000.0 / (16.5 * 2.0 * PI * f);
    assert!((t / asymptote - 1.0).abs() < 1e-3, "{t} vs {asymptote}");
}

#[test]
fn modal_path_agrees_with_direct_solve_across_the_band() {
    let seed = seed();
    let catalog = cushionopt::design::catalog::Catalog::built_in();
    let f = log_grid(0.1, 100.0, 2000);
    let all: Vec<usize> = (0..9).collect();
    for cushion in &catalog.cushions {
        let model = seed
            .with_cushion(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m)
            .unwrap();
        let sys = System::assemble(&model);
        for excitation in [
            Excitation::Ground,
            Excitation::Force(8),
            Excitation::Force(2),
        ] {
            let direct =
                frf::frequency_response(&sys, excitation, &all, &f, Method::Direct).unwrap();
            let expansion = ModalExpansion::new(&sys).unwrap();
            for o in 0..9 {
                let c = expansion.output_coefficients(excitation, o);
                for (i, &fi) in f.iter().enumerate() {
                    let modal = expansion.evaluate(&c, Complex64::new(0.0, 2.0 * PI * fi));
                    let e = rel(modal, direct[o][i]);
                    assert!(
                        e < 1e-9,
                        "{}: {excitation:?} DOF {o} at {fi} Hz: {e:e}",
                        cushion.id
                    );
                }
            }
        }
    }
}

#[test]
fn undamped_modes_are_mass_normalised_and_match_the_undamped_poles() {
    let seed = seed();
    let undamped: Vec<Change> = seed
        .links()
        .iter()
        .map(|l| Change::new(Parameter::Damping(l.id.clone()), 0.0))
        .collect();
    let model = seed.with_changes(&undamped).unwrap();
    let sys = System::assemble(&model);
    let modes = modal::undamped_modes(&sys).unwrap();
    assert_eq!(modes.len(), 9);
    for m in &modes {
        let w2 = (2.0 * PI * m.frequency_hz).powi(2);
        let phi = nalgebra::DVector::from_vec(m.shape.clone());
        let mass = (phi.transpose() * sys.mass_matrix() * &phi)[(0, 0)];
        let stiff = (phi.transpose() * &sys.stiffness * &phi)[(0, 0)];
        assert!((mass - 1.0).abs() < 1e-12, "φᵀMφ = {mass}");
        assert!(
            (stiff / w2 - 1.0).abs() < 1e-10,
            "φᵀKφ = {stiff}, ω² = {w2}"
        );
    }
    // With C = 0 the state matrix's poles are ±jω_r: the same frequencies from another solver.
    let undamped_poles = modal::damp(&ModalExpansion::new(&sys).unwrap());
    assert_eq!(undamped_poles.len(), 9);
    for (p, m) in undamped_poles.iter().zip(&modes) {
        assert!(p.damping_ratio.abs() < 1e-12);
        assert!((p.damped_frequency_hz / m.frequency_hz - 1.0).abs() < 1e-10);
    }
}

#[test]
fn damped_poles_are_roots_of_the_dynamic_stiffness() {
    let sys = System::assemble(&seed());
    let expansion = ModalExpansion::new(&sys).unwrap();
    assert_eq!(expansion.poles.len(), 18);
    for (p, phi) in expansion.poles.iter().zip(&expansion.shapes) {
        let residual = (sys.dynamic_stiffness(*p) * phi).norm();
        let scale = sys.dynamic_stiffness(*p).norm() * phi.norm();
        assert!(residual < 1e-12 * scale, "pole {p}: residual {residual:e}");
        assert!(p.re < 0.0, "the damped seed model is stable");
    }
    // Each complex pair is listed once and each real pole alone: 3 pairs + 12 real = 15.
    let damped = modal::damp(&expansion);
    let pairs = damped
        .iter()
        .filter(|d| d.damped_frequency_hz > 0.0)
        .count();
    assert_eq!(2 * pairs + (damped.len() - pairs), 18);
    assert!(damped
        .windows(2)
        .all(|w| w[0].natural_frequency_hz <= w[1].natural_frequency_hz));
}

#[test]
fn assembled_matrices_are_symmetric_and_carry_the_papers_terms() {
    let sys = System::assemble(&seed());
    assert_eq!(sys.stiffness, sys.stiffness.transpose());
    assert_eq!(sys.damping, sys.damping.transpose());
    // Eq. (3) as corrected in conventions.md, vector-vicair cushion.
    let k = &sys.stiffness;
    assert_eq!(k[(0, 0)], 95040.0 + 60000.0 + 6000.0); // A1
    assert_eq!(k[(2, 2)], 25500.0 + 894.1 + 53640.0); // C2
    assert_eq!(k[(2, 7)], -53640.0); // C4
    assert_eq!(k[(7, 2)], -53640.0); // H1, missing from the printed row 8
    assert_eq!(k[(7, 7)], 3.0 * 53640.0); // H3 (stiffness part)
    assert_eq!(sys.damping[(7, 7)], 3.0 * 3651.0);
    assert_eq!(sys.ground_stiffness[0], 66000.0); // J3
    assert_eq!(sys.ground_damping[0], 1000.0);
    assert!(sys.ground_stiffness.iter().skip(1).all(|&x| x == 0.0));
}

#[test]
fn phase_unwraps_continuously_and_lags() {
    let sys = System::assemble(&seed());
    let f = log_grid(0.1, 100.0, 4000);
    let h = frf::frequency_response(&sys, Excitation::Ground, &[8], &f, Method::Modal).unwrap();
    let phase = frf::unwrap_phase_deg(&h[0]);
    assert!(phase[0].abs() < 1.0);
    assert!(phase.windows(2).all(|w| (w[1] - w[0]).abs() < 20.0));
    assert!(
        *phase.last().unwrap() < -180.0,
        "the head lags by more than half a cycle at 100 Hz"
    );
}

/// The frequency-response study names its DOFs by id beside their index, and each series'
/// refined peak is at least its largest sample and within the grid's neighbourhood of it.
#[test]
fn the_study_names_its_dofs_and_refines_each_peak() {
    use cushionopt::design::catalog::Catalog;
    use cushionopt::response::Quantity;
    use cushionopt::study::frf::{frequency_response, FrfRequest};
    use cushionopt::study::Scenario;
    let scenario = Scenario::new(
        Model::built_in("weerapong2021").unwrap(),
        Catalog::built_in(),
        Some("jay-j2"),
        &["head.mass=6kg".to_string()],
    )
    .unwrap();
    let model = &scenario.model;
    let (head, pelvis) = (
        model.mass_index("head").unwrap(),
        model.mass_index("pelvis").unwrap(),
    );
    let frequency_hz = frf::frequency_grid(0.5, 20.0, 400, Spacing::Log).unwrap();
    let mut request = FrfRequest {
        drive: Excitation::Ground,
        outputs: vec![head, pelvis],
        relative_to: None,
        quantity: Quantity::Displacement,
        frequency_hz: frequency_hz.clone(),
        amplitude_m: 0.005,
        method: Method::Modal,
        speed_m_s: None,
    };
    let study = frequency_response(&scenario, &request).unwrap();
    let ids: Vec<(&str, Option<&str>)> = study
        .series
        .iter()
        .map(|s| (s.output_id.as_str(), s.relative_to_id.as_deref()))
        .collect();
    assert_eq!(ids, [("head", None), ("pelvis", None)]);
    // The study is of the scenario's model (its cushion and the heavier head): the same curve as
    // the system assembled from it directly.
    let direct = frf::frequency_response(
        &System::assemble(model),
        Excitation::Ground,
        &[head],
        &frequency_hz,
        Method::Direct,
    )
    .unwrap();
    for (m, h) in study.series[0].magnitude.iter().zip(&direct[0]) {
        assert!((m / h.norm() - 1.0).abs() < 1e-9, "{m} vs {}", h.norm());
    }
    for s in &study.series {
        let largest = s.magnitude.iter().fold(0.0f64, |a, &b| a.max(b));
        let i = s.magnitude.iter().position(|&m| m == largest).unwrap();
        assert_eq!(s.peak.grid, (frequency_hz[i], largest));
        assert!(s.peak.magnitude >= largest, "{:?}", s.peak);
        let (lo, hi) = (frequency_hz[i.saturating_sub(1)], frequency_hz[i + 1]);
        assert!(
            s.peak.frequency_hz >= lo && s.peak.frequency_hz <= hi,
            "{:?}",
            s.peak
        );
    }
    request.relative_to = Some(pelvis);
    request.outputs = vec![head];
    let ratio = frequency_response(&scenario, &request).unwrap();
    assert_eq!(ratio.series[0].relative_to_id.as_deref(), Some("pelvis"));
    // A speed is checked by the study (the one check of a speed).
    request.speed_m_s = Some(1500.0);
    assert!(matches!(
        frequency_response(&scenario, &request),
        Err(cushionopt::error::Error::Input(_))
    ));
}
