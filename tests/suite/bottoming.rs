//! The margin against bottoming out (`bottoming-margin`: thickness minus the peak compression
//! over a route) held by a closed form (on level ground the peak is the static sag, m g / k),
//! by `simulate`'s own peak compression of the same cushion on the same ground, in a ranking
//! (the cushion that bottoms out on the example route's curb drop is excluded, with its margin
//! in mm), in the optimiser (the optimum meets the limit, simulated) and in its refusals.

use crate::common;

use common::simulate_with;

use cushionopt::design::catalog::{Catalog, Cushion};
use cushionopt::design::constraint::ConstraintSpec;
use cushionopt::load::profile::Segment;
use cushionopt::load::road::{RoadClass, Surface};
use cushionopt::load::route::Route;
use cushionopt::model::Model;
use cushionopt::response::Quantity;
use cushionopt::study::optimize::{optimize, SearchSpec};
use cushionopt::study::rank::rank_constrained;
use cushionopt::study::simulate::SimulateOptions;
use cushionopt::study::ObjectiveQuestion;
use cushionopt::STANDARD_GRAVITY_M_S2 as G;

fn route(text: &str) -> Route {
    Route::from_toml_str(text, "test route", |_| unreachable!("no file segments")).unwrap()
}

/// The curb drop of `simulate`'s contact tests as a route at 1 m/s.
fn curb_route() -> Route {
    route(
        "[route]\ntrips_per_day = 2\n\
         [[segment]]\nprofile = \"flat:0.5m\"\nspeed = \"1m/s\"\n\
         [[segment]]\nprofile = \"step:-50mm\"\nspeed = \"1m/s\"\n\
         [[segment]]\nprofile = \"flat:1.5m\"\nspeed = \"1m/s\"\n",
    )
}

/// The same curb drop as [`curb_route`], for `simulate`, with the contacts reported.
fn curb_simulation() -> ([Segment; 3], SimulateOptions) {
    let profile = [
        Segment::Flat { length_m: 0.5 },
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.5 },
    ];
    let mut options = SimulateOptions::new(vec![], Quantity::Acceleration);
    options.contacts = true;
    (profile, options)
}

fn question(names: &[&str], route: Route) -> ObjectiveQuestion {
    ObjectiveQuestion {
        names: names.iter().map(|n| n.to_string()).collect(),
        band_hz: (0.5, 80.0),
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: 1.0,
        route: Some(route),
    }
}

/// Three cushions: soft and thin (it bottoms out on a 50 mm drop), medium, firm and thick.
fn catalog() -> Catalog {
    Catalog::from_csv_str(
        "id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\n\
         thin-soft,40000,400,30\nmedium,80000,800,60\nfirm,150000,1500,90\n",
        "bottoming.csv",
    )
    .unwrap()
}

fn margins(
    model: &Model,
    catalog: &Catalog,
    q: &ObjectiveQuestion,
    limit: &str,
) -> Vec<(String, f64, bool)> {
    let c = ConstraintSpec::parse_for_catalog(limit, model, catalog).unwrap();
    let study = rank_constrained(&common::scenario(model, catalog), q, &[], &[c]).unwrap();
    let mut out: Vec<(String, f64, bool)> = study
        .ranking
        .iter()
        .map(|r| {
            // The margin is evaluated apart (a limited objective that is not ranked): read it
            // back from the violation where broken, else evaluate it the same way.
            let id = catalog.cushions[r.cushion].id.clone();
            let broken = r.feasibility.violations.first().map(|v| v.value);
            (id, broken.unwrap_or(f64::NAN), r.feasibility.feasible())
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn on_level_ground_the_margin_is_thickness_minus_the_static_sag() {
    // From rest on level ground nothing moves: the peak compression is the static sag, which for
    // the seed model is the weight above the cushion (seat and occupant, 82.83 kg) over k.
    let model = Model::built_in("weerapong2021").unwrap();
    let flat =
        route("[route]\ntrips_per_day = 1\n[[segment]]\nprofile = \"flat:1m\"\nspeed = \"1m/s\"\n");
    let q = question(&["seat-vdv", "bottoming-margin"], flat);
    // As an objective ranked it is refused (it is a limit from below); read it through the
    // evaluator of the constraint instead.
    let e = q.evaluator(&model).err().expect("refused").to_string();
    assert!(e.contains("not a quantity to make small"), "{e}");
    let cat = catalog();
    let c = ConstraintSpec::parse_for_catalog("bottoming-margin>=100mm", &model, &cat).unwrap();
    let study = rank_constrained(
        &common::scenario(&model, &cat),
        &q.with_names(&["seat-vdv".into()]),
        &[],
        &[c],
    )
    .unwrap();
    for r in &study.ranking {
        let cu = &cat.cushions[r.cushion];
        let sag = 82.83 * G / cu.stiffness_n_per_m;
        let expected = cu.thickness_m().unwrap() - sag;
        // Every cushion breaks a 100 mm margin on a 30–90 mm cushion: the violation carries it.
        let v = &r.feasibility.violations[0];
        assert!(
            (v.value - expected).abs() < 1e-10,
            "{}: {} vs {expected}",
            cu.id,
            v.value
        );
    }
}

#[test]
fn the_margin_is_the_thickness_minus_simulates_peak_compression() {
    let model = Model::built_in("weerapong2021-wheels").unwrap();
    let cat = catalog();
    let q = question(&["seat-vdv"], curb_route());
    let got = margins(&model, &cat, &q, "bottoming-margin>=200mm");
    let (profile, options) = curb_simulation();
    for cushion in &cat.cushions {
        let r = simulate_with(&model, cushion, &profile, 1.0, &options).unwrap();
        let c = r.contacts.unwrap().cushion;
        let expected = cushion.thickness_m().unwrap() - c.peak_m;
        let (_, margin, _) = got.iter().find(|g| g.0 == cushion.id).unwrap();
        eprintln!(
            "{}: peak {:.3} mm (sag {:.3} mm), margin {:.3} mm, simulate's {:.3} mm",
            cushion.id,
            c.peak_m * 1e3,
            c.static_sag_m * 1e3,
            margin * 1e3,
            expected * 1e3
        );
        // The same exact discretisation of the same ground at the same rate: agreement to
        // rounding (a nanometre allows for the order of the modal sums).
        assert!(
            (margin - expected).abs() < 1e-9,
            "{}: {margin} vs {expected}",
            cushion.id
        );
    }
}

#[test]
fn a_cushion_that_bottoms_out_on_the_curb_is_excluded_in_words() {
    // The example route (home to clinic, with its 50 mm curb drop); the thin soft cushion sags
    // about 20 mm of its 22 mm under the sitter and bottoms out at the drop.
    let dir = common::scratch("bottoming-rank");
    let cat = dir.join("cat.csv");
    std::fs::write(
        &cat,
        "id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\n\
         thin-soft,40000,400,22\nmedium,80000,800,60\nfirm,150000,1500,90\n",
    )
    .unwrap();
    let route = format!("{}/examples/routes/clinic.toml", env!("CARGO_MANIFEST_DIR"));
    let rank = [
        "rank",
        "--model",
        "weerapong2021-wheels",
        "--catalog",
        cat.to_str().unwrap(),
        "--route",
        &route,
        "--objective",
        "seat-vdv",
        "--constraint",
        "bottoming-margin>=10mm",
    ];
    let out = common::run_ok(&rank);
    eprintln!("{out}");
    let line = out
        .lines()
        .find(|l| l.contains("thin-soft"))
        .expect("the thin cushion is listed");
    assert!(
        line.contains("bottoming-margin") && line.contains("mm"),
        "{line}"
    );
    // It is excluded, after the feasible ones, with its negative margin.
    let first_feasible = out.lines().position(|l| l.contains("medium")).unwrap();
    let thin = out.lines().position(|l| l.contains("thin-soft")).unwrap();
    assert!(thin > first_feasible, "{out}");
    assert!(line.contains("bottoms out: bottoming-margin -"), "{line}");
    // A cushion without a thickness is refused by name, with the fix.
    std::fs::write(
        &cat,
        "id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\n\
         thin-soft,40000,400,22\nmystery,80000,800,\n",
    )
    .unwrap();
    let (code, _, err) = common::run(&rank);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("cushion `mystery`") && err.contains("thickness_mm"),
        "{err}"
    );
}

#[test]
fn the_optimum_keeps_its_margin_and_the_limits_are_refused_otherwise() {
    let model = Model::built_in("weerapong2021").unwrap();
    let q = question(&["seat-vdv"], curb_route());
    let limit = ConstraintSpec::parse("bottoming-margin>=10mm", &model).unwrap();
    let mut search = SearchSpec {
        bounds: cushionopt::design::optimize::Bounds::DEFAULT,
        constraints: vec![limit],
        grid: 9,
        thickness_m: None,
    };
    let scenario = common::scenario(&model, &catalog());
    // A designed cushion has no thickness until given.
    let e = optimize(&scenario, &q, &search).err().unwrap().to_string();
    assert!(e.contains("thickness"), "{e}");
    search.thickness_m = Some(0.04);
    let study = optimize(&scenario, &q, &search).unwrap();
    let d = &study.outcome.optimum;
    let j = study.evaluator.index_of("bottoming-margin").unwrap();
    // The optimum's values are simulated: check them against simulate's compression.
    let cushion = Cushion {
        id: "optimum".into(),
        name: "optimum".into(),
        category: None,
        stiffness_n_per_m: d.stiffness_n_per_m,
        damping_n_s_per_m: d.damping_n_s_per_m,
        extra: vec![],
    };
    let (profile, options) = curb_simulation();
    let c = simulate_with(&model, &cushion, &profile, 1.0, &options)
        .unwrap()
        .contacts
        .unwrap()
        .cushion;
    eprintln!(
        "optimum k {:.0} N/m c {:.0} N*s/m: margin {:.3} mm (simulate: {:.3} mm)",
        d.stiffness_n_per_m,
        d.damping_n_s_per_m,
        d.values[j] * 1e3,
        (0.04 - c.peak_m) * 1e3
    );
    assert!((d.values[j] - (0.04 - c.peak_m)).abs() < 1e-9);
    assert!(d.values[j] >= 0.01 * (1.0 - 1e-9), "{}", d.values[j]);
    // The limit binds: the softest cushion of the box sags 41 mm, past the 40 mm cushion.
    assert!(d.values[j] < 0.012, "{}", d.values[j]);
    // Brute force beside it: no cushion of a 15 × 15 log grid of the box that meets the limit
    // (each simulated, in a ranking) is better.
    let o = study.evaluator.index_of("seat-vdv").unwrap();
    let b = search.bounds;
    let at = |(lo, hi): (f64, f64), t: f64| lo * (hi / lo).powf(t);
    let mut rows = String::from("id,stiffness_n_per_m,damping_n_s_per_m,thickness_mm\n");
    for i in 0..15 {
        for l in 0..15 {
            let (k, c) = (
                at(b.stiffness_n_per_m, i as f64 / 14.0),
                at(b.damping_n_s_per_m, l as f64 / 14.0),
            );
            rows += &format!("g{i}-{l},{k},{c},40\n");
        }
    }
    let grid = Catalog::from_csv_str(&rows, "grid.csv").unwrap();
    let limit = ConstraintSpec::parse_for_catalog("bottoming-margin>=10mm", &model, &grid).unwrap();
    let brute = rank_constrained(&common::scenario(&model, &grid), &q, &[], &[limit]).unwrap();
    let best = brute
        .ranking
        .iter()
        .filter(|r| r.feasibility.feasible())
        .map(|r| r.objectives[0])
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "seat-vdv {:.6} (grid's best feasible {best:.6}); {} simulations",
        d.values[o], study.outcome.evaluations
    );
    assert!(
        d.values[o] <= best * (1.0 + 1e-6),
        "{} > {best}",
        d.values[o]
    );
    // Only from below, and not below zero.
    for (bad, needle) in [
        ("bottoming-margin<=10mm", "limited from below"),
        ("bottoming-margin>=-5mm", "zero or more"),
    ] {
        let e = ConstraintSpec::parse(bad, &model)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}
