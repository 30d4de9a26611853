//! The library's layering, checked on its source: no string outside the command line names a
//! flag (front ends map `error::Input` to their own words), no module of the numerical core
//! reaches up into presentation, every module uses only the stages before its own, no two files
//! use each other, and the JSON envelope is built once, in the library.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source tree") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The library's source files: everything under src/ but the command line.
fn library_files() -> Vec<PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files
        .into_iter()
        .filter(|p| {
            // The front ends of the binary: the command line and the web page.
            !p.starts_with(src.join("cli"))
                && !p.starts_with(src.join("serve"))
                && !p.ends_with("main.rs")
        })
        .collect()
}

/// The string literals on a line of code (comments skipped; escaped quotes handled).
fn string_literals(line: &str) -> Vec<String> {
    let code = line.trim_start();
    if code.starts_with("//") {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut chars = code.chars().peekable();
    let mut current: Option<String> = None;
    while let Some(c) = chars.next() {
        match (&mut current, c) {
            (None, '/') if chars.peek() == Some(&'/') => break,
            (None, '"') => current = Some(String::new()),
            (Some(s), '\\') => {
                s.push(c);
                if let Some(n) = chars.next() {
                    s.push(n);
                }
            }
            (Some(_), '"') => out.push(current.take().expect("inside a literal")),
            (Some(s), c) => s.push(c),
            (None, _) => {}
        }
    }
    out
}

/// Whether a literal spells a long flag: `--` followed by a letter, not inside a word.
fn names_a_flag(literal: &str) -> bool {
    let b = literal.as_bytes();
    (0..b.len().saturating_sub(2)).any(|i| {
        b[i] == b'-'
            && b[i + 1] == b'-'
            && b[i + 2].is_ascii_lowercase()
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'-'))
    })
}

#[test]
fn no_library_string_names_a_flag() {
    let mut found = Vec::new();
    for path in library_files() {
        let text = std::fs::read_to_string(&path).expect("readable");
        for (n, line) in text.lines().enumerate() {
            for literal in string_literals(line) {
                if names_a_flag(&literal) {
                    found.push(format!("{}:{}: \"{literal}\"", path.display(), n + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "library strings that name command-line flags (use error::Input and let the front end \
         name it):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_flag_detector_detects() {
    assert!(names_a_flag("give --fmin in Hz"));
    assert!(names_a_flag("--set"));
    assert!(!names_a_flag("a -- b"));
    assert!(!names_a_flag("x--y"));
    assert_eq!(
        string_literals(r#"f("a \"--x\"", "b") // "--c""#),
        ["a \\\"--x\\\"", "b"]
    );
}

#[test]
fn the_numerical_core_does_not_reach_into_presentation() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for path in library_files() {
        if path.starts_with(src.join("present")) {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        assert!(
            !text.contains("crate::present"),
            "{} uses crate::present: presentation comes last in the flow",
            path.display()
        );
    }
}

/// The places in `text` where `Location::new(` takes a string literal (outside comments and
/// test modules), as (line, call).
fn literal_locations(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break; // test modules come last in a file
        }
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(i) = rest.find("Location::new(") {
            let after = rest[i + "Location::new(".len()..].trim_start();
            if after.starts_with('"') || after.starts_with("r\"") || after.starts_with("r#\"") {
                out.push((n + 1, code.to_string()));
            }
            rest = &rest[i + 1..];
        }
    }
    out
}

#[test]
fn no_library_location_is_a_bare_string() {
    // A named input is an `error::Input` (`Location::of`, `Location::given`), so every front end
    // maps it to its own words; `Location::new` is for files and other sources named by a value.
    let mut found = Vec::new();
    for path in library_files() {
        let text = std::fs::read_to_string(&path).expect("readable");
        for (line, call) in literal_locations(&text) {
            found.push(format!("{}:{line}: {call}", path.display()));
        }
    }
    assert!(
        found.is_empty(),
        "library locations given as bare strings (name the input with error::Input):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_location_detector_detects() {
    assert_eq!(
        literal_locations("x.at(Location::new(\"sample_rate_hz\"))").len(),
        1
    );
    assert!(literal_locations("x.at(Location::new(source).line(3))").is_empty());
    assert!(literal_locations("// Location::new(\"a\")").is_empty());
    assert!(literal_locations("#[cfg(test)]\nLocation::new(\"a\")").is_empty());
}

/// The library's stages in the order data flows through them (docs/architecture.md): a module
/// may use only the modules of earlier stages (and its own).
const STAGES: &[&[&str]] = &[
    &["error"],
    &["units", "simd"],
    &["model"],
    &["work"],
    &["load"],
    &["response"],
    &["exposure"],
    &["objective"],
    &["design"],
    &["identify"],
    &["study"],
    &["present"],
    &["prelude"],
];

fn stage_of(module: &str) -> Option<usize> {
    STAGES.iter().position(|s| s.contains(&module))
}

/// The lines of code of a file with their line index from 0, trimmed, without comments (whole
/// comment lines, and a trailing ` //` comment), up to its test modules (which come last).
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .map(str::trim_start)
        .enumerate()
        .take_while(|(_, code)| !code.starts_with("#[cfg(test)]"))
        .filter(|(_, code)| !code.starts_with("//"))
        .map(|(n, code)| (n, code.split(" //").next().unwrap_or(code)))
}

/// The top-level modules `text` names as `crate::name` outside comments and test modules, each
/// with its first line.
fn crate_edges(text: &str) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for (n, code) in code_lines(text) {
        for (at, _) in code.match_indices("crate::") {
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue; // `cushionopt_crate::`, not this crate
            }
            let name: String = code[at + "crate::".len()..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                .collect();
            if !name.is_empty() && !out.iter().any(|(m, _)| *m == name) {
                out.push((name, n + 1));
            }
        }
    }
    out
}

#[test]
fn every_module_uses_only_earlier_stages() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    for path in library_files() {
        let relative = path.strip_prefix(&src).expect("under src");
        let module = relative
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .expect("a file name")
            .trim_end_matches(".rs")
            .to_string();
        if module == "lib" {
            continue; // the crate root declares every module
        }
        let Some(stage) = stage_of(&module) else {
            found.push(format!("{module}: a module without a stage in STAGES"));
            continue;
        };
        let text = std::fs::read_to_string(&path).expect("readable");
        for (used, line) in crate_edges(&text) {
            match stage_of(&used) {
                Some(s) if s < stage || used == module => {}
                Some(_) => found.push(format!(
                    "{}:{line}: `{module}` uses `crate::{used}`, a later stage",
                    relative.display()
                )),
                // Crate-root items (`crate::VERSION`, `crate::STANDARD_GRAVITY_M_S2`).
                None if used.chars().all(|c| !c.is_ascii_lowercase()) => {}
                None => found.push(format!(
                    "{}:{line}: `crate::{used}` is not a module in STAGES",
                    relative.display()
                )),
            }
        }
    }
    assert!(
        found.is_empty(),
        "the stage order (data flows one way; move the item to the stage that owns it):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_stage_detector_detects() {
    let edges = crate_edges(
        "use crate::model::Model;\nlet x = crate::units::significant(1.0, 2); crate::model::f();\n// crate::present\n#[cfg(test)]\nuse crate::study;",
    );
    assert_eq!(edges, [("model".to_string(), 1), ("units".to_string(), 2)]);
    assert!(crate_edges("use cushionopt_crate::x;").is_empty());
    assert!(stage_of("model") < stage_of("load") && stage_of("study") < stage_of("present"));
}

/// Every Rust file of the front ends and the library outside `src/present/`, and of the Python
/// package's bindings: where no document may build its own envelope.
fn files_outside_present() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    rust_files(&root.join("python").join("src"), &mut files);
    files
        .into_iter()
        .filter(|p| !p.starts_with(root.join("src").join("present")))
        .collect()
}

/// The places in `text` (outside comments and test modules) that spell a key of the JSON
/// envelope: a `"schema"` or `"cushionopt_version"` literal (a `json!` object's key, a map
/// insert), a `cushionopt_version` field, or the package version read by hand.
fn envelope_spellings(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.trim_start();
        if code.starts_with("#[cfg(test)]") {
            break; // test modules come last in a file
        }
        if code.starts_with("//") {
            continue;
        }
        let code = code.split(" //").next().unwrap_or(code);
        let literal = string_literals(code)
            .iter()
            .any(|l| l == "schema" || l == "cushionopt_version");
        if literal || code.contains("cushionopt_version") || code.contains("CARGO_PKG_VERSION") {
            out.push((n + 1, code.to_string()));
        }
    }
    out
}

#[test]
fn the_json_envelope_is_built_once_in_the_library() {
    // `present::envelope` builds `schema`, `cushionopt_version`, `inputs` and `units` for every
    // document; the command line, the page and the Python bindings only say what the inputs were.
    let mut found = Vec::new();
    for path in files_outside_present() {
        // The test modules of the page read documents back.
        if path.ends_with("tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        for (line, code) in envelope_spellings(&text) {
            // The one place the version is read: the library's `VERSION`.
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            if path == root.join("src").join("lib.rs") && code.contains("pub const VERSION") {
                continue;
            }
            found.push(format!("{}:{line}: {code}", path.display()));
        }
    }
    assert!(
        found.is_empty(),
        "documents that build their own envelope (use cushionopt::present::envelope: \
         `document`, or an `Envelope` as a `#[serde(flatten)]` field):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_envelope_detector_detects() {
    let hits = |t: &str| envelope_spellings(t).len();
    assert_eq!(
        hits(r#"let doc = json!({"schema": "cushionopt.x/1", "v": 1});"#),
        1
    );
    assert_eq!(hits(r#"m.insert("cushionopt_version".into(), v);"#), 1);
    assert_eq!(hits("    cushionopt_version: &'static str,"), 1);
    assert_eq!(hits(r#"version: env!("CARGO_PKG_VERSION"),"#), 1);
    assert_eq!(hits(r#"assert_eq!(doc["schemas"], 1); // "schema""#), 0);
    assert_eq!(hits("// \"schema\": built by the library"), 0);
    assert_eq!(hits("#[cfg(test)]\nlet x = json!({\"schema\": 1});"), 0);
}

/// The module path of a source file under src/: `design/optimize/problem.rs` is
/// design::optimize::problem, a `mod.rs` names its folder, lib.rs and main.rs the crate root.
fn module_of(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if matches!(
        parts.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        parts.pop();
    }
    parts
}

/// The module paths `text` (the file of module `me`) names through `crate::` or `super::`,
/// outside comments and test modules, resolved to absolute paths (not yet to files).
fn module_uses(text: &str, me: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (_, code) in code_lines(text) {
        for start in ["crate::", "super::"] {
            for (at, _) in code.match_indices(start) {
                let before = code[..at].chars().next_back();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                    continue; // `cushionopt_crate::`, or a `super::` inside a longer path
                }
                let path: String = code[at..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                    .collect();
                let mut parts: Vec<&str> = path.split("::").filter(|p| !p.is_empty()).collect();
                let mut base: Vec<String> = Vec::new();
                if parts.first() == Some(&"super") {
                    base = me.to_vec();
                    while parts.first() == Some(&"super") {
                        base.pop();
                        parts.remove(0);
                    }
                } else {
                    parts.remove(0); // `crate`
                }
                base.extend(parts.iter().map(|p| p.to_string()));
                out.push(base);
            }
        }
    }
    out
}

/// A cycle of files that use each other (as `a → b → … → a`), if there is one.
fn file_cycle(edges: &[Vec<usize>], names: &[String]) -> Option<String> {
    // Depth-first search with the path on a stack: 0 unvisited, 1 on the path, 2 done.
    fn visit(v: usize, edges: &[Vec<usize>], state: &mut [u8], path: &mut Vec<usize>) -> bool {
        state[v] = 1;
        path.push(v);
        for &w in &edges[v] {
            if state[w] == 1 {
                path.push(w);
                return true;
            }
            if state[w] == 0 && visit(w, edges, state, path) {
                return true;
            }
        }
        path.pop();
        state[v] = 2;
        false
    }
    let mut state = vec![0u8; edges.len()];
    for v in 0..edges.len() {
        let mut path = Vec::new();
        if state[v] == 0 && visit(v, edges, &mut state, &mut path) {
            let last = *path.last().expect("a cycle ends where it started");
            let from = path.iter().position(|&x| x == last).expect("on the path");
            let cycle: Vec<&str> = path[from..].iter().map(|&i| names[i].as_str()).collect();
            return Some(cycle.join(" → "));
        }
    }
    None
}

/// The files of src/ (the library and the binary's front ends) and which files each uses.
fn file_graph(files: &[(String, String)]) -> (Vec<String>, Vec<Vec<usize>>) {
    let modules: Vec<Vec<String>> = files
        .iter()
        .map(|(name, _)| module_of(Path::new(name)))
        .collect();
    let edges = files
        .iter()
        .enumerate()
        .map(|(i, (_, text))| {
            let mut to: Vec<usize> = Vec::new();
            for used in module_uses(text, &modules[i]) {
                // The file is the longest prefix of the path that is a module with a file.
                let target = (1..=used.len())
                    .rev()
                    .find_map(|n| modules.iter().position(|m| *m == used[..n]));
                if let Some(t) = target {
                    if t != i && !to.contains(&t) {
                        to.push(t);
                    }
                }
            }
            to.sort_unstable();
            to
        })
        .collect();
    (files.iter().map(|(n, _)| n.clone()).collect(), edges)
}

#[test]
fn no_two_files_use_each_other() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut paths = Vec::new();
    rust_files(&src, &mut paths);
    paths.sort();
    let files: Vec<(String, String)> = paths
        .iter()
        .map(|p| {
            let name = p
                .strip_prefix(&src)
                .expect("under src")
                .display()
                .to_string();
            (name, std::fs::read_to_string(p).expect("readable"))
        })
        .collect();
    let (names, edges) = file_graph(&files);
    assert!(
        edges.iter().map(Vec::len).sum::<usize>() > 100,
        "the file graph was read"
    );
    if let Some(cycle) = file_cycle(&edges, &names) {
        panic!("files that use each other (move what both need into a file both can use): {cycle}");
    }
}

#[test]
fn the_file_cycle_detector_detects() {
    let file = |name: &str, text: &str| (name.to_string(), text.to_string());
    let cyclic = [
        file(
            "design/optimize/problem.rs",
            "use super::route_model::RouteModel;",
        ),
        file(
            "design/optimize/route_model.rs",
            "use super::problem::Problem;",
        ),
        file("design/optimize/mod.rs", "pub mod problem;"),
    ];
    let (names, edges) = file_graph(&cyclic);
    let cycle = file_cycle(&edges, &names).expect("a cycle");
    assert!(
        cycle.contains("problem.rs") && cycle.contains("route_model.rs"),
        "{cycle}"
    );
    let layered = [
        file(
            "model/mod.rs",
            "use crate::units::significant; // crate::study",
        ),
        file(
            "units.rs",
            "pub fn significant() {}\n#[cfg(test)]\nuse crate::model::Model;",
        ),
        file(
            "study/rank.rs",
            "use super::super::model::Model; use crate::units;",
        ),
    ];
    let (names, edges) = file_graph(&layered);
    assert_eq!(edges, [vec![1], vec![], vec![0, 1]]);
    assert!(file_cycle(&edges, &names).is_none());
}
