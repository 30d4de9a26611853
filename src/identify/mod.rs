//! Cushions from measurements: a stiffness k and a damping c identified from the tests real
//! cushions are given — the ISO 16840-2 (RESNA WC-3 section 2) impact damping test, as a whole
//! record or as its published summary, a load–deflection (hysteresis) test, and a shaker
//! record's transmissibility (a mass on the cushion, or the seat pad in the chair) — so that a
//! clinic's own cushions can be ranked and designed against like the paper's seven.
//!
//! Each form returns the pair with its 95 % intervals, the residual and what the pair means at
//! the test's mass (natural frequency, damping ratio), and [`CatalogRow`] turns it into a
//! catalogue row with its provenance (method, source, test mass, date). [`Identified`] is the
//! body of the identification's document (`identify`'s JSON), with the unit of each field.

pub mod drop;
pub mod load_deflection;
pub mod transmissibility;

use crate::error::{InputError, Location, Result};
pub use drop::Estimate;
use serde::{Serialize, Serializer};

/// Reads named numeric columns of a CSV record: the header's names are matched exactly (after
/// trimming); `wanted` lists the alternatives for each column with the scale that makes SI of
/// them (`("accel_g", g)`, `("accel_m_s2", 1.0)`). Returns the columns in `wanted`'s order and
/// each row's 1-based line in the file.
pub fn read_columns(
    text: &str,
    source: &str,
    wanted: &[&[(&str, f64)]],
) -> std::result::Result<(Vec<Vec<f64>>, Vec<usize>), InputError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err(InputError::new("the record is empty")
            .at(Location::new(source))
            .hint("give a CSV file with a header line and one row per sample"));
    };
    let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let mut index = Vec::new();
    let mut found = Vec::new();
    for alternatives in wanted {
        let hit = alternatives.iter().find_map(|(name, scale)| {
            names
                .iter()
                .position(|n| n == name)
                .map(|i| (i, *name, *scale))
        });
        let Some((i, name, scale)) = hit else {
            let options: Vec<&str> = alternatives.iter().map(|(n, _)| *n).collect();
            return Err(InputError::new(format!(
                "the record has no column {}",
                options
                    .iter()
                    .map(|o| format!("`{o}`"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ))
            .at(Location::new(source).line(hl + 1))
            .hint(format!(
                "name the columns in the header line; found: {}",
                names.join(", ")
            )));
        };
        index.push((i, scale));
        found.push(name.to_string());
    }
    let mut columns = vec![Vec::new(); wanted.len()];
    let mut line_numbers = Vec::new();
    for (ln, line) in lines {
        line_numbers.push(ln + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        for (c, &(i, scale)) in index.iter().enumerate() {
            let Some(cell) = cells.get(i) else {
                return Err(InputError::new(format!(
                    "line {} has {} fields, the header {}",
                    ln + 1,
                    cells.len(),
                    names.len()
                ))
                .at(Location::new(source).line(ln + 1))
                .hint("give every row as many fields as the header"));
            };
            let v: f64 = cell.parse().map_err(|_| {
                InputError::new(format!("`{cell}` is not a number"))
                    .at(Location::new(source).line(ln + 1).field(found[c].clone()))
                    .hint(
                        "write plain decimal numbers (a point for decimals, no units in the cells)",
                    )
            })?;
            if !v.is_finite() {
                return Err(InputError::new(format!("`{cell}` is not a finite number"))
                    .at(Location::new(source).line(ln + 1).field(found[c].clone()))
                    .hint("remove or repair the sample"));
            }
            columns[c].push(v * scale);
        }
    }
    Ok((columns, line_numbers))
}

/// Reads a drop-test record: `time_s` and `accel_g` or `accel_m_s2`.
pub fn read_drop_record(text: &str, source: &str) -> Result<drop::DropRecord> {
    let g = crate::STANDARD_GRAVITY_M_S2;
    let (mut cols, lines) = read_columns(
        text,
        source,
        &[&[("time_s", 1.0)], &[("accel_g", g), ("accel_m_s2", 1.0)]],
    )?;
    let accel_m_s2 = cols.pop().expect("two columns");
    let times_s = cols.pop().expect("two columns");
    Ok(drop::DropRecord {
        source: source.to_string(),
        times_s,
        accel_m_s2,
        lines,
    })
}

/// Reads a shaker record: `time_s`, the base (`base_z_m_s2`, or `frame_z_m_s2` in the chair) and
/// the top (`top_z_m_s2`, or `seat_z_m_s2` on the seat pad), m/s².
pub fn read_shaker_record(text: &str, source: &str) -> Result<transmissibility::ShakerRecord> {
    let (mut cols, lines) = read_columns(
        text,
        source,
        &[
            &[("time_s", 1.0)],
            &[("base_z_m_s2", 1.0), ("frame_z_m_s2", 1.0)],
            &[("top_z_m_s2", 1.0), ("seat_z_m_s2", 1.0)],
        ],
    )?;
    let top_m_s2 = cols.pop().expect("three columns");
    let base_m_s2 = cols.pop().expect("three columns");
    let times_s = cols.pop().expect("three columns");
    Ok(transmissibility::ShakerRecord {
        source: source.to_string(),
        times_s,
        base_m_s2,
        top_m_s2,
        lines,
    })
}

/// How a cushion was identified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// A whole impact damping record.
    DropTest,
    /// An impact damping test's published summary.
    DropTestSummary,
    /// A load–deflection (hysteresis) test.
    LoadDeflection,
    /// A shaker record of a mass on the cushion.
    Transmissibility,
    /// A shaker record of the seat pad in the chair.
    SeatPad,
}

impl Method {
    /// Its name in a catalogue's `method` column.
    pub fn name(self) -> &'static str {
        match self {
            Method::DropTest => "drop-test",
            Method::DropTestSummary => "drop-test-summary",
            Method::LoadDeflection => "load-deflection",
            Method::Transmissibility => "transmissibility",
            Method::SeatPad => "transmissibility-in-chair",
        }
    }

    /// The unit of each numeric field of its document, by field name ("1" for a ratio).
    pub fn units(self) -> Vec<(&'static str, &'static str)> {
        match self {
            Method::DropTest | Method::DropTestSummary => [CUSHION_UNITS, DROP_TEST_UNITS].concat(),
            Method::Transmissibility | Method::SeatPad => {
                [CUSHION_UNITS, DROP_TEST_UNITS, TRANSMISSIBILITY_UNITS].concat()
            }
            Method::LoadDeflection => LOAD_DEFLECTION_UNITS.to_vec(),
        }
    }
}

/// As a document writes it: its name ([`Method::name`]).
impl Serialize for Method {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// The units of the identified pair.
const CUSHION_UNITS: &[(&str, &str)] =
    &[("stiffness_n_per_m", "N/m"), ("damping_n_s_per_m", "N*s/m")];

/// The units of a drop test's fields (the record's and the summary's), and of the fields of
/// the shaker tests' documents that share their names.
const DROP_TEST_UNITS: &[(&str, &str)] = &[
    ("natural_frequency_hz", "Hz"),
    ("damping_ratio", "1"),
    ("test_mass_kg", "kg"),
    ("drop_height_m", "m"),
    ("residual_rms_m_s2", "m/s2"),
    ("noise_rms_m_s2", "m/s2"),
    ("impact_time_s", "s"),
    ("peak_impact_m_s2", "m/s2"),
    ("peak_impact_g", "g"),
    ("peak_time_s", "s"),
    ("rebound_ratio", "1"),
    ("later_impacts_m_s2", "m/s2"),
    ("rebounds_m_s2", "m/s2"),
    ("first_impact_s", "s"),
    ("settling_period_s", "s"),
];

/// The units of a shaker test's own fields.
const TRANSMISSIBILITY_UNITS: &[(&str, &str)] = &[
    ("band_hz", "Hz"),
    ("sample_rate_hz", "Hz"),
    ("resolution_hz", "Hz"),
    ("residual_rms", "1"),
    ("residual_over_noise", "1"),
    ("spectrum.frequency_hz", "Hz"),
    ("spectrum.h1_re", "1"),
    ("spectrum.h1_im", "1"),
    ("spectrum.coherence", "1"),
];

/// The units of a load–deflection test's fields (and the occupant's mass in its inputs).
const LOAD_DEFLECTION_UNITS: &[(&str, &str)] = &[
    ("stiffness_n_per_m", "N/m"),
    ("secant_stiffness_n_per_m", "N/m"),
    ("equivalent_damping_n_s_per_m", "N*s/m"),
    ("load_n", "N"),
    ("sag_m", "m"),
    ("loading_energy_j", "J"),
    ("loss_j", "J"),
    ("hysteresis_loss", "1"),
    ("loss_factor", "1"),
    ("natural_frequency_hz", "Hz"),
    ("damping_ratio", "1"),
    ("residual_rms_n", "N"),
    ("occupant_mass_kg", "kg"),
];

/// An identification as the body of its document: how the cushion was identified, the id its
/// catalogue row gives it, and the fit's fields beside them ([`drop::DropFit`],
/// [`drop::SummaryFit`], [`load_deflection::LoadDeflectionFit`],
/// [`transmissibility::TransmissibilityFit`]).
#[derive(Debug, Serialize)]
pub struct Identified<'a, F> {
    /// How it was identified.
    pub method: Method,
    /// The id of its catalogue row.
    pub id: &'a str,
    /// What the test gave.
    #[serde(flatten)]
    pub fit: &'a F,
}

impl<'a, F> Identified<'a, F> {
    /// The identification of `row` by `fit`.
    pub fn new(row: &'a CatalogRow, fit: &'a F) -> Identified<'a, F> {
        Identified {
            method: row.method,
            id: &row.id,
            fit,
        }
    }

    /// The unit of each numeric field of the document, by field name ([`Method::units`]).
    pub fn units(&self) -> Vec<(&'static str, &'static str)> {
        self.method.units()
    }
}

/// An identified cushion as a catalogue row, with its provenance.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogRow {
    /// The id to choose it by.
    pub id: String,
    /// A name for people.
    pub name: String,
    /// `foam`, `air`, … when known.
    pub category: Option<String>,
    /// k, N/m.
    pub stiffness_n_per_m: f64,
    /// c, N·s/m.
    pub damping_n_s_per_m: f64,
    /// How it was identified.
    pub method: Method,
    /// The record or publication it came from.
    pub source: String,
    /// The test's mass, kg.
    pub test_mass_kg: f64,
    /// The date of the identification, `YYYY-MM-DD`.
    pub date: String,
}

/// The provenance columns an appended row carries beyond the catalogue's own.
pub const PROVENANCE_COLUMNS: [&str; 4] = ["method", "source_file", "test_mass_kg", "identified"];

impl CatalogRow {
    fn fields(&self) -> Vec<(&'static str, String)> {
        vec![
            ("id", self.id.clone()),
            ("name", self.name.clone()),
            ("category", self.category.clone().unwrap_or_default()),
            (
                "stiffness_n_per_m",
                format!("{}", round_sig(self.stiffness_n_per_m, 6)),
            ),
            (
                "damping_n_s_per_m",
                format!("{}", round_sig(self.damping_n_s_per_m, 6)),
            ),
            ("method", self.method.name().to_string()),
            ("source_file", self.source.clone()),
            ("test_mass_kg", format!("{}", self.test_mass_kg)),
            ("identified", self.date.clone()),
        ]
    }

    fn check_against(
        &self,
        existing: &crate::design::catalog::Catalog,
        source: &str,
    ) -> Result<()> {
        if existing.get(&self.id).is_some() {
            return Err(InputError::new(format!(
                "the catalogue already has a cushion `{}`",
                self.id
            ))
            .at(Location::new(source))
            .hint("give the new cushion another id, or remove the old row first")
            .into());
        }
        Ok(())
    }

    /// The catalogue CSV `existing` (None: a new file) with this row appended. Columns the file
    /// lacks (the provenance) are added, empty in the rows before.
    pub fn append_csv(&self, existing: Option<&str>, source: &str) -> Result<String> {
        let fields = self.fields();
        let Some(text) = existing.filter(|t| !t.trim().is_empty()) else {
            let header: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
            let row: Vec<String> = fields.iter().map(|(_, v)| csv_cell(v)).collect();
            return Ok(format!("{}\n{}\n", header.join(","), row.join(",")));
        };
        let catalog = crate::design::catalog::Catalog::from_csv_str(text, source)?;
        self.check_against(&catalog, source)?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .comment(Some(b'#'))
            .flexible(true)
            .from_reader(text.as_bytes());
        let mut header: Vec<String> = reader
            .headers()
            .map_err(|e| InputError::new(e.to_string()).at(Location::new(source)))?
            .iter()
            .map(|s| s.trim().to_string())
            .collect();
        let old_len = header.len();
        for (k, _) in &fields {
            if !header.iter().any(|h| h == k) {
                header.push(k.to_string());
            }
        }
        let mut out = String::new();
        out.push_str(
            &header
                .iter()
                .map(|h| csv_cell(h))
                .collect::<Vec<_>>()
                .join(","),
        );
        out.push('\n');
        for rec in reader.records() {
            let rec = rec.map_err(|e| InputError::new(e.to_string()).at(Location::new(source)))?;
            let mut cells: Vec<String> = rec.iter().map(csv_cell).collect();
            cells.resize(old_len.max(cells.len()), String::new());
            cells.resize(header.len(), String::new());
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        let row: Vec<String> = header
            .iter()
            .map(|h| {
                fields
                    .iter()
                    .find(|(k, _)| k == h)
                    .map_or(String::new(), |(_, v)| csv_cell(v))
            })
            .collect();
        out.push_str(&row.join(","));
        out.push('\n');
        Ok(out)
    }

    /// The catalogue TOML `existing` (None: a new file) with this row appended as a
    /// `[[cushion]]` table.
    pub fn append_toml(&self, existing: Option<&str>, source: &str) -> Result<String> {
        let mut out = match existing.filter(|t| !t.trim().is_empty()) {
            Some(text) => {
                let catalog = crate::design::catalog::Catalog::from_toml_str(text, source)?;
                self.check_against(&catalog, source)?;
                let mut t = text.to_string();
                if !t.ends_with('\n') {
                    t.push('\n');
                }
                t.push('\n');
                t
            }
            None => String::new(),
        };
        out.push_str("[[cushion]]\n");
        for (k, v) in self.fields() {
            let numeric = matches!(
                k,
                "stiffness_n_per_m" | "damping_n_s_per_m" | "test_mass_kg"
            );
            if v.is_empty() {
                continue;
            }
            if numeric {
                out.push_str(&format!("{k} = {v}\n"));
            } else {
                out.push_str(&format!("{k} = {}\n", toml_string(&v)));
            }
        }
        Ok(out)
    }
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits - 1 - e);
    (x * scale).round() / scale
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The civil date (UTC) `YYYY-MM-DD` of a Unix time in seconds (Hinnant's days-to-civil).
pub fn date_of_unix_seconds(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(date_of_unix_seconds(0), "1970-01-01");
        assert_eq!(date_of_unix_seconds(951_782_400), "2000-02-29");
        assert_eq!(date_of_unix_seconds(1_797_465_600), "2026-12-17");
    }

    fn row() -> CatalogRow {
        CatalogRow {
            id: "clinic-foam".into(),
            name: "Clinic foam, 75 mm".into(),
            category: Some("foam".into()),
            stiffness_n_per_m: 81234.5678,
            damping_n_s_per_m: 640.1,
            method: Method::DropTest,
            source: "drop.csv".into(),
            test_mass_kg: 33.0,
            date: "2026-12-17".into(),
        }
    }

    #[test]
    fn appended_rows_read_back_as_catalogues() {
        let csv = "id,name,category,stiffness_n_per_m,damping_n_s_per_m,price_eur\nhouse,House foam,foam,120000,900,60\n";
        let out = row().append_csv(Some(csv), "c.csv").unwrap();
        let cat = crate::design::catalog::Catalog::from_csv_str(&out, "c.csv").unwrap();
        assert_eq!(cat.cushions.len(), 2);
        let c = cat.get("clinic-foam").unwrap();
        assert_eq!(c.stiffness_n_per_m, 81234.6);
        assert!(c
            .extra
            .iter()
            .any(|(k, v)| k == "method" && v == "drop-test"));
        assert!(
            row().append_csv(Some(&out), "c.csv").is_err(),
            "a repeated id is refused"
        );
        let toml = crate::design::catalog::BUILT_IN_CATALOG;
        let out = row().append_toml(Some(toml), "c.toml").unwrap();
        let cat = crate::design::catalog::Catalog::from_toml_str(&out, "c.toml").unwrap();
        assert_eq!(cat.cushions.len(), 8);
        assert_eq!(cat.get("clinic-foam").unwrap().damping_n_s_per_m, 640.1);
        let fresh = row().append_csv(None, "n.csv").unwrap();
        assert_eq!(
            crate::design::catalog::Catalog::from_csv_str(&fresh, "n.csv")
                .unwrap()
                .cushions
                .len(),
            1
        );
    }
}
