//! Route objectives against independent references (the lock-step kernel against the reference
//! run is a unit test of `objective::route`): a long ISO 8608 route against the spectral
//! seat-weighted / head-weighted; a sine-like route against the closed form of the
//! frequency response; `rank --route` against `simulate` + exposure for every cushion; bad route
//! files on the command line.

use crate::common;

use common::{json, run, scratch};
use cushionopt::design::catalog::Catalog;
use cushionopt::load::road::{RoadClass, Surface};
use cushionopt::load::route::Route;
use cushionopt::load::weighting::Weighting;
use cushionopt::model::system::System;
use cushionopt::model::Model;
use cushionopt::objective::route::RouteSweep;
use cushionopt::objective::{objectives_by_name, Evaluator, Setting};
use cushionopt::response::direct::direct_response;
use cushionopt::response::frf::Excitation;
use cushionopt::study::ObjectiveQuestion;
use std::f64::consts::PI;

fn seed() -> Model {
    Model::built_in("weerapong2021").unwrap()
}

fn route(text: &str) -> Route {
    Route::from_toml_str(text, "test route", |_| unreachable!("no file segments")).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// A long ISO 8608 road at one speed: the route's time-domain a_w against the spectral
/// seat-weighted and head-weighted of the same class at the same speed.
///
/// The error to expect. The realisation is a sum of cosines at the harmonics i/ℓ with random
/// phases and the class's amplitudes √(2 Gd Δn) (not random amplitudes), so over one period
/// ℓ/v the steady response's mean square is exactly Σ |W H(f_i)|² A_i²/2, the Riemann sum of the
/// spectral integral at Δf = v/ℓ (here 0.0025 Hz, far finer than the 1 Hz resonances): there is
/// no random-amplitude scatter, which for a Gaussian record of bandwidth B ≈ 5 Hz over T = 400 s
/// would be 1/√(BT) ≈ 2 % in mean square. What remains is deterministic: (i) the start from rest
/// (the seed model settles in about 1 s: at most ~1 s/T = 0.25 % in mean square); (ii) the
/// digital Wk at 2 kHz against the analog |Wk| (< 0.01 dB below 20 Hz, where the seat's energy
/// is, 0.03 dB at 80 Hz); (iii) the piecewise-linear input between samples (sinc², 0.5 % in power at
/// 80 Hz, ≪ 0.1 % weighted). Together a few 1e-3 at most in a_w (measured: 0.75–1.0e-3 at the seat,
/// 4–5e-4 at the head); the test allows 3e-3.
#[test]
fn a_long_iso_route_agrees_with_the_spectral_objectives() {
    let length = 400.0;
    let r = route(&format!(
        "[route]\ntrips_per_day = 2\nseed = 3\n[[segment]]\nprofile = \"iso8608:C:{length}m\"\nspeed = \"1m/s\"\n"
    ));
    let model = seed();
    let names: Vec<String> = [
        "seat-aw-route",
        "head-aw-route",
        "seat-weighted",
        "head-weighted",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let setting = Setting::new(0.5, 80.0, Surface::Iso8608(RoadClass::C), 1.0).unwrap();
    let e = Evaluator::with_route(
        &model,
        setting,
        objectives_by_name(&names, &model).unwrap(),
        Some(&r),
    )
    .unwrap();
    for c in Catalog::built_in().cushions.iter().take(4) {
        let v = e
            .evaluate(c.stiffness_n_per_m, c.damping_n_s_per_m)
            .unwrap();
        let (seat_t, head_t, seat_f, head_f) = (v[0], v[1], v[2], v[3]);
        eprintln!(
            "{}: seat {seat_t:.6} vs {seat_f:.6} ({:.1e}), head {head_t:.6} vs {head_f:.6} ({:.1e})",
            c.id,
            rel(seat_t, seat_f),
            rel(head_t, head_f)
        );
        assert!(
            rel(seat_t, seat_f) < 3e-3,
            "{}: seat {seat_t} vs {seat_f}",
            c.id
        );
        assert!(
            rel(head_t, head_f) < 3e-3,
            "{}: head {head_t} vs {head_f}",
            c.id
        );
    }
}

/// A sine-like route: a profile file of one sinusoid, z = A sin(2πx/λ), crossed at v, drives the
/// seat at f = v/λ. In the steady state the seat's Wk-weighted acceleration has the amplitude
/// |Wk(f)| (2πf)² |H_seat(f)| A (H from the direct solve), so a_w = that/√2 and
/// VDV = that·(3T/8)^¼. The start from rest (the seed model settles in about 1 s of the 80 s)
/// is the difference: measured 2.8e-4 in a_w and 1.0e-3 in VDV (the fourth power weighs the
/// transient's first swings more); the test allows 1e-3 and 3e-3.
#[test]
fn a_sine_route_matches_the_closed_form() {
    let (amplitude, wavelength, speed, periods) = (0.004, 0.25, 1.0, 320usize);
    let length = wavelength * periods as f64;
    let points = periods * 100;
    let mut csv = String::from("x_m,z_m\n");
    for j in 0..=points {
        let x = length * j as f64 / points as f64;
        csv.push_str(&format!(
            "{x},{}\n",
            amplitude * (2.0 * PI * x / wavelength).sin()
        ));
    }
    let r = Route::from_toml_str(
        "[route]\ntrips_per_day = 5\n[[segment]]\nprofile = \"file:sine.csv\"\nspeed = \"1m/s\"\n",
        "sine route",
        |_| Ok(csv.clone()),
    )
    .unwrap();
    let model = seed();
    let seat = model.seat_dof().unwrap();
    let sweep = RouteSweep::new(&model, &r, (0.5, 80.0), &[seat]).unwrap();
    let f = speed / wavelength;
    let cushion = Catalog::built_in().cushions[0].clone();
    let values = sweep
        .evaluate(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m)
        .unwrap();
    let m = &values.metrics[0];
    let system =
        System::assemble(&model).with_cushion(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m);
    let h = direct_response(&system, Excitation::Ground, f).unwrap()[seat].norm();
    let peak = Weighting::Wk.magnitude(f) * (2.0 * PI * f).powi(2) * h * amplitude;
    let t = m.duration_s;
    eprintln!(
        "a_w {} vs {} ({:.1e}); VDV {} vs {} ({:.1e})",
        m.a_w_m_s2,
        peak / 2f64.sqrt(),
        rel(m.a_w_m_s2, peak / 2f64.sqrt()),
        m.vdv_m_s175,
        peak * (3.0 * t / 8.0).powf(0.25),
        rel(m.vdv_m_s175, peak * (3.0 * t / 8.0).powf(0.25))
    );
    assert!(rel(m.a_w_m_s2, peak / 2f64.sqrt()) < 1e-3);
    assert!(rel(m.vdv_m_s175, peak * (3.0 * t / 8.0).powf(0.25)) < 3e-3);
    // Daily values: A(8) = a_w (5 T / 8 h)^½, daily VDV = VDV · 5^¼.
    assert!(
        rel(
            values.a8_m_s2(seat),
            m.a_w_m_s2 * (5.0 * t / 28800.0).sqrt()
        ) < 1e-14
    );
    assert!(
        rel(
            values.daily_vdv_m_s175(seat),
            m.vdv_m_s175 * 5f64.powf(0.25)
        ) < 1e-14
    );
}

#[test]
fn a_route_objective_without_a_route_is_refused() {
    let model = seed();
    let q = ObjectiveQuestion {
        names: vec!["head-vdv".into()],
        band_hz: (0.5, 80.0),
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: 1.0,
        route: None,
    };
    let e = q.evaluator(&model).err().expect("refused").to_string();
    assert!(e.contains("route file") && e.contains("head-vdv"), "{e}");
}

const CLI_ROUTE: &str = "[route]\nname = \"to the shop\"\ntrips_per_day = 4\nseed = 5\n\n\
    [[segment]]\nprofile = \"iso8608:C:20m\"\nspeed = \"1m/s\"\n\n\
    [[segment]]\nprofile = \"bump:13mm:60mm\"\nspeed = \"1m/s\"\n\n\
    [[segment]]\nprofile = \"step:-30mm\"\nspeed = \"1m/s\"\n\n\
    [[segment]]\nprofile = \"iso8608:B:10m\"\nspeed = \"1m/s\"\n";

/// Two methods that must agree: `rank --route` (the fused sweep over the catalogue) and, for each
/// cushion, `simulate` over the same profile, speed and seed, whose JSON carries the ISO 2631-1
/// exposure of the seat and head accelerations (the integrator's run, the cascaded filter). The
/// only difference is that `exposure` removes each record's mean before weighting, which the route
/// objectives do not (a simulation has no offset); with the order of operations, the two agree to
/// about 1e-12 here (measured); the test allows 1e-9.
#[test]
fn rank_route_agrees_with_simulate_and_exposure_for_every_cushion() {
    let dir = scratch("route-rank");
    let path = dir.join("route.toml");
    std::fs::write(&path, CLI_ROUTE).unwrap();
    let p = path.to_str().unwrap();
    let objectives = ["seat-vdv", "head-aw-route", "seat-mtvv", "head-vdv"];
    let mut args = vec!["rank", "--route", p, "--format", "json"];
    for o in &objectives {
        args.extend(["--objective", o]);
    }
    let ranked = json(&args);
    assert_eq!(ranked["setting"]["route"]["trips_per_day"], 4.0);
    let rows = ranked["ranking"].as_array().unwrap();
    assert_eq!(rows.len(), 7);
    let mut by_simulation: Vec<(f64, String)> = Vec::new();
    for row in rows {
        let id = row["id"].as_str().unwrap();
        let sim = json(&[
            "simulate",
            "--profile",
            "iso8608:C:20m",
            "--profile",
            "bump:13mm:60mm",
            "--profile",
            "step:-30mm",
            "--profile",
            "iso8608:B:10m",
            "--speed",
            "1m/s",
            "--seed",
            "5",
            "--output",
            "seat,head",
            "--cushion",
            id,
            "--format",
            "json",
        ]);
        let exposure = |dof: &str| -> serde_json::Value {
            sim["responses"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["output"] == dof)
                .unwrap()["exposure"]
                .clone()
        };
        let (seat, head) = (exposure("seat"), exposure("head"));
        let o = &row["objectives"];
        for (name, value) in [
            ("seat-vdv", seat["vdv_m_s175"].as_f64().unwrap()),
            ("head-aw-route", head["a_w_m_s2"].as_f64().unwrap()),
            ("seat-mtvv", seat["mtvv_m_s2"].as_f64().unwrap()),
            ("head-vdv", head["vdv_m_s175"].as_f64().unwrap()),
        ] {
            let ours = o[name].as_f64().unwrap();
            assert!(
                rel(ours, value) < 1e-9,
                "{id} {name}: rank {ours} vs simulate {value}"
            );
        }
        by_simulation.push((seat["vdv_m_s175"].as_f64().unwrap(), id.to_string()));
    }
    // The order on the first objective alone, from the simulations, is the order of rank's
    // single-objective ranking.
    by_simulation.sort_by(|a, b| a.0.total_cmp(&b.0));
    let single = json(&[
        "rank",
        "--route",
        p,
        "--objective",
        "seat-vdv",
        "--format",
        "json",
    ]);
    let ids: Vec<&str> = single["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    let expected: Vec<&str> = by_simulation.iter().map(|(_, id)| id.as_str()).collect();
    assert_eq!(ids, expected);
}

#[test]
fn route_objectives_work_in_optimize_whatif_and_report() {
    let dir = scratch("route-others");
    let path = dir.join("route.toml");
    std::fs::write(
        &path,
        "[route]\ntrips_per_day = 6\n[[segment]]\nprofile = \"iso8608:C:3m\"\nspeed = \"1m/s\"\n\
         [[segment]]\nprofile = \"bump:13mm:60mm\"\nspeed = \"0.8m/s\"\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let opt = json(&[
        "optimize",
        "--route",
        p,
        "--objective",
        "seat-vdv-daily",
        "--stiffness",
        "20kN/m..200kN/m",
        "--damping",
        "200Ns/m..2000Ns/m",
        "--format",
        "json",
    ]);
    let best = opt["optimum"]["objectives"]["seat-vdv-daily"]
        .as_f64()
        .unwrap();
    assert!(best.is_finite() && best > 0.0);
    let (code, out, err) = run(&[
        "whatif",
        "--route",
        p,
        "--objective",
        "head-a8",
        "--set",
        "head.mass=6kg",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("head-a8"), "{out}");
    let report = dir.join("r.html");
    let (code, _, err) = run(&[
        "report",
        "--route",
        p,
        "--objective",
        "seat-vdv",
        "--objective",
        "static-sag",
        "--out",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&report)
        .unwrap()
        .contains("seat-vdv"));
}

#[test]
fn bad_route_files_exit_2_with_the_culprit() {
    let dir = scratch("route-bad");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let unknown = write(
        "unknown.toml",
        "[route]\ntrips_per_day = 2\n[[segment]]\nprofile = \"flat:5m\"\nspeed = \"1m/s\"\nslope = 3\n",
    );
    let bare = write(
        "bare.toml",
        "[route]\ntrips_per_day = 2\n[[segment]]\nprofile = \"flat:5m\"\nspeed = 1.2\n",
    );
    let missing = dir.join("nowhere.toml").to_str().unwrap().to_string();
    let missing_profile = write(
        "profile.toml",
        "[route]\ntrips_per_day = 2\n[[segment]]\nprofile = \"file:gone.csv\"\nspeed = \"1m/s\"\n",
    );
    for (path, needles) in [
        (&unknown, vec!["unknown.toml:6", "slope"]),
        (&bare, vec!["bare.toml:5", "segment[0].speed", "1.2m/s"]),
        (&missing, vec!["--route", "nowhere.toml"]),
        (&missing_profile, vec!["profile.toml:4", "gone.csv"]),
    ] {
        let (code, out, err) = run(&["rank", "--route", path, "--objective", "seat-vdv"]);
        assert_eq!(code, 2, "{path}: {err}");
        assert!(out.is_empty());
        for n in needles {
            assert!(err.contains(n), "{path}: wanted `{n}` in\n{err}");
        }
    }
    let (code, out, err) = run(&["rank", "--objective", "seat-mtvv"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains("--route") && err.contains("seat-mtvv"),
        "{err}"
    );
}
