//! The seating clinic's page: one form in steps (client, where they ride, what matters, the
//! cushions), the answer beside it, and what to keep.
//!
//! The form is turned into the command line's inputs — a client file, a route file, the
//! catalogue as uploaded, and options — and the answer is what `cushionopt report` computes
//! for them (its decision, figures and ranking, cut from the report by their section ids, so the
//! words are the report's own), with the body-mass sweep of `cushionopt plot sweep`. The
//! downloads are that report, the client file (which restores the whole form), and `rank`'s
//! JSON and CSV.
//!
//! Each plain choice maps to the model's parameters as [`CASTERS`], [`TYRES`], [`SURFACES`]
//! and [`SPEEDS`] say, each with its source.

use super::api::{field_of, upload_name_ok};
use super::state::{AppState, Failure};
use crate::cli::{self, CliError};
use askama::Template;
use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};
use cushionopt::design::catalog::Catalog;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::HashMap;

/// The model behind the page: the paper's, with wheels (so caster size matters).
pub const MODEL: &str = "weerapong2021-wheels";

/// Caster diameters offered, inches, as `front-tires.radius`. Source: casters of manual chairs
/// range from about 3 to 9 in (Encyclopaedia Britannica, "wheelchair: components"); 8 in is the
/// model's own (catalog/weerapong2021-wheels.toml), 4–5 in what active users often fit.
/// The radius is given in inches, half the diameter, as the model's `--set` takes it.
pub const CASTERS: [(&str, &str, &str); 4] = [
    ("4in", "4 in (small, active chair)", "2in"),
    ("5in", "5 in", "2.5in"),
    ("6in", "6 in", "3in"),
    ("8in", "8 in (standard, the model's own)", "4in"),
];

/// Tyre types as (key, words, front stiffness N/m, rear stiffness N/m). Pneumatic: the paper's
/// tyres as printed (Weerapong et al. 2021, Table 1: k1f 60 kN/m, k1r 6 kN/m). Solid: an
/// ASSUMPTION, 1.5× (casters) and 2× (rear) stiffer: no measured vertical stiffness of solid
/// wheelchair tyres was found; studies measure their rolling resistance only (Kwarciak et al.
/// 2009, J Rehabil Res Dev 46:931) and describe them as harder than pneumatic ones.
pub const TYRES: [(&str, &str, f64, f64); 2] = [
    ("pneumatic", "pneumatic (air-filled)", 60_000.0, 6_000.0),
    ("solid", "solid (airless)", 90_000.0, 12_000.0),
];

/// The usual surfaces as ISO 8608 classes. Source: ISO 8608's own words for its classes (A very
/// good, B good, C average, D poor); which class a clinic's floor or path is, is an ASSUMPTION
/// of the page, shown beside each choice.
pub const SURFACES: [(&str, &str, char); 4] = [
    ("indoor", "smooth indoor floor", 'A'),
    ("good", "good pavement", 'B'),
    ("worn", "worn pavement", 'C'),
    ("rough", "rough path", 'D'),
];

/// Speeds in words, m/s. ASSUMPTION: round values about the 1 m/s the command line takes by
/// default (everyday propulsion speeds of manual wheelchair users are near 1 m/s).
pub const SPEEDS: [(&str, &str, f64); 3] = [
    ("slow", "slow", 0.6),
    ("usual", "usual", 1.0),
    ("brisk", "brisk", 1.5),
];

/// The objectives in words, with the command line's names.
pub const OBJECTIVES: [(&str, &str, bool); 7] = [
    (
        "head-weighted",
        "Head shaking on this surface (weighted head acceleration)",
        false,
    ),
    ("static-sag", "How far they sink in (static sag)", false),
    (
        "head-peak",
        "Head bounce at the worst frequency (peak transmissibility)",
        false,
    ),
    (
        "seat-weighted",
        "Seat shaking (weighted seat acceleration)",
        false,
    ),
    (
        "cushion-travel",
        "How much the cushion works (r.m.s. travel)",
        false,
    ),
    (
        "seat-vdv-daily",
        "Jolts at the seat over a day of the route (daily VDV)",
        true,
    ),
    (
        "head-a8",
        "Head shaking over a day of the route (A(8))",
        true,
    ),
];

/// The body masses of the sweep "how the pick moves with body mass", kg.
pub const SWEEP: &str = "body-mass=40kg..140kg:11";

/// Uncertainty of the "ranking under uncertainty": the spreads the README's example uses.
pub const UNCERTAINTY: &str = "occupant=15%,cushion=10%";

/// One leg of the route built in the form.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Segment {
    /// `surface`, `curb`, `threshold` or `gaps`.
    pub kind: String,
    /// For a surface: its key in [`SURFACES`].
    pub surface: String,
    /// Length, m (surface, gaps).
    pub length_m: Option<f64>,
    /// Height, mm (curb drop, threshold).
    pub height_mm: Option<f64>,
    /// Gap width, mm.
    pub width_mm: Option<f64>,
    /// Gap spacing, mm.
    pub spacing_mm: Option<f64>,
}

/// An objective ticked, with its weight.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Weighted {
    pub name: String,
    pub weight: f64,
}

/// The whole form, as the page sends it and the client file's `[page]` keeps it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Form {
    pub client_id: String,
    /// The body mass as entered, in `mass_unit`.
    pub body_mass: Option<f64>,
    /// `kg` or `lb`.
    pub mass_unit: String,
    pub caster: String,
    pub caster_tyre: String,
    pub rear_tyre: String,
    /// The current cushion's id ("" for none).
    pub current_cushion: String,
    pub surface: String,
    pub speed: String,
    pub route: Vec<Segment>,
    pub trips_per_day: Option<f64>,
    pub objectives: Vec<Weighted>,
    /// Most sag, mm.
    pub max_sag_mm: Option<f64>,
    /// The catalogue column of the budget, and the budget in its unit.
    pub budget_column: String,
    pub budget: Option<f64>,
    /// The uploaded catalogue's name and text (empty: the built-in seven).
    pub catalog_name: String,
    pub catalog_text: String,
    /// The uploaded catalogue's bytes, in base64, as the page sends every upload (a workbook,
    /// `.xlsx` or `.ods`, is no text); the server reads the format from the name and the bytes
    /// ([`catalog_upload`]). A text catalogue is kept as `catalog_text` in a saved client file.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub catalog_base64: String,
    /// Rank under uncertainty too.
    pub uncertainty: bool,
}

impl Default for Form {
    fn default() -> Form {
        Form {
            client_id: String::new(),
            body_mass: None,
            mass_unit: "kg".into(),
            caster: "8in".into(),
            caster_tyre: "pneumatic".into(),
            rear_tyre: "pneumatic".into(),
            current_cushion: String::new(),
            surface: "worn".into(),
            speed: "usual".into(),
            route: vec![],
            trips_per_day: None,
            objectives: vec![
                Weighted {
                    name: "head-weighted".into(),
                    weight: 1.0,
                },
                Weighted {
                    name: "static-sag".into(),
                    weight: 1.0,
                },
            ],
            max_sag_mm: None,
            budget_column: String::new(),
            budget: None,
            catalog_name: String::new(),
            catalog_text: String::new(),
            catalog_base64: String::new(),
            uncertainty: false,
        }
    }
}

fn at(field: &str, message: impl Into<String>) -> Failure {
    Failure::Input {
        message: message.into(),
        field: field.to_string(),
    }
}

/// A number for a file: shortest round trip, no exponent surprises for the sizes used here.
fn n(x: f64) -> String {
    format!("{x}")
}

fn finite(x: Option<f64>, field: &str, what: &str) -> Result<Option<f64>, Failure> {
    match x {
        Some(v) if !v.is_finite() => Err(at(field, format!("{what} must be a number"))),
        v => Ok(v),
    }
}

/// The command line's inputs the form stands for.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The client file (the client's part, then `[page]`).
    pub client_toml: String,
    /// Options common to every command: model, catalogue, surface, speed, route.
    pub common: Vec<String>,
    /// The chair's changes (`--set` items), the cushion, objectives and weights, for the
    /// commands that take no client file.
    pub explicit: Vec<String>,
    /// The uploads: `client.toml`, the catalogue, `route.toml`.
    pub uploads: HashMap<String, Vec<u8>>,
    /// The upload name of the catalogue, when one was uploaded.
    pub catalog_upload: Option<String>,
    /// The form field of each constraint of the client file, in order.
    pub constraint_fields: Vec<&'static str>,
}

/// The name of the client file among the uploads.
pub const CLIENT_UPLOAD: &str = "client.toml";
/// The name of the route file among the uploads.
pub const ROUTE_UPLOAD: &str = "route.toml";
/// The first line of the route file's first segment, and the lines per segment
/// ([`route_toml`]): an error at a line names its segment.
const ROUTE_FIRST_LINE: usize = 6;
const ROUTE_SEGMENT_LINES: usize = 4;

/// The route file of the form's route.
pub fn route_toml(f: &Form, speed: &str) -> Result<Option<String>, Failure> {
    if f.route.is_empty() {
        return Ok(None);
    }
    let trips = finite(f.trips_per_day, "trips-per-day", "trips a day")?.unwrap_or(1.0);
    let mut t = format!(
        "[route]\nname = \"the client's route\"\ntrips_per_day = {}\nseed = 1\n\n",
        n(trips)
    );
    for (i, s) in f.route.iter().enumerate() {
        let field = format!("route-{i}");
        let need = |x: Option<f64>, what: &str| -> Result<f64, Failure> {
            match finite(x, &field, what)? {
                Some(v) => Ok(v),
                None => Err(at(&field, format!("leg {}: give the {what}", i + 1))),
            }
        };
        let profile = match s.kind.as_str() {
            "surface" => {
                let class = SURFACES
                    .iter()
                    .find(|x| x.0 == s.surface)
                    .map(|x| x.2)
                    .ok_or_else(|| at(&field, format!("leg {}: choose a surface", i + 1)))?;
                format!("iso8608:{class}:{}m", n(need(s.length_m, "length in m")?))
            }
            "curb" => format!(
                "step:-{}mm",
                n(need(s.height_mm, "curb height in mm")?.abs())
            ),
            "threshold" => format!(
                "bump:{}mm:60mm",
                n(need(s.height_mm, "threshold height in mm")?)
            ),
            "gaps" => format!(
                "gaps:{}mm:{}mm:{}m",
                n(need(s.width_mm, "gap width in mm")?),
                n(need(s.spacing_mm, "gap spacing in mm")?),
                n(need(s.length_m, "length in m")?)
            ),
            other => {
                return Err(at(
                    &field,
                    format!(
                        "leg {}: `{other}` is not a kind of leg (surface, curb, threshold, gaps)",
                        i + 1
                    ),
                ))
            }
        };
        t.push_str(&format!(
            "[[segment]]\nprofile = \"{profile}\"\nspeed = \"{speed}\"\n\n"
        ));
    }
    Ok(Some(t))
}

#[derive(Serialize)]
struct ClientPart<'a> {
    id: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    body_mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    current_cushion: Option<&'a str>,
    chair: Vec<String>,
    objectives: Vec<String>,
    constraints: Vec<String>,
    weights: std::collections::BTreeMap<String, f64>,
}

#[derive(Serialize, Deserialize)]
struct PageTable {
    page: Form,
}

/// The chair's changes the form's choices stand for.
pub fn chair(f: &Form) -> Result<Vec<String>, Failure> {
    let caster = CASTERS
        .iter()
        .find(|c| c.0 == f.caster)
        .ok_or_else(|| at("caster", "choose a caster size"))?;
    let tyre = |key: &str, field: &str| {
        TYRES
            .iter()
            .find(|t| t.0 == key)
            .ok_or_else(|| at(field, "choose the tyre type"))
    };
    let front = tyre(&f.caster_tyre, "caster-tyre")?;
    let rear = tyre(&f.rear_tyre, "rear-tyre")?;
    Ok(vec![
        format!("front-tires.radius={}", caster.2),
        format!("front-tires.stiffness={}N/m", n(front.2)),
        format!("rear-tires.stiffness={}N/m", n(rear.3)),
    ])
}

/// The form turned into the command line's inputs.
pub fn inputs(f: &Form) -> Result<Inputs, Failure> {
    let mut uploads = HashMap::new();
    let id = f.client_id.trim();
    if id.is_empty() {
        return Err(at(
            "client-id",
            "give the client's pseudonymous id (for example C-0042); no name is needed",
        ));
    }
    let kg = match finite(f.body_mass, "body-mass", "the body mass")? {
        None => None,
        Some(m) => Some(match f.mass_unit.as_str() {
            "kg" => m,
            // The international pound, exactly.
            "lb" => m * 0.453_592_37,
            _ => return Err(at("mass-unit", "the body mass is in kg or lb")),
        }),
    };
    let speed = SPEEDS
        .iter()
        .find(|s| s.0 == f.speed)
        .ok_or_else(|| at("speed", "choose a speed"))?;
    let speed_text = format!("{}m/s", n(speed.2));
    let surface = SURFACES
        .iter()
        .find(|s| s.0 == f.surface)
        .ok_or_else(|| at("surface", "choose a surface"))?;
    let route = route_toml(f, &speed_text)?;
    if f.objectives.is_empty() {
        return Err(at("objectives", "tick at least one thing that matters"));
    }
    let mut objectives = Vec::new();
    let mut weights = std::collections::BTreeMap::new();
    for o in &f.objectives {
        let Some(known) = OBJECTIVES.iter().find(|x| x.0 == o.name) else {
            return Err(at(
                "objectives",
                format!("`{}` is not an objective of the page", o.name),
            ));
        };
        if known.2 && route.is_none() {
            return Err(at(
                &format!("objective-{}", o.name),
                format!("\u{201c}{}\u{201d} needs the client's route: add its legs under \u{201c}Where they ride\u{201d}, or untick it", known.1),
            ));
        }
        if !(o.weight.is_finite() && o.weight > 0.0) {
            return Err(at(
                &format!("weight-{}", o.name),
                "a weight is a positive number",
            ));
        }
        objectives.push(o.name.clone());
        weights.insert(o.name.clone(), o.weight);
    }
    let mut constraints = Vec::new();
    let mut constraint_fields = Vec::new();
    if let Some(mm) = finite(f.max_sag_mm, "max-sag", "the most sag")? {
        constraints.push(format!("static-sag<={}mm", n(mm)));
        constraint_fields.push("max-sag");
    }
    if let Some(b) = finite(f.budget, "budget", "the budget")? {
        if f.budget_column.is_empty() {
            return Err(at(
                "budget-column",
                "choose the catalogue's price column for the budget",
            ));
        }
        constraints.push(format!("{}<={}", f.budget_column, n(b)));
        constraint_fields.push("budget");
    }
    let chair = chair(f)?;
    let client = ClientPart {
        id,
        body_mass_kg: kg,
        current_cushion: Some(f.current_cushion.trim()).filter(|c| !c.is_empty()),
        chair: chair.clone(),
        objectives: objectives.clone(),
        constraints: constraints.clone(),
        weights: weights.clone(),
    };
    let mut client_toml = String::from(
        "# A client file of cushionopt, saved by its page (`cushionopt serve`): load it there to\n\
         # restore the form. `cushionopt rank|optimize|report --client FILE` reads the client's part;\n\
         # the page's own settings (surface, speed, route, catalogue) follow under [page].\n",
    );
    client_toml.push_str(&toml::to_string(&client).map_err(|e| Failure::Internal(e.to_string()))?);
    client_toml.push('\n');
    // The catalogue uploaded: a text one is kept as text in the saved client file (it reads as
    // the clinic wrote it), a workbook as its bytes in base64.
    let catalog = catalog_upload_of(&f.catalog_name, &f.catalog_text, &f.catalog_base64)?;
    let mut page = f.clone();
    if let Some((name, bytes)) = &catalog {
        if !cushionopt::design::catalog::is_workbook(name) {
            page.catalog_text = String::from_utf8_lossy(bytes).into_owned();
            page.catalog_base64.clear();
        }
    }
    client_toml.push_str(
        &toml::to_string(&PageTable { page }).map_err(|e| Failure::Internal(e.to_string()))?,
    );
    uploads.insert(CLIENT_UPLOAD.to_string(), client_toml.clone().into_bytes());
    let mut common = vec![
        format!("--model={MODEL}"),
        format!("--surface=iso8608:{}", surface.2),
        format!("--speed={speed_text}"),
    ];
    let mut catalog_upload = None;
    if let Some((name, bytes)) = catalog {
        common.push(format!("--catalog={name}"));
        uploads.insert(name.clone(), bytes);
        catalog_upload = Some(name);
    }
    if let Some(r) = route {
        common.push(format!("--route={ROUTE_UPLOAD}"));
        uploads.insert(ROUTE_UPLOAD.to_string(), r.into_bytes());
    }
    let mut explicit: Vec<String> = chair.iter().map(|c| format!("--set={c}")).collect();
    if let Some(c) = client.current_cushion {
        explicit.push(format!("--cushion={c}"));
    }
    explicit.extend(objectives.iter().map(|o| format!("--objective={o}")));
    explicit.extend(
        weights
            .iter()
            .map(|(o, w)| format!("--weight={o}={}", n(*w))),
    );
    Ok(Inputs {
        client_toml,
        common,
        explicit,
        uploads,
        catalog_upload,
        constraint_fields,
    })
}

/// Whether `bytes` begin as a spreadsheet workbook does: a zip archive (`.xlsx`, `.xlsm`,
/// `.xlsb`, `.ods`) or an OLE compound file (`.xls`); the extension a name then needs.
fn workbook_signature(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"PK\x03\x04") {
        Some("xlsx")
    } else if bytes.starts_with(&[0xD0, 0xCF, 0x11, 0xE0, 0xA1, 0xB1, 0x1A, 0xE1]) {
        Some("xls")
    } else {
        None
    }
}

/// An uploaded catalogue as the sandbox keeps it, its format picked from its name and bytes:
/// the upload's name ([`catalog_name`]) and bytes, from the base64 the page sends (or the text
/// of an older client file); `None` for no upload (the built-in seven). Bytes that are a
/// workbook are named as one (a workbook saved as `clinic.csv` is still read as a workbook);
/// other bytes must be UTF-8 text, read by the name's extension or their content. Errors are at
/// the upload's field, `catalog-file`.
pub fn catalog_upload_of(
    given_name: &str,
    text: &str,
    base64: &str,
) -> Result<Option<(String, Vec<u8>)>, Failure> {
    use base64::Engine;
    let mut name = catalog_name(given_name);
    let bytes = if !base64.trim().is_empty() {
        base64::engine::general_purpose::STANDARD
            .decode(base64.trim())
            .map_err(|e| {
                at(
                    "catalog-file",
                    format!("{name}: the upload's bytes are not base64 ({e}); hint: choose the file again"),
                )
            })?
    } else if !text.trim().is_empty() {
        text.as_bytes().to_vec()
    } else {
        return Ok(None);
    };
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Ok(None);
    }
    match workbook_signature(&bytes) {
        Some(ext) if !cushionopt::design::catalog::is_workbook(&name) => {
            let stem = name.rsplit_once('.').map_or(name.as_str(), |(s, _)| s);
            name = format!("{stem}.{ext}");
        }
        Some(_) => {}
        None if cushionopt::design::catalog::is_workbook(&name) => {}
        None => {
            if std::str::from_utf8(&bytes).is_err() {
                return Err(at(
                    "catalog-file",
                    format!(
                        "{name}: the file is neither text (UTF-8) nor a spreadsheet workbook; hint: save it from the \
                         spreadsheet program as .xlsx or .ods, or as CSV (comma-separated, UTF-8)"
                    ),
                ));
            }
        }
    }
    Ok(Some((name, bytes)))
}

/// The catalogue of an upload ([`catalog_upload_of`]), read as the command line reads a file
/// of that name; errors at `catalog-file`.
fn read_catalog(name: &str, bytes: &[u8]) -> Result<Catalog, Failure> {
    let read = if cushionopt::design::catalog::is_workbook(name) {
        Catalog::from_workbook_bytes(bytes, name)
    } else {
        // Checked UTF-8 by catalog_upload_of.
        Catalog::from_str_by_extension(&String::from_utf8_lossy(bytes), name)
    };
    read.map_err(|e| match e {
        cushionopt::error::Error::Input(i) => at("catalog-file", cli::describe(&i)),
        other => Failure::Internal(other.to_string()),
    })
}

/// An upload's name as the sandbox keys it: its last path component, in plain characters, with
/// its extension (which says CSV, TOML or a workbook).
pub fn catalog_name(given: &str) -> String {
    let last = given
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or("")
        .trim()
        .trim_start_matches(['.', '-']);
    let plain: String = last
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "._-()+,".contains(c) {
                c
            } else {
                '_'
            }
        })
        .take(120)
        .collect();
    if upload_name_ok(&plain) && plain != CLIENT_UPLOAD && plain != ROUTE_UPLOAD {
        plain
    } else {
        "catalogue.csv".to_string()
    }
}

/// The form field an error of the command line is about.
pub fn field_for(message: &str, inputs: &Inputs) -> String {
    let head = message.split(": ").next().unwrap_or("");
    let field_word = message
        .split("field `")
        .nth(1)
        .and_then(|r| r.split('`').next())
        .unwrap_or("");
    if head.starts_with(CLIENT_UPLOAD) {
        let root = field_word.split(['[', '.']).next().unwrap_or("");
        if root == "constraints" {
            let k: usize = field_word
                .trim_start_matches("constraints[")
                .trim_end_matches(']')
                .parse()
                .unwrap_or(0);
            return inputs
                .constraint_fields
                .get(k)
                .copied()
                .unwrap_or("max-sag")
                .to_string();
        }
        return match root {
            "id" => "client-id",
            "body_mass_kg" => "body-mass",
            "current_cushion" => "current-cushion",
            "chair" => "chair",
            "objectives" | "weights" => "objectives",
            _ => "client-id",
        }
        .to_string();
    }
    if head.starts_with(ROUTE_UPLOAD) {
        let line: usize = head
            .split(':')
            .nth(1)
            .and_then(|l| l.trim().parse().ok())
            .unwrap_or(0);
        return match line.checked_sub(ROUTE_FIRST_LINE) {
            Some(k) => format!("route-{}", k / ROUTE_SEGMENT_LINES),
            None => "trips-per-day".to_string(),
        };
    }
    if let Some(name) = &inputs.catalog_upload {
        if head.starts_with(name.as_str()) {
            return "catalog-file".to_string();
        }
    }
    match field_of(message, &inputs.uploads).as_str() {
        "catalog" => "catalog-file",
        "cushion" => "current-cushion",
        "body-mass" => "body-mass",
        "constraint" if message.contains("static-sag") => "max-sag",
        "constraint" => "budget",
        "route" | "trips-per-day" => "route",
        "objective" | "weight" => "objectives",
        "set" => "chair",
        "uncertainty" | "samples" | "seed" => "uncertainty",
        _ => "form",
    }
    .to_string()
}

fn command_failure(e: CliError, inputs: &Inputs) -> Failure {
    match e {
        CliError::Input(message) => Failure::Input {
            field: field_for(&message, inputs),
            message,
        },
        CliError::Failure(m) => Failure::Internal(m),
    }
}

/// Runs one command line on the form's uploads, sandboxed.
fn run(argv: Vec<String>, inputs: &Inputs) -> Result<(&'static str, String), Failure> {
    cli::files::sandboxed(inputs.uploads.clone(), || super::api::run_command(&argv))
        .map_err(|e| command_failure(e, inputs))
}

fn argv(command: &str, parts: &[&[String]]) -> Vec<String> {
    let mut v = vec!["cushionopt".to_string(), command.to_string()];
    for p in parts {
        v.extend(p.iter().cloned());
    }
    v
}

/// The report's command line for the form.
pub fn report_argv(inputs: &Inputs, uncertainty: bool) -> Vec<String> {
    let mut extra = vec![format!("--client={CLIENT_UPLOAD}")];
    if uncertainty {
        extra.push(format!("--uncertainty={UNCERTAINTY}"));
    }
    argv("report", &[&extra, &inputs.common])
}

/// `rank`'s command line for the form (the JSON and CSV downloads).
pub fn rank_argv(inputs: &Inputs, uncertainty: bool, format: &str) -> Vec<String> {
    let mut extra = vec![format!("--client={CLIENT_UPLOAD}")];
    if uncertainty {
        extra.push(format!("--uncertainty={UNCERTAINTY}"));
    }
    extra.push(format!("--format={format}"));
    argv("rank", &[&extra, &inputs.common])
}

/// The section `<section id="ID">…</section>` of a report.
pub fn section<'a>(html: &'a str, id: &str) -> Option<&'a str> {
    let start = html.find(&format!("<section id=\"{id}\""))?;
    let end = html[start..].find("</section>")? + start + "</section>".len();
    Some(&html[start..end])
}

/// The answer to a form: the report's decision, figures and ranking, and how the pick moves
/// with body mass.
pub fn answer_html(f: &Form) -> Result<String, Failure> {
    let inputs = inputs(f)?;
    let (_, report) = run(report_argv(&inputs, f.uncertainty), &inputs)?;
    let mut out = String::new();
    for id in ["decision", "figures", "ranking"] {
        let s = section(&report, id)
            .ok_or_else(|| Failure::Internal(format!("the report has no `{id}` section")))?;
        out.push_str(s);
        out.push('\n');
        if id == "decision" {
            out.push_str(&sweep_html(&inputs)?);
        }
    }
    Ok(out)
}

/// How the pick moves with body mass: `plot sweep`'s figure and the picks in a table.
fn sweep_html(inputs: &Inputs) -> Result<String, Failure> {
    let a = argv(
        "whatif",
        &[
            &[format!("--sweep={SWEEP}")],
            &inputs.common,
            &inputs.explicit,
        ],
    );
    let result = cli::files::sandboxed(inputs.uploads.clone(), || -> Result<String, CliError> {
        use clap::Parser;
        let parsed =
            cli::Cli::try_parse_from(&a).map_err(|e| CliError::Input(e.render().to_string()))?;
        let cli::Command::Whatif(w) = parsed.command else {
            return Err(CliError::Failure("not a whatif".into()));
        };
        let spec = w.sweep.clone().unwrap_or_default();
        let (study, scenario) = cli::whatif_cmd::body_mass_study(&w.model, &w.objectives, &spec)?;
        let svg = cushionopt::present::sweep_figure::body_mass_sweep(&study, &scenario.catalog)?;
        Ok(sweep_section(&study, &scenario.catalog, &svg))
    });
    result.map_err(|e| command_failure(e, inputs))
}

fn sweep_section(
    study: &cushionopt::study::whatif::BodyMassStudy,
    catalog: &Catalog,
    svg: &str,
) -> String {
    use cushionopt::present::report::escape;
    let mut rows = String::new();
    let mut last: Option<usize> = None;
    for r in &study.rows {
        let Some(pick) = r.ranking.first() else {
            continue;
        };
        if last != Some(pick.cushion) {
            rows.push_str(&format!(
                "<tr><td>{} kg</td><td class=\"l\">{}</td></tr>",
                cushionopt::units::significant(r.body_mass_kg, 3),
                escape(&catalog.cushions[pick.cushion].name)
            ));
            last = Some(pick.cushion);
        }
    }
    format!(
        "<section id=\"sweep\"><h2>How the pick moves with body mass</h2>\
         <p>The compromise pick of the same objectives and weights at body masses from 40 to 140 kg \
         (the limits are not applied here). The table lists the mass from which each pick leads.</p>\
         <table><thead><tr><th>from</th><th class=\"l\">pick</th></tr></thead><tbody>{rows}</tbody></table>\
         <figure>{svg}<figcaption>Each cushion's objectives against body mass (<code>cushionopt plot sweep --sweep {SWEEP}</code>).</figcaption></figure></section>"
    )
}

fn form_of(body: &[u8]) -> Result<Form, Failure> {
    serde_json::from_slice(body).map_err(|e| at("form", format!("the form could not be read: {e}")))
}

/// `POST /page/answer`: the answer's HTML for the form.
pub async fn answer(State(state): State<AppState>, body: Bytes) -> Result<Response, Failure> {
    let form = form_of(&body)?;
    let html = state.pool.run(move || answer_html(&form)).await?;
    Ok(axum::Json(json!({"html": html})).into_response())
}

/// `POST /page/download/WHAT`: the report (HTML), the client file (TOML), or rank's JSON or
/// CSV, as a file to keep.
pub async fn download(
    State(state): State<AppState>,
    Path(what): Path<String>,
    body: Bytes,
) -> Result<Response, Failure> {
    let form = form_of(&body)?;
    let name = |ext: &str| {
        let id: String = form
            .client_id
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
            .collect();
        format!(
            "cushionopt-{}.{ext}",
            if id.is_empty() { "client" } else { &id }
        )
    };
    let (kind, file, text) = match what.as_str() {
        "client" => {
            let i = inputs(&form)?;
            (
                "application/toml; charset=utf-8",
                name("toml"),
                i.client_toml,
            )
        }
        "report" | "json" | "csv" => {
            let what2 = what.clone();
            let form2 = form.clone();
            let (kind, text) = state
                .pool
                .run(move || {
                    let i = inputs(&form2)?;
                    let a = match what2.as_str() {
                        "report" => report_argv(&i, form2.uncertainty),
                        fmt => rank_argv(&i, form2.uncertainty, fmt),
                    };
                    run(a, &i)
                })
                .await?;
            let ext = match what.as_str() {
                "report" => "html",
                e => e,
            };
            (
                kind,
                name(&format!(
                    "{}{ext}",
                    if ext == "html" { "report." } else { "rank." }
                )),
                text,
            )
        }
        _ => return Err(Failure::NotFound("no such download".into())),
    };
    Ok((
        [
            (header::CONTENT_TYPE, kind.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{file}\""),
            ),
        ],
        text,
    )
        .into_response())
}

/// An uploaded file: its name and its text, or its bytes in base64 (a catalogue).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Upload {
    name: String,
    #[serde(default)]
    text: String,
    #[serde(default)]
    base64: String,
}

/// `POST /page/catalog`: an uploaded catalogue (CSV, TOML or a workbook, from its name and
/// bytes) checked, with its cushions and numeric columns (for the current cushion and the
/// budget), or the error at the upload.
pub async fn catalog(body: Bytes) -> Result<Response, Failure> {
    let u: Upload = serde_json::from_slice(&body)
        .map_err(|e| at("catalog-file", format!("the upload could not be read: {e}")))?;
    let catalog = match catalog_upload_of(&u.name, &u.text, &u.base64)? {
        None => Catalog::built_in(),
        Some((name, bytes)) => read_catalog(&name, &bytes)?,
    };
    Ok(axum::Json(catalog_summary(&catalog)).into_response())
}

fn catalog_summary(catalog: &Catalog) -> serde_json::Value {
    let cushions: Vec<_> = catalog
        .cushions
        .iter()
        .map(|c| json!({"id": c.id, "name": c.name}))
        .collect();
    json!({"cushions": cushions, "count": catalog.cushions.len(),
           "numeric_columns": cushionopt::present::envelope::numeric_extra_fields(catalog)})
}

/// `POST /page/client`: a client file read back into the form (its `[page]`, checked against
/// its client part), or the error at the upload.
pub async fn load_client(body: Bytes) -> Result<Response, Failure> {
    let u: Upload = serde_json::from_slice(&body)
        .map_err(|e| at("client-file", format!("the upload could not be read: {e}")))?;
    let form = client_form(&u.text, &catalog_name(&u.name))?;
    Ok(axum::Json(form).into_response())
}

/// The form a client file restores: its `[page]` table; a client file written by hand (no
/// `[page]`) fills what it says (id, body mass, current cushion, objectives, weights, sag limit).
pub fn client_form(text: &str, name: &str) -> Result<Form, Failure> {
    let (client_text, page_text) = cli::client_args::split_page(text);
    let client = cushionopt::study::client::ClientFile::from_toml_str(client_text, name).map_err(
        |e| match e {
            cushionopt::error::Error::Input(i) => at("client-file", cli::describe(&i)),
            other => Failure::Internal(other.to_string()),
        },
    )?;
    if let Some(page) = page_text {
        let p: PageTable = toml::from_str(page).map_err(|e| {
            at(
                "client-file",
                format!("{name}: the [page] table: {}", e.message()),
            )
        })?;
        let mut form = p.page;
        // The client's part wins where it says something (it may have been edited by hand).
        form.client_id = client.id.clone();
        return Ok(form);
    }
    let mut form = Form {
        client_id: client.id.clone(),
        body_mass: client.body_mass_kg,
        current_cushion: client.current_cushion.map(|c| c.value).unwrap_or_default(),
        ..Form::default()
    };
    if !client.objectives.is_empty() {
        form.objectives = client
            .objectives
            .iter()
            .map(|o| Weighted {
                weight: client
                    .weights
                    .iter()
                    .find(|w| w.value.0 == o.value)
                    .map_or(1.0, |w| w.value.1),
                name: o.value.clone(),
            })
            .collect();
    }
    for c in &client.constraints {
        if let Some(mm) = c
            .value
            .strip_prefix("static-sag<=")
            .and_then(|v| v.strip_suffix("mm"))
            .and_then(|v| v.trim().parse().ok())
        {
            form.max_sag_mm = Some(mm);
        }
    }
    Ok(form)
}

/// The page.
#[derive(Template)]
#[template(path = "page.html")]
struct PageTemplate<'a> {
    version: &'a str,
    casters: Vec<(&'a str, &'a str)>,
    tyres: Vec<(&'a str, &'a str, String)>,
    surfaces: Vec<(&'a str, String)>,
    speeds: Vec<(&'a str, String)>,
    objectives: Vec<(&'a str, &'a str, bool, bool)>,
    cushions: Vec<(String, String)>,
}

/// `GET /`: the page, the built-in catalogue in its lists.
pub async fn index() -> Result<Response, Failure> {
    let built_in = Catalog::built_in();
    let defaults = Form::default();
    let page = PageTemplate {
        version: cushionopt::VERSION,
        casters: CASTERS.iter().map(|c| (c.0, c.1)).collect(),
        tyres: TYRES
            .iter()
            .map(|t| {
                (
                    t.0,
                    t.1,
                    format!("casters {} kN/m, rear {} kN/m", t.2 / 1000.0, t.3 / 1000.0),
                )
            })
            .collect(),
        surfaces: SURFACES
            .iter()
            .map(|s| (s.0, format!("{} (ISO 8608 class {})", s.1, s.2)))
            .collect(),
        speeds: SPEEDS
            .iter()
            .map(|s| (s.0, format!("{} ({} m/s)", s.1, s.2)))
            .collect(),
        objectives: OBJECTIVES
            .iter()
            .map(|o| {
                (
                    o.0,
                    o.1,
                    o.2,
                    defaults.objectives.iter().any(|d| d.name == o.0),
                )
            })
            .collect(),
        cushions: built_in
            .cushions
            .iter()
            .map(|c| (c.id.clone(), c.name.clone()))
            .collect(),
    };
    let html = page
        .render()
        .map_err(|e| Failure::Internal(format!("the page could not be drawn: {e}")))?;
    Ok(Html(html).into_response())
}
