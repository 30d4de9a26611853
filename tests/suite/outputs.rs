//! Outputs for people and for scripts: tables in one notation per column
//! that fit 100 characters, self-describing JSON that validates against docs/schemas/, help
//! generated from the objective registry, "did you mean", catalogue sniffing and hints.
//!
//! The JSON Schema check is a small validator of the keywords docs/schemas/ uses (`type`,
//! `required`, `properties`, `additionalProperties`, `items`, `enum`, `minimum`, local `$ref`):
//! the `jsonschema` crate, even with its default features off, builds a regex engine, URL
//! handling and a referencing layer — dozens of crates on a 2-core machine shared by six
//! builders — for what these forty lines check. The validator is itself tested to refuse.

use crate::common;

use common::{json, refused, run, run_ok, scratch};
use serde_json::Value;
use std::path::Path;

/// Errors of `value` against `schema` (empty when it validates); `root` resolves `$ref`.
fn validate(root: &Value, schema: &Value, value: &Value, path: &str, errors: &mut Vec<String>) {
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        let name = r.strip_prefix("#/$defs/").expect("local $ref");
        return validate(root, &root["$defs"][name], value, path, errors);
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => panic!("bad type in schema at {path}"),
        };
        let ok = types.iter().any(|t| match *t {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "boolean" => value.is_boolean(),
            "null" => value.is_null(),
            other => panic!("unknown type {other}"),
        });
        if !ok {
            errors.push(format!("{path}: {value} is not {types:?}"));
            return;
        }
    }
    if let Some(e) = schema.get("enum").and_then(Value::as_array) {
        if !e.contains(value) {
            errors.push(format!("{path}: {value} not in {e:?}"));
        }
    }
    if let (Some(m), Some(x)) = (
        schema.get("minimum").and_then(Value::as_f64),
        value.as_f64(),
    ) {
        if x < m {
            errors.push(format!("{path}: {x} < {m}"));
        }
    }
    if let Some(o) = value.as_object() {
        for r in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let r = r.as_str().unwrap();
            if !o.contains_key(r) {
                errors.push(format!("{path}: missing `{r}`"));
            }
        }
        let props = schema.get("properties").and_then(Value::as_object);
        for (k, v) in o {
            match props.and_then(|p| p.get(k)) {
                Some(s) => validate(root, s, v, &format!("{path}.{k}"), errors),
                None => match schema.get("additionalProperties") {
                    Some(Value::Bool(false)) => errors.push(format!("{path}: unexpected `{k}`")),
                    Some(s @ Value::Object(_)) => {
                        validate(root, s, v, &format!("{path}.{k}"), errors)
                    }
                    _ => {}
                },
            }
        }
    }
    if let (Some(items), Some(a)) = (schema.get("items"), value.as_array()) {
        for (i, v) in a.iter().enumerate() {
            validate(root, items, v, &format!("{path}[{i}]"), errors);
        }
    }
}

fn schema(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/schemas")
        .join(format!("{name}-1.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("schema file")).expect("JSON")
}

#[track_caller]
fn assert_valid(name: &str, doc: &Value) {
    let s = schema(name);
    let mut errors = Vec::new();
    validate(&s, &s, doc, "$", &mut errors);
    assert!(errors.is_empty(), "{name}: {errors:#?}");
    assert_eq!(doc["schema"], format!("cushionopt.{name}/1"));
    assert_eq!(doc["cushionopt_version"], env!("CARGO_PKG_VERSION"));
    assert!(doc["units"].is_object());
}

const CLINIC_CSV: &str = "id,name,category,stiffness_n_per_m,damping_n_s_per_m,price_eur,notes\n\
vector-vicair,Vector with Vicair Technology,air,95040,840,220,stock\n\
jay-j2,Jay J2 Deep Contour,gel,39970,571,310,\"heavy, warm\"\n\
zoombang,Zoombang Protective Gear with Foam,foam,174900,1507,180,\n";

#[test]
fn the_validator_refuses_what_breaks_a_schema() {
    let good = json(&["models", "--format", "json"]);
    assert_valid("models", &good);
    let s = schema("models");
    let check = |doc: &Value| {
        let mut e = Vec::new();
        validate(&s, &s, doc, "$", &mut e);
        e
    };
    let mut no_schema = good.clone();
    no_schema.as_object_mut().unwrap().remove("schema");
    assert!(!check(&no_schema).is_empty());
    let mut wrong_type = good.clone();
    wrong_type["models"][0]["dofs"] = Value::from("9");
    assert!(!check(&wrong_type).is_empty());
    let mut wrong_version = good.clone();
    wrong_version["schema"] = Value::from("cushionopt.models/2");
    assert!(!check(&wrong_version).is_empty());
}

#[test]
fn every_json_document_validates_and_echoes_set() {
    let set = ["--set", "head.mass=6kg"];
    let with_set = |args: &[&str]| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(set);
        a.extend(["--format", "json"]);
        json(&a)
    };
    let cases: Vec<(&str, Value)> = vec![
        ("frf", with_set(&["frf", "--points", "50"])),
        ("compare", with_set(&["compare", "--points", "50"])),
        ("modes", with_set(&["modes"])),
        ("rank", with_set(&["rank"])),
        (
            "rank",
            with_set(&[
                "rank",
                "--objective",
                "head-weighted",
                "--objective",
                "static-sag",
            ]),
        ),
        ("optimize", with_set(&["optimize", "--grid", "9"])),
        (
            "optimize",
            with_set(&[
                "optimize",
                "--objective",
                "head-weighted",
                "--objective",
                "static-sag",
                "--grid",
                "9",
                "--front-points",
                "12",
            ]),
        ),
        ("whatif", with_set(&["whatif"])),
        (
            "sweep",
            with_set(&["whatif", "--sweep", "rear-tires.stiffness=3000..12000:3"]),
        ),
        (
            "simulate",
            with_set(&[
                "simulate",
                "--profile",
                "flat:0.2m",
                "--profile",
                "step:-20mm",
                "--profile",
                "flat:0.3m",
                "--speed",
                "1m/s",
            ]),
        ),
    ];
    for (name, doc) in &cases {
        assert_valid(name, doc);
        let echoed = &doc["inputs"]["set"][0];
        assert_eq!(echoed["given"], "head.mass=6kg", "{name}: {echoed}");
        assert_eq!(echoed["target"], "head.mass", "{name}");
        assert_eq!(echoed["value"], 6.0, "{name}");
        assert_eq!(doc["inputs"]["model"], "weerapong2021", "{name}");
    }
    // The question is in the inputs, objectives with their units.
    let rank = &cases[4].1;
    let objectives = rank["inputs"]["objectives"].as_array().unwrap();
    assert_eq!(objectives[0]["name"], "head-weighted");
    assert_eq!(objectives[0]["unit"], "m/s2");
    assert_eq!(objectives[1]["unit"], "m");
    assert_eq!(rank["inputs"]["surface"], "iso8608:C");
    assert_eq!(rank["units"]["static-sag"], "m");
    // whatif carries its settings.
    assert_eq!(cases[7].1["inputs"]["speed_m_s"], 1.0);
    assert_eq!(cases[7].1["setting"]["fmax_hz"], 80.0);

    let dir = scratch("schemas");
    let clinic = dir.join("clinic.csv");
    std::fs::write(&clinic, CLINIC_CSV).unwrap();
    let c = clinic.to_str().unwrap();
    let cushions = json(&["cushions", "--catalog", c, "--format", "json"]);
    assert_valid("cushions", &cushions);
    assert_eq!(cushions["cushions"][0]["price_eur"], 220.0);
    assert_eq!(cushions["cushions"][1]["notes"], "heavy, warm");
    let rank = json(&[
        "rank",
        "--catalog",
        c,
        "--constraint",
        "price_eur<=300",
        "--format",
        "json",
    ]);
    assert_valid("rank", &rank);
    assert_eq!(rank["inputs"]["constraints"][0], "price_eur<=300");
    let optimize = json(&[
        "optimize",
        "--grid",
        "9",
        "--constraint",
        "static-sag<=10mm",
        "--format",
        "json",
    ]);
    assert_valid("optimize", &optimize);
    assert!(rank["ranking"][0]["extra"]["price_eur"].is_number());
    assert_eq!(rank["inputs"]["catalog"]["file"], c);

    let record = dir.join("ride.csv");
    let mut text = String::from("time_s,seat_z_m_s2\n");
    for i in 0..2000 {
        let t = i as f64 / 500.0;
        text.push_str(&format!(
            "{t},{}\n",
            (2.0 * std::f64::consts::PI * 4.0 * t).sin()
        ));
    }
    std::fs::write(&record, text).unwrap();
    let exposure = json(&["exposure", record.to_str().unwrap(), "--format", "json"]);
    assert_valid("exposure", &exposure);
    // The body-mass sweep carries the same envelope as every document.
    let body_mass = json(&[
        "whatif",
        "--sweep",
        "body-mass=50kg..90kg:3",
        "--format",
        "json",
    ]);
    assert_valid("body-mass-sweep", &body_mass);
    assert_eq!(body_mass["units"]["body_mass_kg"], "kg");
}

/// The rows of the first table of an HTML report's section, each a list of cell texts.
fn section_rows(html: &str, id: &str) -> Vec<Vec<String>> {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .expect("the section");
    let section = &html[start..start + html[start..].find("</section>").unwrap()];
    let body = &section[section.find("<tbody>").unwrap()..section.find("</tbody>").unwrap()];
    body.split("<tr")
        .skip(1)
        .map(|row| {
            row.split("<td")
                .skip(1)
                .map(|cell| {
                    let text = &cell[cell.find('>').unwrap() + 1..cell.find("</td>").unwrap()];
                    text.replace("&#39;", "'").replace("&amp;", "&")
                })
                .collect()
        })
        .collect()
}

/// The report written to `FILE.json` validates against its schema and says what the page
/// written to `FILE.html` from the same flags shows: the pick, the ranking's order and the
/// optimum.
#[test]
fn the_report_document_validates_and_says_what_the_page_shows() {
    let dir = scratch("report-document");
    let client = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/client-C-0042.toml");
    for (case, extra) in [("default", vec![]), ("client", vec!["--client", client])] {
        let written = |name: &str| {
            let out = dir.join(format!("{case}.{name}"));
            let mut args = vec!["report", "--out", out.to_str().unwrap(), "--grid", "9"];
            args.extend(["--points", "100"]);
            args.extend(&extra);
            let (code, stdout, stderr) = run(&args);
            assert_eq!(code, 0, "{case}: {stderr}");
            assert!(stdout.is_empty(), "{case}");
            std::fs::read_to_string(out).unwrap()
        };
        let doc: Value = serde_json::from_str(&written("json")).expect("JSON");
        let html = written("html");
        assert_valid("report", &doc);
        // The pick: the decision's key figures name it.
        let pick = doc["decision"]["pick"]["name"].as_str().expect("a pick");
        assert!(
            html.contains(&format!("{pick} (pick)</th>")),
            "{case}: {pick}"
        );
        // The ranking, in the page's order.
        let rows = section_rows(&html, "ranking");
        let ranking = doc["ranking"].as_array().unwrap();
        assert_eq!(ranking.len(), rows.len(), "{case}");
        for (r, row) in ranking.iter().zip(&rows) {
            assert_eq!(r["rank"].to_string(), row[0], "{case}");
            assert_eq!(r["name"], row[1].as_str(), "{case}");
        }
        // The optimum: k2, c2 and the first objective as the page rounds them.
        let optimum = &section_rows(&html, "optimum")[0];
        let o = &doc["optimum"];
        let shown = |cell: &str| cell.parse::<f64>().unwrap();
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-3 * b.abs();
        assert!(near(
            o["stiffness_n_per_m"].as_f64().unwrap(),
            shown(&optimum[0])
        ));
        assert!(near(
            o["damping_n_s_per_m"].as_f64().unwrap(),
            shown(&optimum[1])
        ));
        let first = doc["objectives"][0].as_str().unwrap();
        assert_eq!(o["minimises"], first);
        assert!(near(
            o["objectives"][first].as_f64().unwrap(),
            shown(&optimum[2])
        ));
        assert_eq!(doc["inputs"]["model"], "weerapong2021");
        assert!(doc["paper_comparison"].is_array(), "{case}");
        assert!(doc["front"]["points"].is_array(), "{case}");
        assert_eq!(doc["units"]["static-sag"], "m");
        if case == "client" {
            assert_eq!(doc["client"]["current_cushion"]["id"], "jay-j2");
            assert_eq!(
                doc["client"]["file"]["text"],
                std::fs::read_to_string(client).unwrap()
            );
            assert!(doc["decision"]["client"].is_string());
        } else {
            assert!(doc.get("client").is_none());
        }
    }
    // A route and a ranking under uncertainty: their rows are in the document too.
    let out = dir.join("route.json");
    let route = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/routes/clinic.toml");
    let args = [
        "report",
        "--out",
        out.to_str().unwrap(),
        "--grid",
        "9",
        "--points",
        "100",
    ];
    let route_args = ["--route", route, "--model", "weerapong2021-wheels"];
    let objectives = ["--objective", "seat-vdv", "--objective", "static-sag"];
    let robust = [
        "--uncertainty",
        "occupant=15%,cushion=10%",
        "--samples",
        "20",
    ];
    run_ok(&[&args[..], &route_args, &objectives, &robust].concat());
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_valid("report", &doc);
    assert_eq!(doc["route_compression"].as_array().unwrap().len(), 7);
    assert_eq!(doc["robust"]["samples"], 20);
    assert!(doc["ranking"][0]["robust"]["p_best"].is_number());
    // Another extension is still refused, with the .json form in the hint, and nothing written.
    let txt = dir.join("report.txt");
    let e = refused(&["report", "--out", txt.to_str().unwrap()]);
    assert!(e.contains("report.html") && e.contains(".json"), "{e}");
    assert!(!txt.exists());
    let _ = std::fs::remove_dir_all(dir);
}

/// The cells of every column of a table, found from the rule under its header.
fn columns(table: &str) -> Vec<Vec<String>> {
    let lines: Vec<&str> = table.lines().filter(|l| !l.starts_with('#')).collect();
    let rule_at = lines
        .iter()
        .position(|l| l.starts_with('-'))
        .expect("a rule");
    let rule: Vec<char> = lines[rule_at].chars().collect();
    let mut spans = Vec::new();
    let mut start = None;
    for (i, c) in rule.iter().chain(std::iter::once(&' ')).enumerate() {
        match (c, start) {
            ('-', None) => start = Some(i),
            (' ', Some(s)) => {
                spans.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    let mut out = vec![Vec::new(); spans.len()];
    for line in lines[rule_at + 1..].iter().take_while(|l| !l.is_empty()) {
        let chars: Vec<char> = line.chars().collect();
        for (k, &(a, b)) in spans.iter().enumerate() {
            let cell: String = chars[a.min(chars.len())..b.min(chars.len())]
                .iter()
                .collect();
            out[k].push(cell.trim().to_string());
        }
    }
    out
}

fn is_scientific(cell: &str) -> bool {
    cell.contains('e') && cell.parse::<f64>().is_ok()
}

fn is_fixed(cell: &str) -> bool {
    !cell.contains('e') && cell.parse::<f64>().is_ok() && cell != "0"
}

#[test]
fn a_table_column_never_mixes_notations_and_fits_100_characters() {
    let tables = [
        run_ok(&["rank"]),
        run_ok(&[
            "rank",
            "--objective",
            "head-weighted",
            "--objective",
            "static-sag",
            "--objective",
            "cushion-travel",
        ]),
        run_ok(&["modes"]),
        run_ok(&["frf", "--points", "60"]),
        run_ok(&["frf", "--points", "60", "--input", "force:seat"]),
        run_ok(&["compare"]),
        run_ok(&["cushions"]),
        run_ok(&["optimize", "--grid", "9"]),
        run_ok(&["whatif", "--set", "rear-tires.stiffness=3000"]),
    ];
    let mut checked = 0;
    for t in &tables {
        // A command may print several tables: each after its own rule.
        for part in t.split("\n\n") {
            if !part.lines().any(|l| l.starts_with("--")) {
                continue;
            }
            for (k, col) in columns(part).iter().enumerate() {
                let sci = col.iter().filter(|c| is_scientific(c)).count();
                let fixed = col.iter().filter(|c| is_fixed(c)).count();
                assert!(
                    sci == 0 || fixed == 0,
                    "column {k} mixes notations: {col:?}\n{part}"
                );
                checked += 1;
            }
        }
        for line in t.lines().filter(|l| !l.starts_with('#')) {
            assert!(line.chars().count() <= 100, "too wide:\n{line}");
        }
    }
    assert!(checked > 40, "{checked} columns checked");
    // Static sag in mm at four figures, not metres at six.
    let rank = run_ok(&["rank", "--objective", "static-sag"]);
    assert!(rank.contains("(mm)") && rank.contains("8.547"), "{rank}");
    assert!(!rank.contains("0.00854"), "{rank}");
}

#[test]
fn wide_shows_every_column_and_the_default_says_which_are_dropped() {
    let args = [
        "rank",
        "--objective",
        "head-weighted",
        "--objective",
        "static-sag",
        "--objective",
        "cushion-travel",
    ];
    let narrow = run_ok(&args);
    assert!(narrow.contains("not shown"), "{narrow}");
    assert!(!narrow.contains("Zoombang Protective"), "{narrow}");
    let mut wide_args = args.to_vec();
    wide_args.push("--wide");
    let wide = run_ok(&wide_args);
    assert!(
        wide.contains("Zoombang Protective Gear with Foam"),
        "{wide}"
    );
    assert!(!wide.contains("not shown"));
    // Text left-aligned: the id column starts at the same place on every row.
    let ids: Vec<usize> = wide
        .lines()
        .filter(|l| !l.starts_with('#') && (l.contains("roho-") || l.contains("jay-j2")))
        .map(|l| l.find(|c: char| c.is_ascii_lowercase()).unwrap())
        .collect();
    assert!(ids.windows(2).all(|w| w[0] == w[1]), "{wide}");
    // CSV keeps SI and full precision whatever the table shows.
    let csv = run_ok(&["rank", "--objective", "static-sag", "--format", "csv"]);
    assert!(csv.lines().next().unwrap().contains("static-sag_m"));
    assert!(csv.contains("0.00854676788"), "{csv}");
}

#[test]
fn frf_reports_the_refined_peak_as_rank_does_and_the_grid_one_when_asked() {
    let frf = json(&["frf", "--fmin", "0.5", "--fmax", "80", "--format", "json"]);
    let rank = json(&["rank", "--format", "json"]);
    let vector = rank["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == "vector-vicair")
        .unwrap();
    let a = frf["responses"][0]["peak"]["magnitude"].as_f64().unwrap();
    let b = vector["objectives"]["head-peak"].as_f64().unwrap();
    assert!((a / b - 1.0).abs() < 1e-9, "frf {a} vs rank {b}");
    assert_eq!(frf["responses"][0]["peak"]["method"], "refined");
    assert!(frf["responses"][0].get("grid_peak").is_none());
    let with_grid = json(&["frf", "--grid-peak", "--points", "30", "--format", "json"]);
    let g = &with_grid["responses"][0]["grid_peak"];
    let p = &with_grid["responses"][0]["peak"];
    assert_eq!(g["method"], "grid");
    // The grid's largest sample is never above the maximum between the samples.
    assert!(g["magnitude"].as_f64().unwrap() <= p["magnitude"].as_f64().unwrap());
    let table = run_ok(&["frf", "--grid-peak", "--points", "30"]);
    assert!(table.contains("refined between") && table.contains("largest sample"));
}

#[test]
fn several_tables_csv_prints_the_main_one_and_table_selects_the_others() {
    let modes = run_ok(&["modes", "--format", "csv"]);
    assert!(!modes.contains("\n\n"), "one CSV table:\n{modes}");
    assert!(modes.starts_with("mode,frequency_hz,shape_chassis_per_sqrt_kg"));
    let poles = run_ok(&["modes", "--format", "csv", "--table", "poles"]);
    assert!(poles.starts_with("pole,natural_frequency_hz,damping_ratio,damped_frequency_hz"));
    let design = run_ok(&["optimize", "--grid", "9", "--format", "csv"]);
    assert!(design.starts_with("point,stiffness_n_per_m"));
    let catalog = run_ok(&[
        "optimize", "--grid", "9", "--format", "csv", "--table", "catalog",
    ]);
    assert!(catalog.starts_with("id,stiffness_n_per_m"), "{catalog}");
    assert_eq!(catalog.lines().count(), 8);
    // The table format prints both and says how to get each in CSV.
    let table = run_ok(&["optimize", "--grid", "9"]);
    assert!(table.contains("--table catalog"));
    assert!(run_ok(&["modes"]).contains("--table poles"));
}

#[test]
fn the_table_header_shows_set_changes() {
    for args in [
        &["rank", "--set", "head.mass=6kg"][..],
        &["optimize", "--grid", "9", "--set", "head.mass=6kg"],
        &["frf", "--points", "20", "--set", "head.mass=6kg"],
        &["modes", "--set", "head.mass=6kg"],
    ] {
        let out = run_ok(args);
        assert!(
            out.contains("# with --set head.mass=6kg"),
            "{args:?}:\n{out}"
        );
    }
}

#[test]
fn help_describes_every_objective_from_the_registry_with_a_checked_example() {
    let help = run_ok(&["rank", "--help"]);
    let all = [
        "head-peak",
        "head-weighted",
        "seat-weighted",
        "cushion-travel",
        "static-sag",
        "seat-seat",
    ];
    let mut args = vec!["rank", "--cushion", "vector-vicair", "--format", "json"];
    for name in all {
        args.extend(["--objective", name]);
    }
    let doc = json(&args);
    let vector = doc["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == "vector-vicair")
        .unwrap()
        .clone();
    for name in all {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("{name} missing from help:\n{help}"));
        let example = line.split("e.g. ").nth(1).expect("an example");
        let shown: f64 = example.split_whitespace().next().unwrap().parse().unwrap();
        let si = vector["objectives"][name].as_f64().unwrap();
        let scale = if example.contains("mm") { 1e3 } else { 1.0 };
        assert!(
            (shown / (si * scale) - 1.0).abs() < 1e-3,
            "{name}: help says {shown}, rank gives {}",
            si * scale
        );
    }
    for command in [
        "frf", "modes", "cushions", "models", "rank", "optimize", "whatif", "plot", "report",
        "compare", "exposure", "simulate",
    ] {
        let h = run_ok(&[command, "--help"]);
        assert!(h.contains("Examples:\n  cushionopt"), "{command}:\n{h}");
    }
}

#[test]
fn did_you_mean_for_ids_objectives_and_set_targets() {
    for (args, suggestion) in [
        (&["rank", "--cushion", "roho-hp"][..], "roho-high-profile"),
        (&["rank", "--model", "weerapong"], "weerapong2021"),
        (&["rank", "--objective", "head-wieghted"], "head-weighted"),
        (&["rank", "--set", "hed.mass=6"], "`head`"),
        (
            &["rank", "--set", "rear-tyres.stiffness=3000"],
            "rear-tires",
        ),
        (&["rank", "--set", "head.mas=6"], "`mass`"),
        (&["frf", "--output", "pelvs"], "pelvis"),
    ] {
        let err = refused(args);
        assert!(
            err.contains("did you mean") && err.contains(suggestion),
            "{args:?}:\n{err}"
        );
    }
    // Nothing close: no guess.
    let (_, _, err) = run(&["rank", "--cushion", "xyzzy"]);
    assert!(!err.contains("did you mean"), "{err}");
}

#[test]
fn catalogue_format_is_sniffed_and_delimiters_are_explained() {
    let dir = scratch("sniff");
    let txt = dir.join("clinic.txt");
    std::fs::write(&txt, CLINIC_CSV).unwrap();
    let out = run_ok(&["cushions", "--catalog", txt.to_str().unwrap()]);
    assert!(out.contains("jay-j2") && out.contains("price_eur"), "{out}");
    // TOML without an extension is still TOML.
    let toml = dir.join("stock");
    std::fs::write(
        &toml,
        "[[cushion]]\nid = \"a\"\nstiffness_n_per_m = 50000\ndamping_n_s_per_m = 500\n",
    )
    .unwrap();
    assert!(run_ok(&["cushions", "--catalog", toml.to_str().unwrap()]).contains("50"));
    // A spreadsheet's "CSV" with semicolons (and decimal commas) or tabs is read as it is meant.
    for (sep, word, k) in [(";", "semicolons", "68600,0"), ("\t", "tabs", "68600.0")] {
        let f = dir.join(format!("semi{}.csv", word));
        std::fs::write(
            &f,
            format!("id{sep}name{sep}stiffness_n_per_m{sep}damping_n_s_per_m{sep}price_eur\nroho{sep}Roho, low{sep}{k}{sep}1015{sep}420,5\n"),
        )
        .unwrap();
        let out = run_ok(&[
            "cushions",
            "--catalog",
            f.to_str().unwrap(),
            "--format",
            "csv",
        ]);
        assert!(out.contains("68600"), "{word}: {out}");
        if sep == ";" {
            assert!(out.contains("420.5"), "{word}: {out}");
        }
    }
    // A model id given as a catalogue: no made-up built-in catalogue id in the hint.
    let (code, _, err) = run(&["rank", "--catalog", "weerapong2021"]);
    assert_eq!(code, 2);
    assert!(err.contains("built-in model id, not a catalogue"), "{err}");
    assert!(err.contains("without --catalog"), "{err}");
}

#[test]
fn negative_values_get_a_message_about_their_flag() {
    for (args, flag) in [
        (&["frf", "--points", "-5"][..], "--points"),
        (&["frf", "--fmin", "-1"], "--fmin"),
        (&["rank", "--set", "-x"], "--set"),
        (&["rank", "--set", "head.mass=-1"], "--set"),
        (
            &["optimize", "--constraint", "-static-sag<=1mm"],
            "--constraint",
        ),
        (&["optimize", "--grid", "-3"], "--grid"),
        (&["whatif", "--sweep", "-3"], "--sweep"),
        (&["rank", "--weight", "-x=1"], "--weight"),
    ] {
        let err = refused(args);
        assert!(err.contains(flag), "{args:?}:\n{err}");
        assert!(!err.contains("unexpected argument"), "{args:?}:\n{err}");
    }
}
