//! A client: occupant scaling, client files, robust ranking.

use crate::common;
use common::{json, refused, run, run_ok, scratch};
use cushionopt::design::catalog::Catalog;
use cushionopt::load::road::parse_surface;
use cushionopt::model::{BodyScaling, Model};
use cushionopt::study::rank::rank_weighted;
use cushionopt::study::robust::{robust_rank, RobustSpec, RobustStudy, Uncertainty};
use cushionopt::study::ObjectiveQuestion;

const G: f64 = 9.80665;

fn seed() -> Model {
    Model::built_in("weerapong2021").unwrap()
}

fn question(names: &[&str], band: (f64, f64)) -> ObjectiveQuestion {
    ObjectiveQuestion {
        names: names.iter().map(|s| s.to_string()).collect(),
        band_hz: band,
        surface: parse_surface("iso8608:C", |_| unreachable!()).unwrap(),
        speed_m_s: 1.0,
        route: None,
    }
}

fn static_sag(model: &Model) -> f64 {
    let q = question(&["static-sag"], (0.5, 80.0));
    let c = model.cushion();
    q.evaluator(model)
        .unwrap()
        .evaluate(c.stiffness_n_per_m, c.damping_n_s_per_m)
        .unwrap()[0]
}

#[test]
fn the_sag_grows_by_the_added_weight_over_the_cushion_stiffness() {
    let m = seed();
    let own = m.occupant_mass_kg().unwrap();
    let k2 = m.cushion().stiffness_n_per_m;
    let s0 = static_sag(&m);
    // The cushion carries the seat and the occupant: (1.5 + 81.33) kg · g / k2.
    assert!((s0 - (1.5 + own) * G / k2).abs() <= 1e-12 * s0, "{s0}");
    for kg in [40.0, 52.0, 62.0, 100.0, 120.0, 300.0] {
        for scaling in BodyScaling::ALL {
            let s = static_sag(&m.with_body_mass(kg, scaling).unwrap());
            let want = (kg - own) * G / k2;
            assert!(
                ((s - s0) - want).abs() <= 1e-12 * s.abs().max(s0),
                "{kg} kg {scaling:?}: grew {} m, want {want} m",
                s - s0
            );
        }
    }
}

#[test]
fn a_heavier_client_rides_lower_in_frequency_on_the_same_cushion() {
    let m = seed();
    let fundamental = |m: &Model| {
        let s = cushionopt::model::system::System::assemble(m);
        cushionopt::response::modal::undamped_modes(&s).unwrap()[0].frequency_hz
    };
    let f62 = fundamental(&m.with_body_mass(62.0, BodyScaling::Proportional).unwrap());
    let f120 = fundamental(&m.with_body_mass(120.0, BodyScaling::Proportional).unwrap());
    assert!(
        f120 < fundamental(&m) && fundamental(&m) < f62,
        "{f62} {f120}"
    );
}

#[test]
fn the_models_own_body_mass_is_byte_identical_on_the_command_line() {
    for args in [
        &[
            "rank",
            "--objective",
            "head-weighted",
            "--objective",
            "static-sag",
            "--format",
            "json",
        ][..],
        &["rank", "--objective", "head-peak"][..],
        &["frf", "--format", "csv", "--points", "50"][..],
    ] {
        let plain = run_ok(args);
        for mass in ["81.33kg", "81330g"] {
            let mut with = args.to_vec();
            with.extend(["--body-mass", mass]);
            assert_eq!(run_ok(&with), plain, "{with:?}");
        }
        let mut other = args.to_vec();
        other.extend(["--body-mass", "62kg"]);
        assert_ne!(run_ok(&other), plain, "{other:?}");
    }
}

fn client_file(dir: &std::path::Path, extra: &str) -> String {
    let path = dir.join(format!("client{}.toml", extra.len()));
    std::fs::write(
        &path,
        format!(
            "id = \"C-0042\"\nbody_mass_kg = 62\ncurrent_cushion = \"jay-j2\"\nchair = [\"front-tires.stiffness=90kN/m\"]\nobjectives = [\"head-weighted\", \"static-sag\"]\nweights = {{ static-sag = 2 }}\n{extra}"
        ),
    )
    .unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn a_client_file_and_the_equivalent_command_line_give_identical_output() {
    let dir = scratch("client-equivalent");
    let file = client_file(&dir, "constraints = [\"static-sag<=15mm\"]\n");
    let equivalent = [
        "--body-mass",
        "62kg",
        "--cushion",
        "jay-j2",
        "--set",
        "front-tires.stiffness=90kN/m",
        "--objective",
        "head-weighted",
        "--objective",
        "static-sag",
        "--weight",
        "static-sag=2",
    ];
    for format in ["json", "table", "csv"] {
        let a = run_ok(&["rank", "--client", &file, "--format", format]);
        let mut cmd = vec![
            "rank",
            "--format",
            format,
            "--constraint",
            "static-sag<=15mm",
        ];
        cmd.extend(equivalent);
        let (code, b, e) = run(&cmd);
        if code == 0 {
            assert_eq!(a, b, "rank --format {format}");
        } else {
            // Where `rank --constraint` is refused, compare without the limit.
            assert!(e.contains("--constraint"), "{e}");
            let file = client_file(&dir, "");
            let a = run_ok(&["rank", "--client", &file, "--format", format]);
            let mut cmd = vec!["rank", "--format", format];
            cmd.extend(equivalent);
            assert_eq!(a, run_ok(&cmd), "rank --format {format}");
        }
    }
    let a = run_ok(&[
        "optimize", "--client", &file, "--format", "json", "--grid", "9",
    ]);
    let mut cmd = vec![
        "optimize",
        "--format",
        "json",
        "--grid",
        "9",
        "--constraint",
        "static-sag<=15mm",
    ];
    cmd.extend(equivalent);
    assert_eq!(a, run_ok(&cmd));
    // The command line wins over the file.
    let plain = client_file(&dir, "");
    let a = run_ok(&[
        "rank",
        "--client",
        &plain,
        "--body-mass",
        "90kg",
        "--cushion",
        "roho-low-profile",
        "--objective",
        "head-peak",
        "--format",
        "json",
    ]);
    let b = run_ok(&[
        "rank",
        "--body-mass",
        "90kg",
        "--cushion",
        "roho-low-profile",
        "--set",
        "front-tires.stiffness=90kN/m",
        "--objective",
        "head-peak",
        "--format",
        "json",
    ]);
    assert_eq!(a, b);
}

#[test]
fn the_report_speaks_of_the_client() {
    let dir = scratch("client-report");
    let file = client_file(&dir, "");
    let out = dir.join("r.html");
    let (code, stdout, e) = run(&[
        "report",
        "--client",
        &file,
        "--out",
        out.to_str().unwrap(),
        "--grid",
        "9",
    ]);
    assert_eq!(code, 0, "{e}");
    assert!(stdout.is_empty());
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(
        html.contains("For client C-0042 (62 kg), switching from Jay J2 Deep Contour to"),
        "{}",
        &html[..2000.min(html.len())]
    );
    assert!(html.contains("mm of static-sag") || html.contains("mm off static-sag"));

    // On a route, with a route objective, the sentence names the route and its trips a day.
    // A short route (the report optimises on it: every design evaluated is a simulation).
    std::fs::write(
        dir.join("clinic.toml"),
        "[route]\nname = \"home to clinic\"\ntrips_per_day = 4\n\n[[segment]]\nprofile = \"iso8608:C:8m\"\nspeed = \"1m/s\"\n\n[[segment]]\nprofile = \"step:-50mm\"\nspeed = \"1m/s\"\n",
    )
    .unwrap();
    let on_route = dir.join("c-route.toml");
    std::fs::write(
        &on_route,
        "id = \"C-0042\"\nbody_mass_kg = 62\ncurrent_cushion = \"jay-j2\"\nroute = \"clinic.toml\"\ntrips_per_day = 2\nobjectives = [\"head-vdv\", \"static-sag\"]\n",
    )
    .unwrap();
    let (code, _, e) = run(&[
        "report",
        "--client",
        on_route.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--grid",
        "5",
    ]);
    assert_eq!(code, 0, "{e}");
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(
        html.contains("For client C-0042 (62 kg) on the route home to clinic (2 trips a day), "),
        "{}",
        &html[..3000.min(html.len())]
    );
}

fn tiny_catalog() -> Catalog {
    // Two close cushions, so that the winner changes between samples, and a far one.
    Catalog::from_str_by_extension(
        "id,stiffness_n_per_m,damping_n_s_per_m\nnear-a,60000,700\nnear-b,64000,690\nfar,180000,1600\n",
        "tiny.csv",
    )
    .unwrap()
}

fn robust(
    model: &Model,
    catalog: &Catalog,
    q: &ObjectiveQuestion,
    u: Uncertainty,
    n: usize,
    seed: u64,
) -> RobustStudy {
    robust_rank(
        &common::scenario(model, catalog),
        q,
        &[],
        &[],
        &RobustSpec {
            uncertainty: u,
            samples: n,
            seed,
        },
    )
    .unwrap()
}

#[test]
fn zero_spread_reproduces_the_deterministic_ranking() {
    let m = seed();
    let cat = Catalog::built_in();
    let q = question(&["head-weighted", "static-sag"], (0.5, 80.0));
    let det = rank_weighted(&common::scenario(&m, &cat), &q, &[]).unwrap();
    let r = robust(&m, &cat, &q, Uncertainty::default(), 7, 3);
    for (k, row) in det.ranking.iter().enumerate() {
        let c = &r.cushions[row.cushion];
        assert_eq!(c.p_best, if k == 0 { 1.0 } else { 0.0 });
        assert_eq!(c.p_top3, if k < 3 { 1.0 } else { 0.0 });
        for (s, v) in c.objectives.iter().zip(&row.objectives) {
            assert_eq!((s.median, s.p10, s.p90), (*v, *v, *v));
        }
    }
    assert_eq!(r.reliable_winner(), Some(det.ranking[0].cushion));
}

#[test]
fn probabilities_sum_to_one_and_three() {
    let m = seed();
    let q = question(&["head-weighted", "static-sag"], (1.0, 10.0));
    let u = Uncertainty {
        occupant: 0.15,
        cushion: 0.3,
        chair: 0.05,
    };
    let r = robust(&m, &Catalog::built_in(), &q, u, 300, 11);
    let best: f64 = r.cushions.iter().map(|c| c.p_best).sum();
    let top3: f64 = r.cushions.iter().map(|c| c.p_top3).sum();
    assert!(
        (best - 1.0).abs() < 1e-12 && (top3 - 3.0).abs() < 1e-12,
        "{best} {top3}"
    );
    for c in &r.cushions {
        for s in &c.objectives {
            assert!(s.p10 <= s.median && s.median <= s.p90);
        }
    }
}

#[test]
fn the_standard_error_shown_is_the_spread_over_repeated_seeds() {
    let m = seed();
    let cat = tiny_catalog();
    let q = question(&["head-weighted"], (1.0, 10.0));
    let u = Uncertainty {
        occupant: 0.1,
        cushion: 0.1,
        chair: 0.0,
    };
    let (n, seeds) = (100, 30);
    let runs: Vec<RobustStudy> = (1..=seeds).map(|s| robust(&m, &cat, &q, u, n, s)).collect();
    let p: Vec<f64> = runs.iter().map(|r| r.cushions[0].p_best).collect();
    let mean = p.iter().sum::<f64>() / seeds as f64;
    assert!(
        mean > 0.15 && mean < 0.85,
        "the test needs an unstable winner: p = {mean}"
    );
    let measured = (p.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
    let shown = runs
        .iter()
        .map(|r| r.standard_error(r.cushions[0].p_best))
        .sum::<f64>()
        / seeds as f64;
    // The sd of 30 estimates is itself uncertain by about 1/sqrt(58) = 13 %: allow 3 of those.
    assert!(
        (measured / shown - 1.0).abs() < 0.4,
        "measured {measured}, shown {shown}"
    );
    // And the estimate converges: 3000 samples land within 4 standard errors of the seeds' mean.
    let big = robust(&m, &cat, &q, u, 3000, 999);
    let p_big = big.cushions[0].p_best;
    let se = (big.standard_error(p_big).powi(2) + measured.powi(2) / seeds as f64).sqrt();
    assert!((p_big - mean).abs() < 4.0 * se, "{p_big} vs {mean} ± {se}");
    assert!(big.standard_error(p_big) < shown / 5.0);
}

#[test]
fn one_and_two_threads_give_identical_results() {
    let m = seed();
    let cat = Catalog::built_in();
    let q = question(&["head-weighted", "seat-weighted"], (1.0, 10.0));
    let u = Uncertainty {
        occupant: 0.15,
        cushion: 0.1,
        chair: 0.05,
    };
    let at = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| robust(&m, &cat, &q, u, 64, 5))
    };
    assert_eq!(at(1), at(2));
    // The command line too.
    let args = [
        "rank",
        "--objective",
        "head-weighted",
        "--objective",
        "static-sag",
        "--uncertainty",
        "occupant=15%,cushion=10%",
        "--samples",
        "40",
        "--seed",
        "9",
        "--fmin",
        "1",
        "--fmax",
        "10",
        "--format",
        "json",
    ];
    let with = |threads: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_cushionopt"))
            .args(args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success());
        out.stdout
    };
    assert_eq!(with("1"), with("2"));
    let doc: serde_json::Value = serde_json::from_slice(&with("2")).unwrap();
    assert_eq!(doc["robust"]["samples"], 40);
    assert!(doc["ranking"][0]["robust"]["p_best"].is_number());
}

#[test]
fn robust_json_follows_the_conventions() {
    let doc = json(&[
        "rank",
        "--objective",
        "head-weighted",
        "--uncertainty",
        "occupant=15%,cushion=10%",
        "--samples",
        "20",
        "--fmin",
        "1",
        "--fmax",
        "10",
        "--format",
        "json",
    ]);
    let r = &doc["ranking"][0]["robust"];
    for key in ["p_best", "p_top3", "p_best_standard_error"] {
        assert!(r[key].is_number(), "{key}: {r}");
    }
    let o = &r["objectives"]["head-weighted"];
    assert!(o["median"].is_number() && o["p10"].is_number() && o["p90"].is_number());
    assert!(doc["robust"]["verdict"].is_string());
}

#[test]
fn bad_input_is_refused_with_the_culprit_and_the_fix() {
    let dir = scratch("client-bad");
    let unmarked = dir.join("unmarked.toml");
    std::fs::write(
        &unmarked,
        Model::built_in_text("weerapong2021")
            .unwrap()
            .replace("\noccupant = true", "")
            .replace("\nbody = true", ""),
    )
    .unwrap();
    let unmarked = unmarked.to_string_lossy().into_owned();
    let unknown = client_file(&dir, "name = \"Jane Doe\"\n");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["rank", "--body-mass", "0kg"], "--body-mass"),
        (vec!["rank", "--body-mass", "-5kg"], "--body-mass"),
        (vec!["rank", "--body-mass", "301kg"], "--body-mass"),
        (vec!["rank", "--body-mass", "62"], "no unit"),
        (
            vec!["rank", "--body-mass", "62kg", "--model", &unmarked],
            "marks no occupant",
        ),
        (
            vec!["rank", "--uncertainty", "occupant=101%"],
            "--uncertainty",
        ),
        (
            vec!["rank", "--uncertainty", "occupant=-5%"],
            "--uncertainty",
        ),
        (
            vec!["rank", "--uncertainty", "occupant=5%", "--model", &unmarked],
            "marks no occupant",
        ),
        (
            vec!["rank", "--uncertainty", "occupant=5%", "--samples", "0"],
            "--samples",
        ),
        (vec!["rank", "--seed", "3"], "--seed"),
        (
            vec!["rank", "--body-scaling", "mass-only"],
            "--body-scaling",
        ),
        (
            vec!["rank", "--body-mass", "62kg", "--body-scaling", "linear"],
            "--body-scaling",
        ),
        (vec!["rank", "--client", &unknown], ".toml:7"),
        (vec!["rank", "--client", "no-such-client.toml"], "--client"),
    ];
    for (args, culprit) in cases {
        let stderr = refused(&args);
        assert!(
            stderr.contains(culprit) && stderr.contains("hint:"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn a_client_route_is_read_relative_to_the_client_file_and_a_missing_one_is_refused() {
    let dir = scratch("client-route");
    let route =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/routes/clinic.toml");
    std::fs::create_dir_all(dir.join("routes")).unwrap();
    std::fs::copy(&route, dir.join("routes/clinic.toml")).unwrap();
    let file = dir.join("c.toml");
    std::fs::write(
        &file,
        "id = \"C-7\"\nroute = \"routes/clinic.toml\"\nobjectives = [\"seat-vdv\"]\n",
    )
    .unwrap();
    let a = run_ok(&[
        "rank",
        "--client",
        file.to_str().unwrap(),
        "--format",
        "csv",
    ]);
    let r = dir.join("routes/clinic.toml");
    let b = run_ok(&[
        "rank",
        "--route",
        r.to_str().unwrap(),
        "--objective",
        "seat-vdv",
        "--format",
        "csv",
    ]);
    assert_eq!(a, b);
    std::fs::write(&file, "id = \"C-7\"\nroute = \"routes/missing.toml\"\n").unwrap();
    let (code, stdout, stderr) = run(&["rank", "--client", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stdout.is_empty());
    assert!(
        stderr.contains("c.toml:2: field `route`") && stderr.contains("hint:"),
        "{stderr}"
    );
}

#[test]
fn the_clients_trips_a_day_override_the_route_file_and_scale_the_daily_values() {
    let dir = scratch("client-trips");
    let route =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/routes/clinic.toml");
    let text = std::fs::read_to_string(&route).unwrap();
    assert!(text.contains("trips_per_day = 4\n"));
    std::fs::write(dir.join("four.toml"), &text).unwrap();
    std::fs::write(
        dir.join("two.toml"),
        text.replace("trips_per_day = 4\n", "trips_per_day = 2\n"),
    )
    .unwrap();
    let daily = ["--objective", "seat-vdv-daily", "--objective", "seat-a8"];
    let rank = |extra: &[&str]| {
        let mut args = vec!["rank", "--format", "json"];
        args.extend_from_slice(extra);
        json(&args)
    };
    let four = dir.join("four.toml");
    let four = four.to_str().unwrap();
    let two = dir.join("two.toml");
    let edited = rank(&[&["--route", two.to_str().unwrap()][..], &daily[..]].concat());
    let flag = rank(&[&["--route", four, "--trips-per-day", "2"][..], &daily[..]].concat());
    let file = dir.join("c.toml");
    std::fs::write(
        &file,
        "id = \"C-8\"\nroute = \"four.toml\"\ntrips_per_day = 2\nobjectives = [\"seat-vdv-daily\", \"seat-a8\"]\n",
    )
    .unwrap();
    let client = rank(&["--client", file.to_str().unwrap()]);
    // The inputs say which route and which count the numbers are for, and what they mean.
    assert_eq!(flag["inputs"]["trips_per_day"], 2.0);
    assert_eq!(client["inputs"]["trips_per_day"], 2.0);
    assert_eq!(flag["setting"]["route"]["trips_per_day"], 2.0);
    for o in flag["inputs"]["objectives"].as_array().unwrap() {
        assert!(!o["meaning"].as_str().unwrap().is_empty(), "{o}");
    }
    let by_id = |v: &serde_json::Value| -> Vec<(String, f64, f64)> {
        v["ranking"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["id"].as_str().unwrap().to_string(),
                    c["objectives"]["seat-vdv-daily"].as_f64().unwrap(),
                    c["objectives"]["seat-a8"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    // The flag and the client file both give exactly what editing the route file gives.
    assert_eq!(by_id(&edited), by_id(&flag));
    assert_eq!(by_id(&edited), by_id(&client));
    // Against the route file's own 4 trips: daily VDV scales as trips^(1/4), A(8) as trips^(1/2)
    // (ISO 2631-1 eq. B.2 and the energy-equivalent A(8)); the trip itself is the same.
    let base = by_id(&rank(&[&["--route", four][..], &daily[..]].concat()));
    for ((id, vdv2, a2), (id4, vdv4, a4)) in by_id(&flag).iter().zip(&base) {
        assert_eq!(id, id4);
        assert!((vdv2 / vdv4 - 0.5f64.powf(0.25)).abs() < 1e-12, "{id}");
        assert!((a2 / a4 - 0.5f64.sqrt()).abs() < 1e-12, "{id}");
    }
    // Bad input: a count without a route, out of range, from the flag and from the file.
    for (args, culprit) in [
        (vec!["rank", "--trips-per-day", "2"], "--trips-per-day"),
        (
            vec!["rank", "--route", four, "--trips-per-day", "0"],
            "--trips-per-day",
        ),
        (
            vec!["rank", "--route", four, "--trips-per-day", "-3"],
            "--trips-per-day",
        ),
        (
            vec!["rank", "--route", four, "--trips-per-day", "NaN"],
            "--trips-per-day",
        ),
    ] {
        let stderr = refused(&args);
        assert!(
            stderr.contains(culprit) && stderr.contains("hint:"),
            "{stderr}"
        );
    }
    for (body, culprit) in [
        ("id = \"C-8\"\ntrips_per_day = 2\n", "without a route"),
        (
            "id = \"C-8\"\nroute = \"four.toml\"\ntrips_per_day = 5000\n",
            "not a number of trips",
        ),
    ] {
        std::fs::write(&file, body).unwrap();
        let stderr = refused(&["rank", "--client", file.to_str().unwrap()]);
        assert!(
            stderr.contains("field `trips_per_day`") && stderr.contains(culprit),
            "{stderr}"
        );
    }
}
