//! Where the linear model stops being true: the cushion's compression against its thickness
//! (bottoming out) and each tyre's contact force (a wheel leaving the ground), held by the
//! statics in closed form and by Newton's second law over the whole chair.

use crate::common;

use common::simulate_with;

use cushionopt::design::catalog::{Catalog, Cushion};
use cushionopt::load::profile::Segment;
use cushionopt::model::Model;
use cushionopt::response::Quantity;
use cushionopt::study::simulate::SimulateOptions;
use cushionopt::STANDARD_GRAVITY_M_S2 as G;

fn cushion_of(model: &Model, thickness_mm: Option<f64>) -> Cushion {
    Cushion {
        id: "model".into(),
        name: "the model's".into(),
        category: None,
        stiffness_n_per_m: model.cushion().stiffness_n_per_m,
        damping_n_s_per_m: model.cushion().damping_n_s_per_m,
        extra: thickness_mm
            .map(|t| vec![("thickness_mm".to_string(), t.to_string())])
            .unwrap_or_default(),
    }
}

fn curb_drop() -> Vec<Segment> {
    vec![
        Segment::Flat { length_m: 0.5 },
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.5 },
    ]
}

#[test]
fn static_shares_and_sag_are_the_weights() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let mut options = SimulateOptions::new(vec![], Quantity::Acceleration);
    options.contacts = true;
    let flat = [Segment::Flat { length_m: 1.0 }];
    let r = simulate_with(&model, &cushion_of(&model, None), &flat, 1.0, &options).unwrap();
    let c = r.contacts.unwrap();
    let total: f64 = model.masses().iter().map(|m| m.mass_kg).sum::<f64>() * G;
    let shares: f64 = c.tyres.iter().map(|t| t.static_force_n).sum();
    assert!((shares / total - 1.0).abs() < 1e-12, "{shares} vs {total}");
    // The cushion carries everything above it: the seat and the occupant (82.83 kg).
    let sag = 82.83 * G / model.cushion().stiffness_n_per_m;
    assert!((c.cushion.static_sag_m / sag - 1.0).abs() < 1e-9);
    // On level ground from rest nothing moves: the compression is the sag throughout.
    assert!(c
        .cushion
        .series_m
        .iter()
        .all(|x| (x - sag).abs() < 1e-12 * sag));
    assert!(c.tyres.iter().all(|t| t.lift_offs.is_empty()));
}

#[test]
fn contact_forces_balance_the_chair_and_occupant_momentum() {
    // Σ_g (F_g − F_g,static) = Σ_i m_i ÿ_i at every sample: the ground forces are all that
    // accelerates the whole system (the integrator's acceleration outputs, an independent path).
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let all: Vec<usize> = (0..model.masses().len()).collect();
    let mut options = SimulateOptions::new(all, Quantity::Acceleration);
    options.contacts = true;
    let r = simulate_with(
        &model,
        &cushion_of(&model, None),
        &curb_drop(),
        1.0,
        &options,
    )
    .unwrap();
    let c = r.contacts.as_ref().unwrap();
    let scale = c.tyres.iter().map(|t| t.static_force_n).sum::<f64>();
    let mut worst = 0.0f64;
    for k in 0..r.time_s.len() {
        let ground: f64 = c
            .tyres
            .iter()
            .map(|t| t.force_n[k] - t.static_force_n)
            .sum();
        let inertia: f64 = r
            .responses
            .iter()
            .map(|s| model.masses()[s.dof].mass_kg * s.values[k])
            .sum();
        worst = worst.max((ground - inertia).abs());
    }
    assert!(worst < 1e-8 * scale, "imbalance {worst} N of {scale} N");
    // The casters leave the ground at the curb (v²/R of an 8-in caster at 1 m/s is about g):
    // the linear tyre pulls them down, and it is said with the time and duration.
    let front = c.tyres.iter().find(|t| t.link == "front-tires").unwrap();
    assert!(!front.lift_offs.is_empty(), "min {} N", front.min_force_n);
    let (start, duration) = front.lift_offs[0];
    assert!(
        start > 0.4 && start < 0.6 && duration > 0.0,
        "{start} {duration}"
    );
    let k = (start * r.sample_rate_hz).ceil() as usize;
    assert!(front.force_n[k] < 0.0 && front.force_n[k - 1] >= 0.0);
}

#[test]
fn bottoming_out_is_seen_against_the_thickness() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let mut options = SimulateOptions::new(vec![], Quantity::Acceleration);
    options.contacts = true;
    let r = simulate_with(
        &model,
        &cushion_of(&model, None),
        &curb_drop(),
        1.0,
        &options,
    )
    .unwrap();
    let free = r.contacts.unwrap().cushion;
    assert!(free.peak_m > free.static_sag_m && free.bottomed.is_empty());
    // A thickness just under the peak: bottomed around the peak; just over: not.
    let t_mm = (free.peak_m - 0.5e-3) * 1e3;
    let r = simulate_with(
        &model,
        &cushion_of(&model, Some(t_mm)),
        &curb_drop(),
        1.0,
        &options,
    )
    .unwrap();
    let c = r.contacts.unwrap().cushion;
    assert_eq!(c.thickness_m, Some(t_mm * 1e-3));
    assert!(c
        .bottomed
        .iter()
        .any(|&(start, duration)| start <= c.peak_time_s && c.peak_time_s <= start + duration));
    let r = simulate_with(
        &model,
        &cushion_of(&model, Some((free.peak_m + 0.5e-3) * 1e3)),
        &curb_drop(),
        1.0,
        &options,
    )
    .unwrap();
    assert!(r.contacts.unwrap().cushion.bottomed.is_empty());
}

#[test]
fn cli_warns_of_bottoming_and_lift_off() {
    let dir = common::scratch("contacts");
    let cat = dir.join("thin.csv");
    std::fs::write(
        &cat,
        "id,name,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\nthin,Thin foam,95040,840,9\nthick,Thick foam,95040,840,100\n",
    )
    .unwrap();
    let cat = cat.to_str().unwrap();
    let args = |id: &'static str, format: &'static str| {
        vec![
            "simulate",
            "--model",
            "weerapong2021-wheels",
            "--catalog",
            cat,
            "--cushion",
            id,
            "--profile",
            "flat:0.5m",
            "--profile",
            "step:-50mm",
            "--profile",
            "flat:1.5m",
            "--speed",
            "1m/s",
            "--format",
            format,
        ]
    };
    let (code, out, err) = common::run(&args("thin", "table"));
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("bottoms out") && err.contains("thickness is 9 mm"),
        "{err}"
    );
    assert!(
        err.contains("front-tires contact force turns negative"),
        "{err}"
    );
    assert!(
        out.contains("# cushion compression: peak") && out.contains("BOTTOMS OUT"),
        "{out}"
    );
    let (code, _, err) = common::run(&args("thick", "table"));
    assert_eq!(code, 0);
    assert!(!err.contains("bottoms out"), "{err}");
    let doc = common::json(&args("thin", "json"));
    let cu = &doc["contacts"]["cushion"];
    assert_eq!(cu["bottoms_out"], true);
    assert!((cu["thickness_m"].as_f64().unwrap() - 0.009).abs() < 1e-15);
    assert!(cu["margin_m"].as_f64().unwrap() < 0.0);
    assert!(cu.get("compression_m").is_none(), "series only on request");
    assert_eq!(doc["contacts"]["tyres"][0]["link"], "front-tires");
    // The series as CSV columns on request.
    let mut csv_args = args("thin", "csv");
    csv_args.extend(["--output", "head,contacts"]);
    let csv = common::run_ok(&csv_args);
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("cushion_compression_m") && header.contains("front-tires_contact_force_n"),
        "{header}"
    );
}

#[test]
fn a_bad_thickness_is_refused_with_its_field() {
    let e = Catalog::from_csv_str(
        "id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\na,90000,800,-3\n",
        "c.csv",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("c.csv:2") && e.contains("thickness_mm"), "{e}");
    let ok = Catalog::from_csv_str(
        "id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\na,90000,800,\nb,90000,800,75\n",
        "c.csv",
    )
    .unwrap();
    assert_eq!(ok.cushions[0].thickness_m(), None);
    assert_eq!(ok.cushions[1].thickness_m(), Some(0.075));
    let toml = Catalog::from_toml_str(
        "[[cushion]]\nid = \"a\"\nstiffness_n_per_m = 90000\ndamping_n_s_per_m = 800\nthickness_mm = 76.2\n",
        "c.toml",
    )
    .unwrap();
    assert!((toml.cushions[0].thickness_m().unwrap() - 0.0762).abs() < 1e-15);
}
