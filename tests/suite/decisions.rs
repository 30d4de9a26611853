//! Decisions under limits: constraints in rankings, feasibility in placements, bound
//! flags, units that must be given, plausibility warnings.

use crate::common;

use cushionopt::design::catalog::Catalog;
use cushionopt::design::constraint::ConstraintSpec;
use cushionopt::load::road::{RoadClass, Surface};
use cushionopt::model::Model;
use cushionopt::objective::Setting;
use cushionopt::study::rank::{rank_constrained, rank_weighted};
use cushionopt::study::ObjectiveQuestion;

fn question(names: &[&str]) -> ObjectiveQuestion {
    ObjectiveQuestion {
        names: names.iter().map(|s| s.to_string()).collect(),
        band_hz: Setting::DEFAULT_BAND_HZ,
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: 1.0,
        route: None,
    }
}

fn seed() -> Model {
    Model::built_in("weerapong2021").unwrap()
}

/// The seed catalogue as CSV with a price column (euros, made up for the test).
fn priced_catalog() -> Catalog {
    let prices = [420.0, 180.0, 390.0, 250.0, 310.0, 95.0, 60.0];
    let mut text = String::from("id,name,stiffness_n_per_m,damping_n_s_per_m,price_eur\n");
    for (c, p) in Catalog::built_in().cushions.iter().zip(prices) {
        text.push_str(&format!(
            "{},{},{},{},{p}\n",
            c.id, c.name, c.stiffness_n_per_m, c.damping_n_s_per_m
        ));
    }
    Catalog::from_csv_str(&text, "priced.csv").unwrap()
}

#[test]
fn a_limit_removes_the_first_objectives_winner_and_says_by_how_much() {
    let (m, cat) = (seed(), Catalog::built_in());
    // Unconstrained: by head-weighted, with static-sag alongside to know every sag.
    let free = rank_weighted(
        &common::scenario(&m, &cat),
        &question(&["head-weighted", "static-sag"]),
        &[],
    )
    .unwrap();
    let by_comfort = rank_weighted(
        &common::scenario(&m, &cat),
        &question(&["head-weighted"]),
        &[],
    )
    .unwrap();
    let winner = by_comfort.ranking[0].cushion;
    let sag_of = |i: usize| {
        free.ranking
            .iter()
            .find(|r| r.cushion == i)
            .unwrap()
            .objectives[1]
    };
    let limit = 0.99 * sag_of(winner);
    let c = ConstraintSpec::on_objective("static-sag", limit, "mm", 1e-3);
    let ranked = rank_constrained(
        &common::scenario(&m, &cat),
        &question(&["head-weighted"]),
        &[],
        std::slice::from_ref(&c),
    )
    .unwrap();
    assert_eq!(ranked.constraints, vec![c]);
    // Feasible exactly when the sag is within the limit; feasible cushions first, in the
    // unconstrained order of head-weighted among themselves.
    let feasible: Vec<usize> = ranked.feasible().map(|r| r.cushion).collect();
    let expected: Vec<usize> = by_comfort
        .ranking
        .iter()
        .map(|r| r.cushion)
        .filter(|&i| sag_of(i) <= limit)
        .collect();
    assert_eq!(feasible, expected);
    assert!(!feasible.contains(&winner));
    let n = feasible.len();
    assert!(ranked.ranking[..n].iter().all(|r| r.feasibility.feasible()));
    assert!(ranked.ranking[n..]
        .iter()
        .all(|r| !r.feasibility.feasible()));
    let w = ranked.ranking.iter().find(|r| r.cushion == winner).unwrap();
    let v = &w.feasibility.violations[0];
    assert_eq!((v.name.as_str(), v.limit), ("static-sag", limit));
    assert!((v.value - sag_of(winner)).abs() <= 1e-12 * sag_of(winner));
    // Best on head-weighted is now a feasible cushion.
    assert_eq!(ranked.best_on, vec![feasible[0]]);
    // Infeasible ones: fewest broken limits, then the smallest relative excess first.
    let excess: Vec<f64> = ranked
        .excluded()
        .map(|r| r.feasibility.worst_relative_excess())
        .collect();
    assert!(excess.windows(2).all(|p| p[0] <= p[1]), "{excess:?}");
}

#[test]
fn the_compromise_is_computed_over_the_feasible_cushions_only() {
    let (m, cat) = (seed(), Catalog::built_in());
    let names = ["head-weighted", "head-peak"];
    let c = ConstraintSpec::on_objective("static-sag", 0.01, "mm", 1e-3);
    let ranked = rank_constrained(
        &common::scenario(&m, &cat),
        &question(&names),
        &[1.0, 2.0],
        &[c],
    )
    .unwrap();
    let sags = rank_weighted(&common::scenario(&m, &cat), &question(&["static-sag"]), &[]).unwrap();
    let sag = |i: usize| {
        sags.ranking
            .iter()
            .find(|r| r.cushion == i)
            .unwrap()
            .objectives[0]
    };
    let feasible: Vec<_> = ranked.feasible().collect();
    assert!(feasible.len() >= 2 && feasible.len() < cat.cushions.len());
    for r in &ranked.ranking {
        assert_eq!(
            r.feasibility.feasible(),
            sag(r.cushion) <= 0.01,
            "{}",
            r.cushion
        );
    }
    // Brute force of the definition over the feasible set, weights 1 and 2.
    let w = [1.0, 2.0];
    let score = |v: &[f64]| {
        (0..2)
            .map(|j| {
                let lo = feasible
                    .iter()
                    .map(|r| r.objectives[j])
                    .fold(f64::INFINITY, f64::min);
                let hi = feasible
                    .iter()
                    .map(|r| r.objectives[j])
                    .fold(f64::NEG_INFINITY, f64::max);
                w[j] * (v[j] - lo) / (hi - lo)
            })
            .fold(0.0, f64::max)
    };
    for r in &feasible {
        let s = r.compromise_score.expect("a feasible cushion has a score");
        assert!(
            (s - score(&r.objectives)).abs() < 1e-12,
            "{s} vs {}",
            score(&r.objectives)
        );
    }
    assert!(ranked.excluded().all(|r| r.compromise_score.is_none()));
    // Inside the first Pareto rank of the feasible ones, the order is by score.
    let front: Vec<f64> = feasible
        .iter()
        .filter(|r| r.pareto_rank == 1)
        .map(|r| r.compromise_score.unwrap())
        .collect();
    assert!(front.windows(2).all(|p| p[0] <= p[1]), "{front:?}");
}

#[test]
fn a_budget_on_a_csv_column_excludes_the_dear_cushions() {
    let (m, cat) = (seed(), priced_catalog());
    let c = ConstraintSpec::parse_for_catalog("price_eur<=300", &m, &cat).unwrap();
    let ranked = rank_constrained(
        &common::scenario(&m, &cat),
        &question(&["head-peak"]),
        &[],
        &[c],
    )
    .unwrap();
    for r in &ranked.ranking {
        let price: f64 = cat.cushions[r.cushion].extra[0].1.parse().unwrap();
        assert_eq!(r.feasibility.feasible(), price <= 300.0);
        if price > 300.0 {
            let v = &r.feasibility.violations[0];
            assert_eq!(
                (v.name.as_str(), v.limit, v.value),
                ("price_eur", 300.0, price)
            );
        }
    }
    assert_eq!(ranked.feasible().count(), 4);
    // The dear ones follow in order of how far over budget they are.
    let over: Vec<&str> = ranked
        .excluded()
        .map(|r| cat.cushions[r.cushion].id.as_str())
        .collect();
    assert_eq!(
        over,
        vec!["roho-low-profile", "roho-high-profile", "vector-vicair"]
    );
    // Two limits at once: a cushion that breaks both comes after those that break one.
    let both = [
        ConstraintSpec::parse_for_catalog("price_eur<=300", &m, &cat).unwrap(),
        ConstraintSpec::parse_for_catalog("static-sag<=10mm", &m, &cat).unwrap(),
    ];
    let ranked = rank_constrained(
        &common::scenario(&m, &cat),
        &question(&["head-peak"]),
        &[],
        &both,
    )
    .unwrap();
    let counts: Vec<usize> = ranked
        .ranking
        .iter()
        .map(|r| r.feasibility.violations.len())
        .collect();
    assert!(counts.windows(2).all(|p| p[0] <= p[1]), "{counts:?}");
}

#[test]
fn a_limit_on_an_unknown_name_or_a_missing_price_is_refused() {
    let m = seed();
    let cat = Catalog::from_csv_str(
        "id,stiffness_n_per_m,damping_n_s_per_m,price_eur\na,50000,500,250\nb,90000,800,\n",
        "gap.csv",
    )
    .unwrap();
    let c = ConstraintSpec::parse_for_catalog("price_eur<=300", &m, &cat).unwrap();
    let e = rank_constrained(
        &common::scenario(&m, &cat),
        &question(&["head-peak"]),
        &[],
        &[c],
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("cushion `b`") && e.contains("price_eur"), "{e}");
    let bogus = ConstraintSpec::on_objective("head-wobble", 1.0, "", 1.0);
    assert!(rank_constrained(
        &common::scenario(&m, &cat),
        &question(&["head-peak"]),
        &[],
        &[bogus]
    )
    .is_err());
}

// ---- the command line ----

use common::{json, run, run_ok, scratch};

/// Runs a command that must be refused: exit 2, nothing on stdout, every needle on stderr.
#[track_caller]
fn refused(args: &[&str], needles: &[&str]) {
    let (code, out, err) = run(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(out.is_empty(), "{args:?} printed {out}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in\n{err}");
    }
}

#[test]
fn optimize_with_a_sag_limit_names_a_feasible_nearest_cushion() {
    let v = json(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--constraint",
        "static-sag<=10mm",
        "--format",
        "json",
    ]);
    let rows = v["catalog"].as_array().unwrap();
    let breaking: Vec<&str> = rows
        .iter()
        .filter(|r| !r["feasible"].as_bool().unwrap())
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    let mut sorted = breaking.clone();
    sorted.sort();
    assert_eq!(sorted, vec!["jay-j2", "meridian-wave", "roho-low-profile"]);
    for r in rows {
        let sag = r["objectives"]["static-sag"].as_f64().unwrap();
        let feasible = r["feasible"].as_bool().unwrap();
        assert_eq!(feasible, sag <= 0.01, "{r}");
        if feasible {
            assert!(r["gap_to_optimum"].as_f64().unwrap() >= 0.0, "{r}");
            assert!(r["violations"].as_array().unwrap().is_empty());
        } else {
            assert!(r["gap_to_optimum"].is_null(), "{r}");
            let v = &r["violations"][0];
            assert_eq!(v["name"], "static-sag");
            assert_eq!(v["limit"].as_f64().unwrap(), 0.01);
            assert_eq!(v["value"].as_f64().unwrap(), sag);
        }
    }
    // The nearest is the feasible cushion of least gap.
    let nearest = v["nearest_catalog_cushion"].as_str().unwrap();
    let best = rows
        .iter()
        .filter(|r| r["feasible"].as_bool().unwrap())
        .min_by(|a, b| {
            a["gap_to_optimum"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["gap_to_optimum"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(nearest, best["id"].as_str().unwrap());
    assert!(!breaking.contains(&nearest));
    assert_eq!(v["constraints"][0]["given"], "static-sag <= 10 mm");
    // The table echoes the limit in mm and shows the broken limit instead of a gap.
    let t = run_ok(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--constraint",
        "static-sag<=10mm",
    ]);
    assert!(t.contains("static-sag <= 10 mm"), "{t}");
    assert!(
        t.contains(&format!("nearest that meets the limits: {nearest}")),
        "{t}"
    );
    let jay = t
        .lines()
        .find(|l| l.trim_start().starts_with("jay-j2"))
        .unwrap();
    assert!(
        jay.contains("static-sag 20.3 mm > 10 mm") && jay.contains(" no "),
        "{jay}"
    );
}

#[test]
fn the_seed_models_optima_are_flagged_on_their_bounds() {
    let v = json(&["optimize", "--format", "json"]);
    assert_eq!(
        v["optimum"]["on_bounds"],
        serde_json::json!(["stiffness_min", "damping_max"])
    );
    let v = json(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--format",
        "json",
    ]);
    assert_eq!(
        v["optimum"]["on_bounds"],
        serde_json::json!(["stiffness_min"])
    );
    let t = run_ok(&["optimize", "--objective", "head-weighted"]);
    assert!(
        t.contains("lower stiffness bound (20 kN/m): widen --stiffness to look past 20 kN/m"),
        "{t}"
    );
    assert!(!t.contains("widen --damping"), "{t}");
    // Widened, the optimum leaves the bound.
    let v = json(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--stiffness",
        "2kN/m..250kN/m",
        "--format",
        "json",
    ]);
    let k = v["optimum"]["stiffness_n_per_m"].as_f64().unwrap();
    if v["optimum"]["on_bounds"].as_array().unwrap().is_empty() {
        assert!(k > 2_002.0, "{k}");
    }
    // A front: the count of points on bounds is the count of flagged points.
    let v = json(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--objective",
        "static-sag",
        "--format",
        "json",
    ]);
    let front = v["pareto_front"].as_array().unwrap();
    let flagged = front
        .iter()
        .filter(|p| !p["on_bounds"].as_array().unwrap().is_empty())
        .count();
    assert!(flagged >= 2, "{flagged}");
    assert_eq!(
        v["front_refinement"]["points_on_bounds"].as_u64().unwrap() as usize,
        flagged
    );
    let t = run_ok(&[
        "optimize",
        "--objective",
        "head-weighted",
        "--objective",
        "static-sag",
    ]);
    assert!(
        t.contains(&format!(
            "# {flagged} of the {} front points sit on a search bound",
            front.len()
        )),
        "{t}"
    );
    // Each flag is true to the tolerance: within 0.1 % of the bound's value.
    for p in front {
        let k = p["stiffness_n_per_m"].as_f64().unwrap();
        let c = p["damping_n_s_per_m"].as_f64().unwrap();
        let on: Vec<&str> = p["on_bounds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        for (name, x, b) in [
            ("stiffness_min", k, 20_000.0),
            ("stiffness_max", k, 250_000.0),
            ("damping_min", c, 100.0),
            ("damping_max", c, 3_000.0),
        ] {
            assert_eq!(on.contains(&name), (x - b).abs() <= 1e-3 * b, "{name} {x}");
        }
    }
}

#[test]
fn bare_numbers_are_refused_where_a_unit_is_needed() {
    refused(
        &["optimize", "--constraint", "static-sag<=10"],
        &["--constraint", "no unit", "`10mm`"],
    );
    refused(
        &["rank", "--constraint", "static-sag<=10"],
        &["--constraint", "no unit", "`10mm`"],
    );
    refused(
        &["optimize", "--constraint", "head-weighted<=0.35"],
        &["--constraint", "no unit", "`0.35m/s2`"],
    );
    refused(&["rank", "--speed", "1"], &["--speed", "no unit", "`1m/s`"]);
    refused(&["optimize", "--speed", "1.5"], &["--speed", "`1.5km/h`"]);
    refused(
        &["optimize", "--stiffness", "20..250"],
        &["--stiffness", "no unit", "`20kN/m`", "20kN/m..250kN/m"],
    );
    refused(
        &["optimize", "--damping", "100..3000"],
        &["--damping", "no unit", "100Ns/m..3000Ns/m"],
    );
    let dir = scratch("bare-report");
    let out = dir.join("r.html");
    refused(
        &[
            "report",
            "--out",
            out.to_str().unwrap(),
            "--constraint",
            "static-sag<=10",
        ],
        &["--constraint", "`10mm`"],
    );
    assert!(!out.exists());
    // Dimensionless limits stay bare; every documented spelling of the units is accepted.
    run_ok(&["rank", "--constraint", "head-peak<=4"]);
    for (k, c) in [
        ("20kN/m..250kN/m", "100N*s/m..3000N*s/m"),
        ("20000N/m..250000N/m", "100Ns/m..3000N.s/m"),
        ("20N/mm..250N/mm", "100N·s/m..3000Ns/m"),
    ] {
        let v = json(&[
            "optimize",
            "--stiffness",
            k,
            "--damping",
            c,
            "--grid",
            "9",
            "--format",
            "json",
        ]);
        assert_eq!(
            v["bounds"]["stiffness_n_per_m"],
            serde_json::json!([20000.0, 250000.0])
        );
        assert_eq!(
            v["bounds"]["damping_n_s_per_m"],
            serde_json::json!([100.0, 3000.0])
        );
    }
    // The defaults in --help carry their units.
    let help = run_ok(&["optimize", "--help"]);
    for d in [
        "[default: 20kN/m..250kN/m]",
        "[default: 100Ns/m..3000Ns/m]",
        "[default: 1m/s]",
    ] {
        assert!(help.contains(d), "{d} not in --help");
    }
}

#[test]
fn a_catalogue_in_kn_per_m_is_warned_about_by_row() {
    let dir = scratch("kn-catalogue");
    let path = dir.join("clinic.csv");
    std::fs::write(
        &path,
        "id,stiffness_n_per_m,damping_n_s_per_m\nvector,95.04,840\njay-j2,39970,571\n",
    )
    .unwrap();
    let p = path.to_str().unwrap();
    let (code, out, err) = run(&["rank", "--catalog", p]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.is_empty());
    let warning = err.lines().find(|l| l.starts_with("warning:")).unwrap();
    assert!(
        warning.contains("clinic.csv") && warning.contains("`vector"),
        "{err}"
    );
    assert!(
        err.contains("kN/m written as N/m") && err.contains("95040"),
        "{err}"
    );
    assert_eq!(err.matches("warning:").count(), 1, "{err}");
    let (code, _, err) = run(&["cushions", "--catalog", p]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("kN/m written as N/m"), "cushions: {err}");
    // A plausible catalogue is silent.
    let (_, _, err) = run(&["rank"]);
    assert!(!err.contains("warning"), "{err}");
    // A model file whose cushion is written in kN/m.
    let model = run_ok(&["models", "show", "weerapong2021"]);
    let k = "stiffness_n_per_m = 95040.0";
    assert!(model.contains(k));
    let slipped = model.replacen(k, "stiffness_n_per_m = 95.04", 1);
    let mpath = dir.join("slip.toml");
    std::fs::write(&mpath, slipped).unwrap();
    let (code, _, err) = run(&["modes", "--model", mpath.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning:") && err.contains("slip.toml"),
        "{err}"
    );
}

#[test]
fn rank_shows_limits_in_every_format() {
    let dir = scratch("rank-limits");
    let path = dir.join("priced.csv");
    let mut text = String::from("id,name,stiffness_n_per_m,damping_n_s_per_m,price_eur\n");
    for (c, p) in Catalog::built_in()
        .cushions
        .iter()
        .zip([420, 180, 390, 250, 310, 95, 60])
    {
        text.push_str(&format!(
            "{},{},{},{},{p}\n",
            c.id, c.name, c.stiffness_n_per_m, c.damping_n_s_per_m
        ));
    }
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let args = [
        "rank",
        "--catalog",
        p,
        "--objective",
        "head-weighted",
        "--objective",
        "head-peak",
        "--constraint",
        "price_eur<=300",
        "--constraint",
        "static-sag<=12mm",
    ];
    let mut with_json = args.to_vec();
    with_json.extend(["--format", "json"]);
    let v = json(&with_json);
    let ranking = v["ranking"].as_array().unwrap();
    let first_infeasible = ranking
        .iter()
        .position(|r| !r["feasible"].as_bool().unwrap())
        .unwrap();
    assert!(ranking[first_infeasible..]
        .iter()
        .all(|r| !r["feasible"].as_bool().unwrap()));
    for r in ranking {
        let price = r["extra"]["price_eur"].as_f64().unwrap(); // a number, not text
        let names: Vec<&str> = r["violations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v["name"].as_str().unwrap())
            .collect();
        assert_eq!(names.contains(&"price_eur"), price > 300.0, "{r}");
        assert_eq!(
            r["compromise_score"].is_null(),
            !r["feasible"].as_bool().unwrap()
        );
    }
    assert_eq!(v["constraints"][1]["given"], "static-sag <= 12 mm");
    // best_on names feasible cushions only.
    for id in v["best_on"].as_object().unwrap().values() {
        let r = ranking.iter().find(|r| r["id"] == *id).unwrap();
        assert!(r["feasible"].as_bool().unwrap(), "{id}");
    }
    let t = run_ok(&args);
    assert!(
        t.contains("# limits: price_eur <= 300, static-sag <= 12 mm; "),
        "{t}"
    );
    assert!(t.contains("price_eur 420 > 300"), "{t}");
    let mut with_csv = args.to_vec();
    with_csv.extend(["--format", "csv"]);
    let csv = run_ok(&with_csv);
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",feasible,violations"),
        "{csv}"
    );
}

#[test]
fn a_clinic_report_lists_the_excluded_cushions_and_compares_the_paper_on_its_own_cushions() {
    let dir = scratch("clinic-report");
    let cat = dir.join("clinic.csv");
    std::fs::write(
        &cat,
        "id,name,stiffness_n_per_m,damping_n_s_per_m,price_eur\n\
         soft-gel,Soft Gel,36000,520,150\n\
         firm-foam,Firm Foam,160000,1400,90\n\
         air-cell,Air Cell,90000,800,480\n\
         mid-foam,Mid Foam,80000,700,200\n",
    )
    .unwrap();
    let out = dir.join("r.html");
    let (code, stdout, err) = run(&[
        "report",
        "--catalog",
        cat.to_str().unwrap(),
        "--constraint",
        "price_eur<=300",
        "--constraint",
        "static-sag<=15mm",
        "--out",
        out.to_str().unwrap(),
        "--points",
        "100",
        "--grid",
        "9",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.is_empty());
    let html = std::fs::read_to_string(&out).unwrap();
    // The decision section (first, the glossary after it).
    let summary =
        &html[html.find("id=\"decision\"").unwrap()..html.find("id=\"glossary\"").unwrap()];
    assert!(
        summary.contains("2 meet the limits (price_eur &lt;= 300, static-sag &lt;= 15 mm)"),
        "{summary}"
    );
    assert!(summary.contains("Excluded by the limits"), "{summary}");
    assert!(
        summary.contains("Air Cell (price_eur 480 &gt; 300)"),
        "{summary}"
    );
    assert!(summary.contains("Soft Gel (static-sag "), "{summary}");
    // The optimum is engineering: in its own section, under the limits on objectives.
    let optimum = &html[html.find("id=\"optimum\"").unwrap()..html.find("id=\"front\"").unwrap()];
    assert!(
        optimum.contains("that meets the limits on objectives"),
        "{optimum}"
    );
    // The validation names the paper's cushions, not the clinic's.
    let validation =
        &html[html.find("id=\"validation\"").unwrap()..html.find("id=\"run\"").unwrap()];
    assert!(
        validation.contains("on the paper's own seven cushions"),
        "{validation}"
    );
    assert!(
        validation.contains("Jay J2") || validation.contains("Meridian Wave"),
        "{validation}"
    );
    assert!(
        !validation.contains("Soft Gel") && !validation.contains("Air Cell"),
        "{validation}"
    );
    // The default report flags the optimum's bound.
    let out = dir.join("default.html");
    run_ok(&["report", "--out", out.to_str().unwrap(), "--points", "100"]);
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(
        html.contains("sits on the lower stiffness bound (20 kN/m)"),
        "summary lacks the bound"
    );
    assert!(html.contains("points of the Pareto front sit on a search bound"));
}
