//! Helpers shared by the command-line tests: run the built binary and capture what it printed;
//! and the scenario a library study takes.
#![allow(dead_code)] // each test file uses the helpers it needs

use cushionopt::design::catalog::{Catalog, Cushion};
use cushionopt::load::profile::Segment;
use cushionopt::model::Model;
use cushionopt::study::simulate::{simulate_cushions, SimulateOptions, TimeResponse};
use cushionopt::study::Scenario;
use std::path::PathBuf;
use std::process::Command;

/// The scenario of `model` with its own cushion and no changes, ranking `catalog`: what a
/// library study takes first.
pub fn scenario(model: &Model, catalog: &Catalog) -> Scenario {
    Scenario::new(model.clone(), catalog.clone(), None, &[])
        .expect("a model and a catalogue make a scenario")
}

/// The time-domain study of `model` with `cushion` in place of its own: `simulate_cushions` on a
/// scenario of the model (no changes), for that one cushion.
pub fn simulate_with(
    model: &Model,
    cushion: &Cushion,
    profile: &[Segment],
    speed_m_s: f64,
    options: &SimulateOptions,
) -> cushionopt::error::Result<TimeResponse> {
    let scenario = Scenario::new(model.clone(), Catalog::built_in(), None, &[])?;
    let mut one = simulate_cushions(
        &scenario,
        std::slice::from_ref(cushion),
        profile,
        speed_m_s,
        options,
    )?;
    Ok(one.remove(0))
}

/// Runs `cushionopt ARGS` and returns (exit code, stdout, stderr).
pub fn run(args: &[&str]) -> (i32, String, String) {
    run_in(None, args)
}

/// Runs `cushionopt ARGS` in `dir` (the current directory when `None`).
pub fn run_in(dir: Option<&std::path::Path>, args: &[&str]) -> (i32, String, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cushionopt"));
    command.args(args);
    if let Some(d) = dir {
        command.current_dir(d);
    }
    let out = command.output().expect("the cushionopt binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs a command that must succeed and returns its stdout.
pub fn run_ok(args: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 0, "cushionopt {args:?} failed:\n{stderr}");
    stdout
}

/// Runs a command that must succeed and parses its stdout as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&run_ok(args)).expect("valid JSON")
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cushionopt-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Runs a command that must be refused as bad input (exit 2, nothing on stdout) and returns
/// its stderr, for the test to check the message.
pub fn refused(args: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 2, "cushionopt {args:?} was not refused:\n{stderr}");
    assert!(stdout.is_empty(), "cushionopt {args:?} printed:\n{stdout}");
    stderr
}

/// A figure's legend entries and the stroke of each: (entry text, the colour of the legend's
/// line sample, the number of pieces it is drawn in: 1 solid, more dashed or dotted). A sample
/// is the polyline (or polylines) drawn just before its text, as the figures draw them.
pub fn legend_strokes(svg: &str) -> Vec<(String, String, usize)> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let mut pieces: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        if n.has_tag_name("polyline") {
            // The sample's pieces are short (two points each); a curve or a grid line resets.
            let points = n
                .attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .count();
            if points == 2 {
                pieces.push(n.attribute("stroke").unwrap_or("").to_ascii_lowercase());
            } else {
                pieces.clear();
            }
        } else if n.has_tag_name("text") {
            if let (Some(last), Some(text)) = (pieces.last(), n.text()) {
                let same = pieces.iter().rev().take_while(|p| *p == last).count();
                out.push((text.trim().to_string(), last.clone(), same));
            }
            pieces.clear();
        }
    }
    out
}

/// The legend's stroke of each cushion named in it (the names of an entry "A = B" each).
pub fn cushion_strokes(
    svg: &str,
    names: &[String],
) -> std::collections::BTreeMap<String, (String, usize)> {
    let mut out = std::collections::BTreeMap::new();
    for (text, colour, pieces) in legend_strokes(svg) {
        for name in text.split(" = ") {
            if names.iter().any(|n| n == name) {
                out.insert(name.to_string(), (colour.clone(), pieces));
            }
        }
    }
    out
}

/// Each `<svg>…</svg>` of an HTML page, from the `<figure id="ID">` that holds it.
pub fn figure_svg<'a>(html: &'a str, id: &str) -> &'a str {
    let at = html
        .find(&format!("<figure id=\"{id}\""))
        .unwrap_or_else(|| panic!("no figure {id}"));
    let start = at + html[at..].find("<svg").unwrap();
    let end = start + html[start..].find("</svg>").unwrap() + "</svg>".len();
    &html[start..end]
}
