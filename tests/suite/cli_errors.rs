//! The command-line contract for bad input: exit 2, nothing on stdout, and a message on
//! stderr that names the culprit (file and line where there is one, the field or flag) and says how
//! to fix it (`hint:`). Plus a few round trips that the good paths must keep.
//!
//! Every case runs the built binary. Files are written under `std::env::temp_dir()` with unique
//! names and removed afterwards.

use crate::common;

use common::{run, run_ok};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A file under the temp directory, unique to this process and call, removed on drop.
struct TempFile(PathBuf);

impl TempFile {
    fn new(stem: &str, ext: &str, text: &str) -> TempFile {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!(
            "cushionopt-cli-errors-{}-{n}-{stem}.{ext}",
            std::process::id()
        ));
        std::fs::write(&path, text).expect("write a temporary file");
        TempFile(path)
    }
    fn path(&self) -> &str {
        self.0.to_str().expect("temp paths are UTF-8")
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// 1-based line of the last occurrence of `needle` in `text` (the last, so that for a duplicate
/// it is the second copy).
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .rfind(needle)
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"));
    text[..at].matches('\n').count() + 1
}

/// `text` with the first occurrence of `from` replaced by `to` (which must be there).
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` is not in the text");
    text.replacen(from, to, 1)
}

/// Checks the bad-input contract for `args`: exit 2, empty stdout, a `hint:`, and every one of
/// `expected` in stderr. Each entry of `expected` is a list of alternatives, any one of which will
/// do (for a location that may fairly be either of two lines). Err describes what is wrong.
fn check_bad_input(args: &[&str], expected: &[Vec<String>]) -> Result<(), String> {
    let (code, stdout, stderr) = run(args);
    let mut faults = Vec::new();
    if code != 2 {
        faults.push(format!("exit code {code}, should be 2 (bad input)"));
    }
    if !stdout.is_empty() {
        faults.push("stdout should be empty on bad input".to_string());
    }
    if !stderr.contains("hint:") {
        faults.push("stderr should carry a `hint:`".to_string());
    }
    for alternatives in expected {
        if !alternatives.iter().any(|e| stderr.contains(e.as_str())) {
            let names: Vec<String> = alternatives.iter().map(|e| format!("`{e}`")).collect();
            faults.push(format!("stderr should name {}", names.join(" or ")));
        }
    }
    if faults.is_empty() {
        return Ok(());
    }
    Err(format!(
        "cushionopt {}\n  {}\n--- stderr:\n{stderr}--- stdout:\n{stdout}",
        args.join(" "),
        faults.join("\n  ")
    ))
}

/// [`check_bad_input`] for one case.
fn assert_bad_input(args: &[&str], expected: &[Vec<String>]) {
    if let Err(e) = check_bad_input(args, expected) {
        panic!("{e}");
    }
}

/// Collects the failures of a table of cases and reports them all at once.
#[derive(Default)]
struct Failures(Vec<String>);

impl Failures {
    fn check(&mut self, case: &str, args: &[&str], expected: &[Vec<String>]) {
        if let Err(e) = check_bad_input(args, expected) {
            self.0.push(format!("case {case}: {e}"));
        }
    }
    fn assert_none(self) {
        assert!(
            self.0.is_empty(),
            "{} case(s) failed:\n\n{}",
            self.0.len(),
            self.0.join("\n")
        );
    }
}

/// One expected piece of stderr.
fn has(s: impl Into<String>) -> Vec<String> {
    vec![s.into()]
}

/// `file:LINE` as the messages print a location.
fn at(file: &TempFile, line: usize) -> Vec<String> {
    has(format!("{}:{line}", file.path()))
}

// ---------------------------------------------------------------------------------------------
// Model files: `cushionopt frf --model FILE`
// ---------------------------------------------------------------------------------------------

/// A small valid model: ground -cushion- seat -neck- head.
const TINY_MODEL: &str = r#"# a two-mass test model
[model]
id = "tiny"
cushion_link = "cushion"

[[mass]]
id = "seat"
mass_kg = 1.5

[[mass]]
id = "head"
mass_kg = 5.5

[[link]]
id = "cushion"
from = "ground"
to = "seat"
stiffness_n_per_m = 95040
damping_n_s_per_m = 840

[[link]]
id = "neck"
from = "seat"
to = "head"
stiffness_n_per_m = 50000
damping_n_s_per_m = 300
"#;

#[test]
fn tiny_model_is_valid() {
    let f = TempFile::new("tiny", "toml", TINY_MODEL);
    let out = run_ok(&[
        "frf",
        "--model",
        f.path(),
        "--format",
        "json",
        "--points",
        "5",
    ]);
    let doc: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(doc["model"], "tiny");
}

/// (case name, edit from, edit to, the text whose line the message must give (None: no line
/// check), further strings stderr must contain).
type ModelCase = (
    &'static str,
    &'static str,
    &'static str,
    Option<&'static str>,
    &'static [&'static str],
);

const MODEL_CASES: &[ModelCase] = &[
    (
        "unknown mass in `to`",
        r#"to = "head""#,
        r#"to = "hed""#,
        Some(r#"to = "hed""#),
        &["hed", "link[1].to"],
    ),
    (
        "unknown mass in `from`",
        r#"from = "seat""#,
        r#"from = "sseat""#,
        Some(r#"from = "sseat""#),
        &["sseat", "link[1].from"],
    ),
    (
        "duplicate mass id",
        r#"id = "head""#,
        r#"id = "seat""#,
        Some(r#"id = "seat""#),
        &["duplicate", "seat", "mass[1].id"],
    ),
    (
        "duplicate link id",
        r#"id = "neck""#,
        r#"id = "cushion""#,
        Some(r#"id = "cushion""#),
        &["duplicate", "cushion", "link[1].id"],
    ),
    (
        "zero mass",
        "mass_kg = 5.5",
        "mass_kg = 0.0",
        Some("mass_kg = 0.0"),
        &["head", "mass[1].mass_kg"],
    ),
    (
        "negative mass",
        "mass_kg = 5.5",
        "mass_kg = -5.5",
        Some("mass_kg = -5.5"),
        &["head", "mass[1].mass_kg"],
    ),
    (
        "negative stiffness",
        "stiffness_n_per_m = 50000",
        "stiffness_n_per_m = -50000",
        Some("stiffness_n_per_m = -50000"),
        &["neck", "link[1].stiffness_n_per_m"],
    ),
    (
        "negative damping",
        "damping_n_s_per_m = 300",
        "damping_n_s_per_m = -300",
        Some("damping_n_s_per_m = -300"),
        &["neck", "link[1].damping_n_s_per_m"],
    ),
    (
        "mass with no stiff path to ground (neck is a damper only)",
        "stiffness_n_per_m = 50000",
        "stiffness_n_per_m = 0",
        Some(r#"id = "head""#),
        &["head", "ground"],
    ),
    (
        "no cushion link",
        "cushion_link = \"cushion\"\n",
        "",
        None,
        &["cushion_link"],
    ),
    (
        "cushion_link naming no link",
        r#"cushion_link = "cushion""#,
        r#"cushion_link = "cusion""#,
        Some(r#"cushion_link = "cusion""#),
        &["cusion", "cushion_link"],
    ),
    (
        "TOML syntax error",
        "mass_kg = 5.5",
        "mass_kg = = 5.5",
        Some("mass_kg = = 5.5"),
        &[],
    ),
    (
        "unknown field (typo)",
        "stiffness_n_per_m = 50000",
        "stifness_n_per_m = 50000",
        Some("stifness_n_per_m = 50000"),
        &["stifness_n_per_m"],
    ),
];

#[test]
fn bad_model_files() {
    let mut failures = Failures::default();
    for &(case, from, to, line_text, names) in MODEL_CASES {
        let text = edit(TINY_MODEL, from, to);
        let f = TempFile::new("model", "toml", &text);
        let mut expected: Vec<Vec<String>> = names.iter().map(|s| has(*s)).collect();
        match line_text {
            Some(t) => expected.push(at(&f, line_of(&text, t))),
            None => expected.push(has(f.path())),
        }
        failures.check(case, &["frf", "--model", f.path()], &expected);
    }
    failures.assert_none();
}

#[test]
fn a_mass_with_no_link_at_all_is_unanchored() {
    let text = edit(
        TINY_MODEL,
        "[[link]]",
        "[[mass]]\nid = \"hand\"\nmass_kg = 0.4\n\n[[link]]",
    );
    let f = TempFile::new("model-loose-mass", "toml", &text);
    assert_bad_input(
        &["frf", "--model", f.path()],
        &[has("hand"), at(&f, line_of(&text, r#"id = "hand""#))],
    );
}

#[test]

fn non_positive_ground_amplitude_in_model_file() {
    let text = edit(
        TINY_MODEL,
        "cushion_link = \"cushion\"",
        "cushion_link = \"cushion\"\nground_amplitude_m = -0.005",
    );
    let f = TempFile::new("model-amplitude", "toml", &text);
    assert_bad_input(
        &["frf", "--model", f.path()],
        &[
            has("ground_amplitude_m"),
            at(&f, line_of(&text, "ground_amplitude_m")),
        ],
    );
}

#[test]
fn non_existent_model_file() {
    let path = std::env::temp_dir().join(format!(
        "cushionopt-cli-errors-{}-no-such-model.toml",
        std::process::id()
    ));
    let path = path.to_str().unwrap();
    assert_bad_input(&["frf", "--model", path], &[has(path), has("--model")]);
}

// ---------------------------------------------------------------------------------------------
// Catalogues: `cushionopt cushions --catalog FILE` and `cushionopt frf --catalog FILE`
// ---------------------------------------------------------------------------------------------

const TOML_CATALOG: &str = r#"[catalog]
name = "Test stock"

[[cushion]]
id = "alpha"
name = "Alpha"
category = "air"
stiffness_n_per_m = 95040
damping_n_s_per_m = 840
price = 399

[[cushion]]
id = "beta"
name = "Beta"
stiffness_n_per_m = 40000
damping_n_s_per_m = 500
"#;

const CSV_CATALOG: &str = "\
id,name,category,stiffness_n_per_m,damping_n_s_per_m,price
alpha,Alpha,air,95040,840,399
beta,Beta,foam,40000,500,120
";

/// (case name, base text, extension, edit from, edit to, the line(s) the message may give, further
/// strings stderr must contain).
type CatalogCase = (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
);

const CATALOG_CASES: &[CatalogCase] = &[
    (
        "TOML: missing stiffness",
        TOML_CATALOG,
        "toml",
        "stiffness_n_per_m = 40000\n",
        "",
        // the entry at fault: its header or its id
        &[r#"id = "beta""#, "[[cushion]]"],
        &["stiffness_n_per_m", "cushion[1]"],
    ),
    (
        "TOML: negative damping",
        TOML_CATALOG,
        "toml",
        "damping_n_s_per_m = 500",
        "damping_n_s_per_m = -500",
        &["damping_n_s_per_m = -500"],
        &["damping_n_s_per_m", "beta"],
    ),
    (
        "TOML: duplicate id",
        TOML_CATALOG,
        "toml",
        r#"id = "beta""#,
        r#"id = "alpha""#,
        &[r#"id = "alpha""#, "[[cushion]]"],
        &["duplicate", "alpha"],
    ),
    (
        "CSV: missing stiffness",
        CSV_CATALOG,
        "csv",
        "beta,Beta,foam,40000,500,120",
        "beta,Beta,foam,,500,120",
        &["beta,Beta,foam,,500,120"],
        &["stiffness_n_per_m"],
    ),
    (
        "CSV: negative damping",
        CSV_CATALOG,
        "csv",
        "beta,Beta,foam,40000,500,120",
        "beta,Beta,foam,40000,-500,120",
        &["beta,Beta,foam,40000,-500,120"],
        &["damping_n_s_per_m", "beta"],
    ),
    (
        "CSV: duplicate id",
        CSV_CATALOG,
        "csv",
        "beta,Beta,foam,40000,500,120",
        "alpha,Beta,foam,40000,500,120",
        &["alpha,Beta,foam,40000,500,120"],
        &["duplicate", "alpha"],
    ),
    (
        "CSV: non-numeric stiffness",
        CSV_CATALOG,
        "csv",
        "beta,Beta,foam,40000,500,120",
        "beta,Beta,foam,stiff,500,120",
        &["beta,Beta,foam,stiff,500,120"],
        &["stiff", "stiffness_n_per_m"],
    ),
    (
        "CSV: header without a damping column",
        CSV_CATALOG,
        "csv",
        "damping_n_s_per_m",
        "dampening",
        &["id,name,category"],
        &["damping_n_s_per_m"],
    ),
];

#[test]
fn bad_catalogues() {
    let mut failures = Failures::default();
    for &(case, base, ext, from, to, lines, names) in CATALOG_CASES {
        let text = edit(base, from, to);
        let f = TempFile::new("catalog", ext, &text);
        let mut expected: Vec<Vec<String>> = names.iter().map(|s| has(*s)).collect();
        expected.push(
            lines
                .iter()
                .map(|l| format!("{}:{}", f.path(), line_of(&text, l)))
                .collect(),
        );
        for command in [
            &["cushions", "--catalog", f.path()][..],
            &["frf", "--catalog", f.path()][..],
        ] {
            failures.check(&format!("{case} ({})", command[0]), command, &expected);
        }
    }
    failures.assert_none();
}

#[test]

fn csv_line_numbers_count_comment_and_blank_lines() {
    for (stem, text) in [
        (
            "comment",
            "id,stiffness_n_per_m,damping_n_s_per_m\n# our stock\n# 2026\na,abc,1\n",
        ),
        (
            "blank",
            "id,stiffness_n_per_m,damping_n_s_per_m\n\n\na,abc,1\n",
        ),
        (
            "middle",
            "id,stiffness_n_per_m,damping_n_s_per_m\nz,1,1\n\n# c\na,abc,1\n",
        ),
    ] {
        let f = TempFile::new(stem, "csv", text);
        assert_bad_input(
            &["cushions", "--catalog", f.path()],
            &[has("abc"), at(&f, line_of(text, "a,abc,1"))],
        );
    }
}

#[test]

fn toml_catalogue_non_numeric_value() {
    let text = edit(
        TOML_CATALOG,
        "stiffness_n_per_m = 40000",
        "stiffness_n_per_m = \"lots\"",
    );
    let f = TempFile::new("catalog-type", "toml", &text);
    assert_bad_input(
        &["cushions", "--catalog", f.path()],
        &[has("stiffness_n_per_m"), at(&f, line_of(&text, "\"lots\""))],
    );
}

#[test]
fn non_existent_catalogue_file() {
    let path = std::env::temp_dir().join(format!(
        "cushionopt-cli-errors-{}-no-such-catalog.csv",
        std::process::id()
    ));
    let path = path.to_str().unwrap();
    for command in ["cushions", "frf"] {
        assert_bad_input(
            &[command, "--catalog", path],
            &[has(path), has("--catalog")],
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Flags
// ---------------------------------------------------------------------------------------------

/// (arguments, strings stderr must contain).
const FLAG_CASES: &[(&[&str], &[&str])] = &[
    (&["frf", "--cushion", "nope"], &["--cushion", "nope"]),
    (&["frf", "--output", "nope"], &["--output", "nope"]),
    (&["frf", "--output", "head,nope"], &["--output", "nope"]),
    (&["frf", "--output", ""], &["--output", "no output DOF"]),
    (
        &["frf", "--relative-to", "nope"],
        &["--relative-to", "nope"],
    ),
    (&["frf", "--input", "force:nope"], &["--input", "nope"]),
    (&["frf", "--input", "sideways"], &["--input", "sideways"]),
    (&["frf", "--set", "nope.stiffness=1"], &["--set", "nope"]),
    (&["frf", "--set", "head.colour=1"], &["--set", "colour"]),
    (&["frf", "--set", "head.mass=abc"], &["--set", "abc"]),
    (&["frf", "--set", "head.mass"], &["--set", "head.mass"]),
    // the seat-pelvis link is the occupant's only link to the chair: pelvis, back and the rest
    // hang from it (pelvis-back joins two masses both above it)
    (
        &["frf", "--set", "seat-pelvis.stiffness=0"],
        &["--set", "seat-pelvis", "pelvis"],
    ),
    (
        &["frf", "--set", "back-head.stiffness=0"],
        &["--set", "back-head", "head"],
    ),
    (
        &["frf", "--fmin", "10", "--fmax", "1"],
        &["--fmax", "10", "1"],
    ),
    (&["frf", "--fmin", "0"], &["--fmin"]),
    (&["frf", "--fmin", "5", "--fmax", "5"], &["--fmax", "5"]),
    (&["frf", "--points", "0"], &["--points"]),
    (&["frf", "--points", "1"], &["--points"]),
    (&["models", "show", "nope"], &["nope", "weerapong2021"]),
];

#[test]
fn bad_flags() {
    let mut failures = Failures::default();
    for &(args, names) in FLAG_CASES {
        let expected: Vec<Vec<String>> = names.iter().map(|s| has(*s)).collect();
        failures.check(&args.join(" "), args, &expected);
    }
    failures.assert_none();
}

#[test]

fn negative_damping_by_set() {
    assert_bad_input(
        &["frf", "--set", "cushion.damping=-5"],
        &[has("--set"), has("cushion.damping"), has("-5")],
    );
}

#[test]

fn negative_mass_by_set() {
    assert_bad_input(
        &["frf", "--set", "head.mass=-1"],
        &[has("--set"), has("head.mass")],
    );
}

#[test]

fn non_positive_amplitude() {
    assert_bad_input(&["frf", "--amplitude", "0"], &[has("--amplitude")]);
    assert_bad_input(
        &["frf", "--amplitude=-1mm"],
        &[has("--amplitude"), has("-1mm")],
    );
}

#[test]
fn removing_a_redundant_link_is_fine() {
    // the back still reaches the pelvis through torso, thorax, … abdomen
    run_ok(&["frf", "--set", "pelvis-back.stiffness=0", "--points", "5"]);
}

// ---------------------------------------------------------------------------------------------
// Good paths
// ---------------------------------------------------------------------------------------------

fn json(args: &[&str]) -> serde_json::Value {
    let out = run_ok(args);
    serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("cushionopt {args:?}: not JSON: {e}\n{out}"))
}

#[test]
fn models_show_round_trips_through_model_file() {
    let text = run_ok(&["models", "show", "weerapong2021"]);
    let f = TempFile::new("weerapong2021", "toml", &text);
    let common = ["--format", "json", "--output", "all", "--points", "50"];
    let from_file = json(&[&["frf", "--model", f.path()][..], &common[..]].concat());
    let built_in = json(&[&["frf"][..], &common[..]].concat());
    assert_eq!(from_file["model"], "weerapong2021");
    assert_eq!(from_file["frequency_hz"], built_in["frequency_hz"]);
    assert_eq!(from_file["responses"], built_in["responses"]);
}

#[test]
fn csv_header_names_carry_units() {
    let out = run_ok(&["frf", "--format", "csv", "--points", "5"]);
    let header = out.lines().next().expect("a header row");
    assert_eq!(
        header,
        "frequency_hz,head_magnitude,head_phase_deg,head_amplitude_m"
    );
    assert_eq!(out.lines().count(), 6, "header and five rows:\n{out}");
}

#[test]
fn frf_json_has_the_contract_keys() {
    let doc = json(&["frf", "--format", "json", "--points", "20"]);
    assert_eq!(doc["model"], "weerapong2021");
    assert_eq!(doc["cushion"], "vector-vicair");
    assert_eq!(doc["input"], "ground");
    assert_eq!(doc["quantity"], "displacement");
    let f = doc["frequency_hz"].as_array().expect("frequency_hz array");
    assert_eq!(f.len(), 20);
    let responses = doc["responses"].as_array().expect("responses array");
    assert_eq!(responses.len(), 1);
    let r = &responses[0];
    assert_eq!(r["output"], "head");
    assert!(r["relative_to"].is_null());
    for key in ["magnitude", "phase_deg", "amplitude"] {
        let a = r[key].as_array().unwrap_or_else(|| panic!("{key} array"));
        assert_eq!(a.len(), 20, "{key}");
        assert!(
            a.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)),
            "{key}"
        );
    }
    let peak_f = r["peak"]["frequency_hz"]
        .as_f64()
        .expect("peak.frequency_hz");
    let peak_m = r["peak"]["magnitude"].as_f64().expect("peak.magnitude");
    let mags: Vec<f64> = r["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // The peak is refined between the samples: never below the largest sample, and
    // the largest sample itself comes with --grid-peak.
    let grid_max = mags.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak_m >= grid_max, "{peak_m} < {grid_max}");
    let (f_lo, f_hi) = (f[0].as_f64().unwrap(), f[f.len() - 1].as_f64().unwrap());
    assert!((f_lo..=f_hi).contains(&peak_f));
    let with_grid = json(&["frf", "--format", "json", "--points", "20", "--grid-peak"]);
    let g = &with_grid["responses"][0]["grid_peak"];
    assert_eq!(g["magnitude"].as_f64(), Some(grid_max));
    assert!(f.iter().any(|x| x.as_f64() == g["frequency_hz"].as_f64()));

    let rel = json(&[
        "frf",
        "--format",
        "json",
        "--points",
        "5",
        "--relative-to",
        "pelvis",
    ]);
    assert_eq!(rel["responses"][0]["relative_to"], "pelvis");
}

#[test]
fn a_change_of_the_cushion_is_refused_where_each_cushion_brings_its_own_values() {
    // Ranking, optimising, comparing and drawing every cushion's response give every cushion its
    // own stiffness and damping: a `--set cushion.…` there would be overridden and change
    // nothing while being reported.
    for args in [
        &["rank", "--set", "cushion.damping=900"][..],
        &["compare", "--set", "cushion.damping=900"],
        &["optimize", "--set", "cushion.stiffness=30kN/m"],
        &["whatif", "--set", "cushion.stiffness=30kN/m"],
        // A figure of every cushion's response draws each at its own values.
        &[
            "plot",
            "bode",
            "--set",
            "cushion.damping=5000",
            "--out",
            "/nonexistent-dir/b.svg",
        ],
        &[
            "plot",
            "ratio",
            "--set",
            "cushion.stiffness=30kN/m",
            "--out",
            "/nonexistent-dir/r.svg",
        ],
        // A ranking's and a front's figure rank and optimise as `rank` and `optimize` do.
        &[
            "plot",
            "ranking",
            "--set",
            "cushion.damping=900",
            "--out",
            "/nonexistent-dir/k.svg",
        ],
        &[
            "plot",
            "pareto",
            "--objective",
            "head-weighted",
            "--objective",
            "static-sag",
            "--set",
            "cushion.damping=900",
            "--out",
            "/nonexistent-dir/p.svg",
        ],
        &[
            "report",
            "--set",
            "cushion.damping=900",
            "--out",
            "/nonexistent-dir/r.html",
        ],
    ] {
        let (code, stdout, stderr) = run(args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stdout.is_empty(), "{args:?}: {stdout}");
        assert!(
            stderr.contains("--set")
                && stderr.contains("has no effect")
                && stderr.contains("add it to the catalogue"),
            "{args:?}: {stderr}"
        );
    }
    // A change elsewhere in the chair is still a what-if, and one cushion's response takes it.
    let (code, _, stderr) = run(&["whatif", "--set", "rear-tires.stiffness=3000"]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn set_cushion_damping_changes_the_result() {
    let args = ["frf", "--format", "json", "--points", "50"];
    let default = json(&args);
    let changed = json(&[&args[..], &["--set", "cushion.damping=900"][..]].concat());
    assert_eq!(default["frequency_hz"], changed["frequency_hz"]);
    assert_ne!(
        default["responses"][0]["magnitude"],
        changed["responses"][0]["magnitude"]
    );
}

#[test]
fn csv_catalogue_extra_columns_are_shown() {
    let f = TempFile::new("catalog-extra", "csv", CSV_CATALOG);
    let table = run_ok(&["cushions", "--catalog", f.path()]);
    let header = table
        .lines()
        .find(|l| l.contains("stiffness"))
        .unwrap_or_else(|| panic!("a header line:\n{table}"));
    assert!(header.contains("price"), "{table}");
    assert!(
        table
            .lines()
            .any(|l| l.contains("alpha") && l.contains("399")),
        "{table}"
    );
    assert!(
        table
            .lines()
            .any(|l| l.contains("beta") && l.contains("120")),
        "{table}"
    );

    let csv = run_ok(&["cushions", "--catalog", f.path(), "--format", "csv"]);
    assert!(
        csv.lines().next().unwrap().split(',').any(|h| h == "price"),
        "{csv}"
    );

    // and the catalogue works for frf, whose default is then its first cushion
    let doc = json(&[
        "frf",
        "--catalog",
        f.path(),
        "--format",
        "json",
        "--points",
        "5",
    ]);
    assert_eq!(doc["cushion"], "alpha");
}

#[test]
fn single_cushion_commands_use_the_model_files_cushion() {
    let model = TempFile::new(
        "own-cushion",
        "toml",
        "[model]\nid = \"own\"\ncushion_link = \"pad\"\n\n[[mass]]\nid = \"a\"\nmass_kg = 10.0\n\n\
         [[link]]\nid = \"pad\"\nfrom = \"ground\"\nto = \"a\"\nstiffness_n_per_m = 39478.4176\n\
         damping_n_s_per_m = 10.0\n",
    );
    let path = model.0.to_str().unwrap();
    // k/m = (2π·10 Hz)²: the model's own cushion puts the mode at 10 Hz, Vector's would not.
    let modes: serde_json::Value =
        serde_json::from_str(&run_ok(&["modes", "--model", path, "--format", "json"])).unwrap();
    let f = modes["undamped"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f - 10.0).abs() < 1e-6, "{f}");
    let frf: serde_json::Value = serde_json::from_str(&run_ok(&[
        "frf", "--model", path, "--output", "a", "--points", "2", "--format", "json",
    ]))
    .unwrap();
    assert_eq!(frf["cushion"], "model-cushion");
}
