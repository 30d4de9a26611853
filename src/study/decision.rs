//! The decision in the reader's words: which cushion in stock to pick for the question asked,
//! why, and how far to trust it, as plain text a report, a web page or a letter can show.
//!
//! [`decide`] is the one place the words are made: the HTML report lays them out
//! (`present::report`), and a web page calls the same function. It takes a ranking
//! already computed ([`crate::study::rank::rank_constrained`]) and adds what a clinician needs
//! to read it without being misled:
//!
//! - **Implausible cushions are never picked silently.** A cushion outside what a real cushion
//!   can be (most often a catalogue written in kN/m under `stiffness_n_per_m`:
//!   [`crate::model::ranges::cushion_warnings`]) is named in the decision and left out of the
//!   pick; the pick is the compromise among the cushions that meet the limits and are plausible.
//! - **Every objective of the pick is told against the best in stock** in plain words ("6 % more
//!   head vibration than the best in stock, Zoombang"), beside the share of the catalogue's range
//!   the ranking's compromise uses, so one cannot be read for the other.
//! - **Each objective has a reference the reader can use**: ISO 2631-1 Annex C comfort words
//!   for the overall weighted r.m.s. (measured at the seat; at the head an indication only);
//!   the Annex B health guidance caution zone and the 2002/44/EC action and limit values for a
//!   daily A(8) or VDV; for the rest (sag, peak amplification, travel, per-trip VDV, MTVV), the
//!   range of the paper's seven commercial cushions on the same model and setting. For sag this
//!   is an assumption, said as such: no published typical range of a cushion's static sag under
//!   its user was found. ISO 16840-2:2018 (wheelchair seat cushions' physical and mechanical
//!   characteristics) measures loaded contour depth and overload deflection with a buttock
//!   indenter but states no acceptable values, and Sprigle, Press and Davis (2001, J Rehabil Res
//!   Dev 38(4), the terminology of cushion characteristics) treat immersion as a means to
//!   distribute pressure, judged with the client, not as a number to meet.
//! - **A limit crossed within the uncertainty is "borderline"**, not "broken": within the
//!   10th–90th percentiles of a ranking under uncertainty when one was run, else within
//!   [`BORDERLINE_RELATIVE`] of the limit.
//! - **The scope is said once**: vibration only, not pressure, posture or skin.
//! - **A client's current cushion comes first**: when it breaks a limit, that is the first thing
//!   said, since it is the reason to change.

use crate::design::catalog::Catalog;
use crate::design::constraint::{ConstraintSpec, Limited};
use crate::design::rank::RankedCushion;
use crate::error::{Location, Result};
use crate::exposure::daily::{B1_ZONE_M_S2, B2_ZONE_VDV, EU_A8_M_S2, EU_VDV};
use crate::objective::Evaluator;
use crate::study::robust::RobustStudy;
use crate::study::Scenario;

/// The relative distance to a limit within which a cushion is called borderline when no ranking
/// under uncertainty was run. Assumption: a catalogue's stiffness is a nominal value, and a
/// cushion's stiffness and its user's weight are each uncertain by about 10 % (the spread the
/// uncertainty study's occupant and cushion groups are typically given), so a value within 10 %
/// of a limit may fall on either side of it.
pub const BORDERLINE_RELATIVE: f64 = 0.10;

/// What the decision is computed from.
pub struct DecisionRequest<'a> {
    /// The scenario ranked: its model (for the plausibility of cushions and the paper's
    /// reference cushions) and its catalogue.
    pub scenario: &'a Scenario,
    /// Where the catalogue comes from, for people (`clinic.csv`, `built-in catalogue`).
    pub catalog_source: &'a str,
    /// The evaluator of the ranking (its objectives, setting and route).
    pub evaluator: &'a Evaluator,
    /// The ranking ([`crate::study::rank::rank_constrained`]).
    pub ranking: &'a [RankedCushion],
    /// The limits it was ranked under.
    pub constraints: &'a [ConstraintSpec],
    /// The compromise weights, one per objective (empty for 1 each).
    pub weights: &'a [f64],
    /// The client, when the decision is for one.
    pub client: Option<ClientContext<'a>>,
    /// The ranking under uncertainty, when one was run (its objectives in the evaluator's order).
    pub robust: Option<&'a RobustStudy>,
}

/// The client a decision is for.
#[derive(Debug, Clone, Copy)]
pub struct ClientContext<'a> {
    /// The pseudonymous id.
    pub id: &'a str,
    /// The body mass, kg, when given.
    pub body_mass_kg: Option<f64>,
    /// The catalogue index of the cushion the client sits on now.
    pub current: Option<usize>,
}

/// One objective of the decision: the pick's value beside the client's current cushion and the
/// best in stock, with a reference to judge it by.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyFigure {
    /// The objective's name (`head-weighted`).
    pub name: String,
    /// What it measures, in plain words (`head vibration`).
    pub words: String,
    /// The unit people read (`mm`, `m/s²`, `m/s^1.75`; empty for a ratio).
    pub unit: String,
    /// The pick's value in that unit, four significant figures.
    pub pick: String,
    /// The reference's words for the pick's value (`a little uncomfortable`), or empty.
    pub pick_band: String,
    /// The client's current cushion: its value and words, when there is a client with one.
    pub current: Option<(String, String)>,
    /// The best cushion in stock on this objective (among the candidates) and its value.
    pub best_name: String,
    /// Its value, in the unit.
    pub best: String,
    /// The pick against the best in plain words (`6 % more head vibration than the best in
    /// stock, Zoombang`), or that it is the best.
    pub against_best: String,
    /// The same, short, for a table (`6 % more`, `7.4 mm more`, `the best`).
    pub against_best_short: String,
    /// The reference the reader can judge the value by (a standard's bands, or the range of the
    /// paper's commercial cushions), with its source.
    pub reference: String,
    /// True for a row shown for its reference only, not an objective of the ranking: the seat's
    /// weighted vibration beside the head's, since ISO 2631-1's comfort words are for the seat.
    pub for_reference: bool,
}

/// A cushion left out of the pick, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Excluded {
    /// The catalogue index.
    pub cushion: usize,
    /// Why, in words (`static-sag 15.6 mm > 15 mm`, `borderline: …`, `implausible: …`).
    pub why: String,
    /// True when every limit it breaks is crossed within the uncertainty.
    pub borderline: bool,
}

/// The decision in words. Every field is plain text (no markup).
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// The document's title (`Cushion decision for client C-0042`).
    pub title: String,
    /// What the decision judges and what it does not, said once.
    pub scope: String,
    /// The client's sentence, first when there is a client: the current cushion's broken limit
    /// first, then what the switch changes.
    pub client: Option<String>,
    /// Warnings the reader must see before the figures (implausible cushions, a route's steps on
    /// a model without wheels).
    pub warnings: Vec<String>,
    /// The catalogue index of the pick, when a cushion can be picked.
    pub pick: Option<usize>,
    /// The pick and why, in a few sentences.
    pub lead: String,
    /// What the objectives were computed on: the band, surface and speed, or the route's legs.
    pub setting: String,
    /// One per objective, in the evaluator's order.
    pub key_figures: Vec<KeyFigure>,
    /// The cushions the limits or plausibility leave out, in the ranking's order.
    pub excluded: Vec<Excluded>,
    /// The seat's overall weighted r.m.s. acceleration (m/s²) of every ranked cushion, by
    /// catalogue index, when the head's (`head-weighted`) is an objective and the seat's is not:
    /// the value ISO 2631-1 Annex C's comfort words are for, so that a table of the cushions
    /// can give the seat's words, not the head's. Empty otherwise.
    pub seat_weighted_m_s2: Vec<(usize, f64)>,
}

impl Decision {
    /// The seat's weighted r.m.s. of catalogue cushion `i` (m/s²), when computed
    /// ([`Decision::seat_weighted_m_s2`]).
    pub fn seat_weighted_of(&self, i: usize) -> Option<f64> {
        self.seat_weighted_m_s2
            .iter()
            .find(|(j, _)| *j == i)
            .map(|(_, v)| *v)
    }
}

/// The unit people read for an SI unit, and the factor to it: mm for m, m/s² for m/s2,
/// m/s^1.75 for a vibration dose value; `-` for a ratio.
pub fn human_unit(si_unit: &str) -> (f64, &'static str) {
    match si_unit {
        "m" => (1e3, "mm"),
        "m/s2" => (1.0, "m/s²"),
        "m/s1.75" => (1.0, "m/s^1.75"),
        "%" => (1.0, "%"),
        _ => (1.0, "-"),
    }
}

fn num(x: f64) -> String {
    crate::units::significant(x, 4)
}

/// A value of an objective with its unit, for people: `8.62 mm`, `0.3842 m/s²`, `4.128`.
pub fn show_value(si_unit: &str, v: f64) -> String {
    let (factor, unit) = human_unit(si_unit);
    if unit == "-" {
        num(v * factor)
    } else if unit == "%" {
        format!("{} %", num(v * factor))
    } else {
        format!("{} {unit}", num(v * factor))
    }
}

/// What an objective measures, in a few plain words (`head vibration`).
pub fn plain_words(name: &str) -> String {
    match name {
        "head-weighted" => "head vibration".into(),
        "seat-weighted" => "seat vibration".into(),
        "head-peak" => "peak amplification at the head".into(),
        "static-sag" => "sag".into(),
        "cushion-travel" => "cushion travel".into(),
        "seat-seat" => "seat transmission (SEAT)".into(),
        "seat-aw-route" => "seat vibration over the trip".into(),
        "head-aw-route" => "head vibration over the trip".into(),
        "seat-vdv" => "seat vibration dose over a trip".into(),
        "head-vdv" => "head vibration dose over a trip".into(),
        "seat-mtvv" => "worst second of seat vibration".into(),
        "head-mtvv" => "worst second of head vibration".into(),
        "seat-a8" => "daily seat exposure A(8)".into(),
        "head-a8" => "daily head exposure A(8)".into(),
        "seat-vdv-daily" => "daily seat vibration dose".into(),
        "head-vdv-daily" => "daily head vibration dose".into(),
        "bottoming-margin" => "margin against bottoming out".into(),
        other => other.to_string(),
    }
}

/// Whether the objective is an overall weighted r.m.s. acceleration, the quantity ISO 2631-1
/// Annex C's comfort words are for, and whether it is measured at the seat (where the standard
/// measures) rather than at the head.
fn overall_rms(name: &str) -> Option<bool> {
    match name {
        "seat-weighted" | "seat-aw-route" => Some(true),
        "head-weighted" | "head-aw-route" => Some(false),
        n if n.starts_with("weighted-acceleration:") => Some(false),
        _ => None,
    }
}

/// Health words for a daily value: the Annex B caution zone and the Directive's action and
/// limit values. `None` for objectives that are not a daily exposure.
fn health_words(name: &str, v: f64) -> Option<String> {
    let (zone, eu) = match name {
        "seat-a8" | "head-a8" => (B1_ZONE_M_S2, EU_A8_M_S2),
        "seat-vdv-daily" | "head-vdv-daily" => (B2_ZONE_VDV, EU_VDV),
        _ => return None,
    };
    let z = if v < zone.0 {
        "below the ISO 2631-1 caution zone"
    } else if v <= zone.1 {
        "in the ISO 2631-1 caution zone"
    } else {
        "above the ISO 2631-1 caution zone"
    };
    let e = if v < eu.0 {
        "below the 2002/44/EC action value"
    } else if v <= eu.1 {
        "above the 2002/44/EC action value"
    } else {
        "above the 2002/44/EC limit value"
    };
    Some(format!("{z}, {e}"))
}

/// Whether objective `name` has reference words ([`band_words`]): comfort words for an overall
/// weighted r.m.s., health words for a daily A(8) or VDV.
pub fn has_band(name: &str) -> bool {
    overall_rms(name).is_some() || health_words(name, 0.0).is_some()
}

/// The heading of a column of [`short_band_words`] for objective `name`: whose words they are
/// (the seat's comfort words, the head's as an indication only, or health words), or empty.
pub fn band_heading(name: &str) -> &'static str {
    match overall_rms(name) {
        Some(true) => "comfort at the seat (ISO 2631-1)",
        Some(false) => "comfort words at the head (an indication only)",
        None if health_words(name, 0.0).is_some() => "health band (ISO 2631-1, 2002/44/EC)",
        None => "",
    }
}

/// [`band_words`] without the note that the head's words are an indication only (for a table
/// whose heading says it).
pub fn short_band_words(name: &str, v: f64) -> String {
    if overall_rms(name).is_some() {
        return crate::exposure::daily::comfort_words(v);
    }
    health_words(name, v).unwrap_or_default()
}

/// The reference words for a value of objective `name` (comfort or health), or empty.
pub fn band_words(name: &str, v: f64) -> String {
    if let Some(at_seat) = overall_rms(name) {
        let w = crate::exposure::daily::comfort_words(v);
        return if at_seat {
            w
        } else {
            format!("{w} (if felt at the seat)")
        };
    }
    health_words(name, v).unwrap_or_default()
}

/// The reference an objective is judged by, with its source; `paper` is the range of the
/// paper's seven commercial cushions on this objective (SI), when computed.
fn reference(name: &str, unit: &str, paper: Option<(f64, f64)>) -> String {
    let range = paper
        .map(|(lo, hi)| {
            format!(
                "the paper's seven cushions: {}–{} on this model (Weerapong et al. 2021)",
                show_value(unit, lo),
                show_value(unit, hi)
            )
        })
        .unwrap_or_else(|| "compare with the cushions in stock".into());
    match (name, overall_rms(name)) {
        (_, Some(true)) => "ISO 2631-1 Annex C comfort words, at the seat where the standard measures".into(),
        (_, Some(false)) => "ISO 2631-1 Annex C comfort words; the standard measures at the seat, so at the head they are an indication only".into(),
        ("seat-a8" | "head-a8", _) => format!(
            "ISO 2631-1 Annex B caution zone {}–{} m/s² (8 h); 2002/44/EC action {} m/s², limit {} m/s²",
            B1_ZONE_M_S2.0, B1_ZONE_M_S2.1, EU_A8_M_S2.0, EU_A8_M_S2.1
        ),
        ("seat-vdv-daily" | "head-vdv-daily", _) => format!(
            "ISO 2631-1 Annex B caution zone {}–{} m/s^1.75; 2002/44/EC action {} m/s^1.75, limit {} m/s^1.75",
            B2_ZONE_VDV.0, B2_ZONE_VDV.1, EU_VDV.0, EU_VDV.1
        ),
        ("static-sag", _) => format!(
            "{range}. No published typical sag was found: ISO 16840-2 tests a cushion's loaded contour depth and \
             bottoming out but sets no acceptable value, and how deep to sink in is a pressure and posture question \
             (Sprigle, Press and Davis 2001)"
        ),
        ("seat-vdv" | "head-vdv", _) => format!(
            "one trip's dose (the day's is this times trips^¼, judged by ISO 2631-1 Annex B); {range}"
        ),
        _ => format!("no standard band; {range}"),
    }
}

/// Whether `value` crossing `limit` is within the uncertainty: inside the 10th–90th percentile
/// range when known, else within [`BORDERLINE_RELATIVE`] of the limit.
fn borderline(value: f64, limit: f64, spread: Option<(f64, f64)>) -> bool {
    match spread {
        Some((p10, p90)) => p10 <= limit && limit <= p90,
        None => (value - limit).abs() <= BORDERLINE_RELATIVE * limit.abs(),
    }
}

/// A cushion's broken limits in words, each said "borderline" when crossed within the
/// uncertainty; and whether all of them are.
fn limit_words(r: &DecisionRequest, x: &RankedCushion) -> (String, bool) {
    let names = r.evaluator.names();
    let mut all_borderline = !x.feasibility.violations.is_empty();
    let words: Vec<String> = x
        .feasibility
        .violations
        .iter()
        .map(|v| {
            let c = &r.constraints[v.constraint];
            let spread = r.robust.and_then(|rb| {
                let j = names.iter().position(|n| *n == v.name)?;
                let s = &rb.cushions[x.cushion].objectives[j];
                Some((s.p10, s.p90))
            });
            let near = c.target == Limited::Objective && borderline(v.value, v.limit, spread);
            if !near {
                all_borderline = false;
            }
            let value = c.show(v.value);
            let unc = match (spread, near) {
                (Some((p10, p90)), true) => format!(
                    ", within its uncertainty {}–{}",
                    c.show(p10).trim_end_matches(&format!(" {}", c.given.unit)),
                    c.show(p90)
                ),
                (None, true) => {
                    format!(", within {:.0} % of the limit", 100.0 * BORDERLINE_RELATIVE)
                }
                _ => String::new(),
            };
            if near {
                format!(
                    "borderline on {}: {value} against {}{unc}",
                    v.name,
                    c.given.echo()
                )
            } else {
                let sign = if c.at_least { "<" } else { ">" };
                format!("{} {value} {sign} {}", v.name, c.given.echo())
            }
        })
        .collect();
    (words.join("; "), all_borderline)
}

/// The setting in words: the band, surface and speed of the spectral objectives, and the
/// route's legs with their speeds for the route objectives (each named where it applies).
fn setting_words(evaluator: &Evaluator) -> String {
    let s = &evaluator.setting;
    let route_names: Vec<&str> = crate::objective::ROUTE_OBJECTIVES
        .iter()
        .map(|(n, _, _)| *n)
        .collect();
    let names = evaluator.names();
    let (route_objs, spectral): (Vec<&str>, Vec<&str>) =
        names.iter().partition(|n| route_names.contains(n));
    let band = format!(
        "{}–{} Hz on surface {} at {} m/s",
        num(s.fmin_hz),
        num(s.fmax_hz),
        s.surface.describe(),
        num(s.speed_m_s)
    );
    let route = evaluator.route.as_ref().map(|sweep| {
        let r = &sweep.route;
        let legs: Vec<String> = r
            .segments
            .iter()
            .map(|g| format!("{} at {} m/s", g.segment.describe(), num(g.speed_m_s)))
            .collect();
        format!(
            "the route {} ({}; {} trip{} a day)",
            r.name.as_deref().unwrap_or(&r.source),
            legs.join(", then "),
            num(r.trips_per_day),
            if r.trips_per_day == 1.0 { "" } else { "s" }
        )
    });
    // Objectives that need neither (static-sag) are not spectral in the reader's sense, but
    // saying the band for them is harmless; the route is said for the route objectives only.
    match (route, route_objs.is_empty()) {
        (Some(route), false) => {
            let spectral_needing: Vec<&str> = spectral
                .iter()
                .copied()
                .filter(|n| *n != "static-sag")
                .collect();
            if spectral_needing.is_empty() {
                format!("{} on {route}", route_objs.join(", "))
            } else {
                format!(
                    "{} on {route}; {} over {band}",
                    route_objs.join(", "),
                    spectral_needing.join(", ")
                )
            }
        }
        _ => format!("over {band}"),
    }
}

/// The range of each objective over the paper's seven commercial cushions on `evaluator`'s
/// model and setting (None where it failed).
fn paper_ranges(evaluator: &Evaluator) -> Vec<Option<(f64, f64)>> {
    let cushions: Vec<(f64, f64)> = Catalog::built_in()
        .cushions
        .iter()
        .map(|c| (c.stiffness_n_per_m, c.damping_n_s_per_m))
        .collect();
    let m = evaluator.objectives.len();
    match evaluator.evaluate_many(&cushions) {
        Ok(values) => (0..m)
            .map(|j| {
                let lo = values.iter().map(|v| v[j]).fold(f64::INFINITY, f64::min);
                let hi = values
                    .iter()
                    .map(|v| v[j])
                    .fold(f64::NEG_INFINITY, f64::max);
                (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
            })
            .collect(),
        Err(_) => vec![None; m],
    }
}

/// The scenario's catalogue cushions outside what a real cushion can be, with the reason in
/// words and the sag each would have on the scenario's model.
pub fn implausible(scenario: &Scenario) -> Result<Vec<(usize, String)>> {
    use crate::model::system::System;
    use crate::response::cushion_sweep::CushionSweep;
    let (model, catalog) = (&scenario.model, &scenario.catalog);
    let sweep = CushionSweep::new(&System::assemble(model), &[], &[])?;
    Ok(catalog
        .cushions
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let (k, d) = (c.stiffness_n_per_m, c.damping_n_s_per_m);
            let sag = sweep.response(k, d).static_sag_m;
            let w = crate::model::ranges::cushion_warnings(&c.name, k, d, Some(sag), |f| {
                Location::new(&c.id).field(f)
            });
            if w.is_empty() {
                return None;
            }
            let why: Vec<String> = w
                .iter()
                .map(|w| format!("{} ({})", w.message, w.hint))
                .collect();
            Some((
                i,
                format!(
                    "{}; on this model it would sag {} mm",
                    why.join("; "),
                    num(sag * 1e3)
                ),
            ))
        })
        .collect())
}

/// The seat's reference row and its value for each ranked cushion (catalogue index, m/s²).
type SeatReference = (KeyFigure, Vec<(usize, f64)>);

/// The seat's weighted vibration as a reference row, when the head's (`head-weighted`) is an
/// objective and the seat's is not: ISO 2631-1 measures at the seat, so its comfort words are
/// the ones the standard gives, and the head's are an indication only. Computed on the ranking's
/// model and setting for every ranked cushion (the pick, the current cushion, the best in stock
/// among the candidates, and the rows of a table of the ranking), returned beside the row.
fn seat_reference(
    r: &DecisionRequest,
    candidates: &[&RankedCushion],
    pick: &RankedCushion,
    current: Option<&RankedCushion>,
) -> Result<Option<SeatReference>> {
    let names = r.evaluator.names();
    if !names.contains(&"head-weighted") || names.contains(&"seat-weighted") {
        return Ok(None);
    }
    let s = &r.evaluator.setting;
    let setting =
        crate::objective::Setting::new(s.fmin_hz, s.fmax_hz, s.surface.clone(), s.speed_m_s)?;
    let seat = crate::objective::objective_by_name("seat-weighted", &r.scenario.model)?;
    let unit = seat.unit();
    let evaluator = Evaluator::new(&r.scenario.model, setting, vec![seat])?;
    let cushion = |i: usize| {
        let c = &r.scenario.catalog.cushions[i];
        (c.stiffness_n_per_m, c.damping_n_s_per_m)
    };
    // Every ranked cushion: the candidates, the current cushion and those a limit leaves out
    // (a table of the ranking lists them too). At most one evaluation per cushion the ranking
    // already evaluated, of one objective of the same cost.
    let wanted: Vec<usize> = r.ranking.iter().map(|x| x.cushion).collect();
    let values =
        evaluator.evaluate_many(&wanted.iter().map(|&i| cushion(i)).collect::<Vec<_>>())?;
    let value_of = |i: usize| {
        wanted
            .iter()
            .position(|&w| w == i)
            .map(|k| values[k][0])
            .unwrap_or(f64::NAN)
    };
    let (best, best_value) = candidates
        .iter()
        .map(|x| (x.cushion, value_of(x.cushion)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((pick.cushion, value_of(pick.cushion)));
    let pv = value_of(pick.cushion);
    let words = plain_words("seat-weighted");
    let (against_best, against_best_short) = if best == pick.cushion || pv <= best_value {
        the_best_in_stock(&words)
    } else {
        percent_more_than_best(pv, best_value, &words, &cushion_name(r, best))
    };
    let all: Vec<(usize, f64)> = wanted
        .iter()
        .copied()
        .zip(values.iter().map(|v| v[0]))
        .collect();
    Ok(Some((KeyFigure {
        name: "seat-weighted".into(),
        words: format!("{words}, for reference"),
        unit: human_unit(unit).1.to_string(),
        pick: show_value(unit, pv),
        pick_band: band_words("seat-weighted", pv),
        current: current.map(|c| {
            let v = value_of(c.cushion);
            (show_value(unit, v), band_words("seat-weighted", v))
        }),
        best_name: r.scenario.catalog.cushions[best].name.clone(),
        best: show_value(unit, best_value),
        against_best,
        against_best_short,
        reference:
            "not an objective here: the seat's weighted r.m.s. beside the head's, since ISO 2631-1 \
                    Annex C's comfort words are for the seat, where the standard measures"
                .into(),
        for_reference: true,
    }, all)))
}

/// The decision for a ranking, in words (see the module docs).
pub fn decide(r: &DecisionRequest) -> Result<Decision> {
    let ev = r.evaluator;
    let bad = implausible(r.scenario)?;
    let is_bad = |i: usize| bad.iter().any(|(j, _)| *j == i);

    // The candidates: feasible and plausible, in the ranking's order.
    let candidates: Vec<&RankedCushion> = r
        .ranking
        .iter()
        .filter(|x| x.feasibility.feasible() && !is_bad(x.cushion))
        .collect();
    let distorted = r
        .ranking
        .iter()
        .any(|x| x.feasibility.feasible() && is_bad(x.cushion));
    let pick = pick_in_stock(r, &candidates, distorted)?;

    // Warnings first.
    let warnings = warnings(r, &bad);

    let title = match &r.client {
        Some(c) => format!("Cushion decision for client {}", c.id),
        None => format!("Cushion decision: {}", r.scenario.model.name()),
    };
    let scope = "This report judges vibration only: how the chair and body shake over the ground, and how far the cushion sags. \
                 It does not judge pressure, posture, skin protection, transfers or the fit of the cushion; those need the clinic's own assessment."
        .to_string();
    let setting = setting_words(ev);

    let paper = paper_ranges(ev);
    let current: Option<&RankedCushion> = r
        .client
        .and_then(|c| c.current)
        .and_then(|i| r.ranking.iter().find(|x| x.cushion == i));
    let standing = Standing {
        candidates,
        pick,
        current,
    };
    let (key_figures, seat_weighted_m_s2) = key_figures(r, &standing, &paper)?;

    let lead = lead(r, &standing, &key_figures, &setting);
    let excluded = excluded(r, &bad);
    let client = r
        .client
        .map(|c| client_sentence(r, c, &standing, &excluded));

    Ok(Decision {
        title,
        scope,
        client,
        warnings,
        pick: pick.map(|p| p.cushion),
        lead,
        setting,
        key_figures,
        excluded,
        seat_weighted_m_s2,
    })
}

/// The cushions a decision is about: those that can be picked, the pick and the client's current
/// cushion, each as ranked.
struct Standing<'a> {
    /// The feasible and plausible cushions, in the ranking's order.
    candidates: Vec<&'a RankedCushion>,
    /// The pick in stock, when a cushion can be picked.
    pick: Option<&'a RankedCushion>,
    /// The client's current cushion, when there is a client with one.
    current: Option<&'a RankedCushion>,
}

/// A catalogue cushion's name.
fn cushion_name(r: &DecisionRequest, i: usize) -> String {
    r.scenario.catalog.cushions[i].name.clone()
}

/// The pick in stock: the ranking's first candidate; when an implausible cushion stood among the
/// feasible ones (`distorted`), the compromise worked out again without it (its values would
/// stretch every shortfall).
fn pick_in_stock<'a>(
    r: &DecisionRequest,
    candidates: &[&'a RankedCushion],
    distorted: bool,
) -> Result<Option<&'a RankedCushion>> {
    let n_objectives = r.evaluator.names().len();
    if distorted && n_objectives > 1 && candidates.len() > 1 {
        let values: Vec<Vec<f64>> = candidates.iter().map(|x| x.objectives.clone()).collect();
        let ranks = crate::design::pareto::pareto_ranks(&values);
        let weights: Vec<f64> = if r.weights.is_empty() {
            vec![1.0; n_objectives]
        } else {
            r.weights.to_vec()
        };
        let front: Vec<usize> = (0..values.len()).filter(|&i| ranks[i] == 1).collect();
        let front_values: Vec<Vec<f64>> = front.iter().map(|&i| values[i].clone()).collect();
        Ok(
            crate::design::compromise::compromise(&front_values, &weights)?
                .map(|c| candidates[front[c.index]]),
        )
    } else {
        Ok(candidates.first().copied())
    }
}

/// The warnings the reader must see before the figures: the implausible cushions left out, then
/// a route's curbs and steps on a model without wheels.
fn warnings(r: &DecisionRequest, bad: &[(usize, String)]) -> Vec<String> {
    let mut warnings: Vec<String> = bad
        .iter()
        .map(|(i, why)| {
            format!(
                "{} is not considered: {why}. Its figures cannot be trusted until the catalogue is corrected.",
                cushion_name(r, *i)
            )
        })
        .collect();
    for w in crate::study::plausibility::route_warnings(
        r.scenario,
        r.evaluator.route.as_ref().map(|s| &s.route),
    ) {
        warnings.push(format!("{}. Fix: {}.", capitalise(&w.message), w.hint));
    }
    warnings
}

/// A decision's key figures, and the seat's weighted r.m.s. of each ranked cushion (catalogue
/// index, m/s²) when the seat's reference row is among them.
type KeyFigures = (Vec<KeyFigure>, Vec<(usize, f64)>);

/// The key figures of the pick, one per objective against the best in stock among the
/// candidates, then the seat's reference row when there is one, with the seat's values; none
/// without a pick.
fn key_figures(
    r: &DecisionRequest,
    standing: &Standing,
    paper: &[Option<(f64, f64)>],
) -> Result<KeyFigures> {
    let Some(p) = standing.pick else {
        return Ok((Vec::new(), Vec::new()));
    };
    let candidates = &standing.candidates;
    let current = standing.current;
    // Per objective: the best in stock among the candidates.
    let best_of = |j: usize| -> Option<&RankedCushion> {
        candidates
            .iter()
            .copied()
            .min_by(|a, b| a.objectives[j].total_cmp(&b.objectives[j]))
    };
    let mut key_figures = Vec::new();
    let mut seat_weighted_m_s2 = Vec::new();
    for (j, o) in r.evaluator.objectives.iter().enumerate() {
        let unit = o.unit();
        let b = best_of(j).expect("the pick is a candidate");
        let (pv, bv) = (p.objectives[j], b.objectives[j]);
        let words = plain_words(o.name());
        let (against_best, against_best_short) = against_best(r, (p, pv), (b, bv), unit, &words);
        key_figures.push(KeyFigure {
            name: o.name().to_string(),
            words,
            unit: match human_unit(unit).1 {
                "-" => String::new(),
                u => u.to_string(),
            },
            pick: show_value(unit, pv),
            pick_band: band_words(o.name(), pv),
            current: current.map(|c| {
                (
                    show_value(unit, c.objectives[j]),
                    band_words(o.name(), c.objectives[j]),
                )
            }),
            best_name: cushion_name(r, b.cushion),
            best: show_value(unit, bv),
            against_best,
            against_best_short,
            reference: reference(o.name(), unit, paper[j]),
            for_reference: false,
        });
    }
    if let Some((seat, values)) = seat_reference(r, candidates, p, current)? {
        key_figures.push(seat);
        seat_weighted_m_s2 = values;
    }
    Ok((key_figures, seat_weighted_m_s2))
}

/// The pick's value of one objective against the best in stock's, in words and short: the best,
/// so many mm more (a length), or so many % more.
fn against_best(
    r: &DecisionRequest,
    (p, pv): (&RankedCushion, f64),
    (b, bv): (&RankedCushion, f64),
    unit: &str,
    words: &str,
) -> (String, String) {
    if p.cushion == b.cushion || pv <= bv {
        the_best_in_stock(words)
    } else if unit == "m" {
        let mm = crate::units::significant((pv - bv) * 1e3, 2);
        (
            format!(
                "{mm} mm more {words} than the least in stock ({})",
                cushion_name(r, b.cushion)
            ),
            format!("{mm} mm more"),
        )
    } else {
        percent_more_than_best(pv, bv, words, &cushion_name(r, b.cushion))
    }
}

/// The pick is the best in stock on `words`: the sentence and its short form.
fn the_best_in_stock(words: &str) -> (String, String) {
    (
        format!("the best in stock on {words}"),
        "the best".to_string(),
    )
}

/// How much more `value` is than the best in stock's `best`, in per cent (one decimal under
/// 10 %): the sentence naming the best cushion and its short form.
fn percent_more_than_best(value: f64, best: f64, words: &str, best_name: &str) -> (String, String) {
    let pct = 100.0 * (value - best) / best.abs().max(1e-300);
    let pct = if pct < 10.0 {
        format!("{pct:.1}")
    } else {
        format!("{pct:.0}")
    };
    (
        format!("{pct} % more {words} than the best in stock ({best_name})"),
        format!("{pct} % more"),
    )
}

/// The lead: the pick and why in a few sentences, or why no cushion can be picked.
fn lead(
    r: &DecisionRequest,
    standing: &Standing,
    key_figures: &[KeyFigure],
    setting: &str,
) -> String {
    let names = r.evaluator.names();
    let objectives = &r.evaluator.objectives;
    let n = r.scenario.catalog.cushions.len();
    let limits: Vec<String> = r.constraints.iter().map(|c| c.describe()).collect();
    let mut lead = String::new();
    match standing.pick {
        None => {
            lead.push_str(&format!(
                "None of the {n} cushions in {} can be picked: {}.",
                r.catalog_source,
                if limits.is_empty() {
                    "every one is implausible (see the warnings)".to_string()
                } else {
                    format!(
                        "none meets every limit ({}) and is plausible",
                        limits.join(", ")
                    )
                }
            ));
        }
        Some(p) => {
            let within = if limits.is_empty() {
                String::new()
            } else {
                let feasible = r
                    .ranking
                    .iter()
                    .filter(|x| x.feasibility.feasible())
                    .count();
                format!(", {feasible} meet the limits ({})", limits.join(", "))
            };
            let pick_name = cushion_name(r, p.cushion);
            if names.len() == 1 {
                lead.push_str(&format!(
                    "Of the {n} cushions in {}{within}, {pick_name} is best in stock by {} ({}) {setting}.",
                    r.catalog_source,
                    plain_words(names[0]),
                    show_value(objectives[0].unit(), p.objectives[0]),
                ));
            } else {
                let front = standing
                    .candidates
                    .iter()
                    .filter(|x| x.pareto_rank == 1)
                    .count();
                lead.push_str(&format!(
                    "Of the {n} cushions in {}{within}, {front} {} non-dominated (no other is better on every one of {}). \
                     The pick in stock is {pick_name}: among the cushions that can be picked it falls least far behind the \
                     best in stock on its worst objective. ",
                    r.catalog_source,
                    if front == 1 { "is" } else { "are" },
                    names.join(", "),
                ));
                let parts: Vec<String> = key_figures
                    .iter()
                    .filter(|k| !k.for_reference)
                    .map(|k| format!("{}: {}", k.name, k.against_best))
                    .collect();
                lead.push_str(&format!("{}. ", capitalise(&parts.join("; "))));
                if let Some(score) = p.compromise_score {
                    lead.push_str(&format!(
                        "(As a share of the spread between the best and the worst cushion ranked, it is at most {:.0} % of the way to the worst on any objective.) ",
                        100.0 * score
                    ));
                }
                lead.push_str(&format!("Computed {setting}."));
            }
        }
    }
    lead
}

/// The cushions left out of the pick, in the ranking's order: the implausible ones, and those
/// that break a limit (borderline when every broken limit is crossed within the uncertainty).
fn excluded(r: &DecisionRequest, bad: &[(usize, String)]) -> Vec<Excluded> {
    let mut excluded = Vec::new();
    for x in r.ranking {
        if let Some((_, why)) = bad.iter().find(|(i, _)| *i == x.cushion) {
            excluded.push(Excluded {
                cushion: x.cushion,
                why: format!("implausible: {why}"),
                borderline: false,
            });
        } else if !x.feasibility.feasible() {
            let (why, all) = limit_words(r, x);
            excluded.push(Excluded {
                cushion: x.cushion,
                why,
                borderline: all,
            });
        }
    }
    excluded
}

/// The client's sentence: who and where they ride, the current cushion's broken limit first,
/// then what switching to the pick changes.
fn client_sentence(
    r: &DecisionRequest,
    c: ClientContext,
    standing: &Standing,
    excluded: &[Excluded],
) -> String {
    let mut who = match c.body_mass_kg {
        Some(kg) => format!(
            "For client {} ({} kg)",
            c.id,
            crate::units::significant(kg, 3)
        ),
        None => format!("For client {}", c.id),
    };
    if let Some(sweep) = &r.evaluator.route {
        let route = &sweep.route;
        who.push_str(&format!(
            " on the route {} ({} trip{} a day)",
            route.name.as_deref().unwrap_or(&route.source),
            crate::units::significant(route.trips_per_day, 4),
            if route.trips_per_day == 1.0 { "" } else { "s" }
        ));
    }
    let Some(p) = standing.pick else {
        return format!("{who}, no cushion in stock can be picked (see below).");
    };
    let pick_name = cushion_name(r, p.cushion);
    let Some(cur) = standing.current else {
        return format!("{who}, the pick in stock is {pick_name}.");
    };
    let cur_name = cushion_name(r, cur.cushion);
    let mut s = who;
    if let Some(e) = excluded.iter().find(|e| e.cushion == cur.cushion) {
        if e.borderline {
            s.push_str(&format!(
                ", the current cushion, {cur_name}, is {}: a reason to look at a change, not a proof that one is needed.",
                e.why
            ));
        } else if e.why.starts_with("implausible") {
            s.push_str(&format!(
                ", the current cushion, {cur_name}, cannot be judged: its catalogue values are implausible."
            ));
        } else {
            s.push_str(&format!(
                ", the current cushion, {cur_name}, breaks a limit: {}. That is the reason to change.",
                e.why
            ));
        }
    } else if cur.cushion == p.cushion {
        return format!("{s}, the current cushion, {pick_name}, is already the pick in stock.");
    } else {
        s.push(',');
    }
    let changes = switch_changes(r, cur, p);
    let list = match changes.len() {
        0 => String::new(),
        1 => changes[0].clone(),
        k => format!("{} and {}", changes[..k - 1].join(", "), changes[k - 1]),
    };
    if s.ends_with(',') {
        format!("{s} switching from {cur_name} to {pick_name} (the pick in stock) {list}.")
    } else {
        format!(" {s} Switching to {pick_name} (the pick in stock) {list}.")
            .trim_start()
            .to_string()
    }
}

/// What switching from the current cushion to the pick changes on each objective, in words: mm
/// added or taken off a length, a percentage lowered or raised otherwise.
fn switch_changes(r: &DecisionRequest, cur: &RankedCushion, p: &RankedCushion) -> Vec<String> {
    r.evaluator
        .objectives
        .iter()
        .enumerate()
        .map(|(j, o)| {
            let (a, b) = (cur.objectives[j], p.objectives[j]);
            let words = plain_words(o.name());
            if o.unit() == "m" {
                let mm = 1000.0 * (b - a);
                let amount = crate::units::significant(mm.abs(), 2);
                if mm >= 0.0 {
                    format!("adds {amount} mm of {} ({words})", o.name())
                } else {
                    format!("takes {amount} mm off {} ({words})", o.name())
                }
            } else {
                let pct = if a != 0.0 {
                    100.0 * (b - a) / a.abs()
                } else {
                    0.0
                };
                if pct <= 0.0 {
                    format!("lowers {} by {:.0} % ({words})", o.name(), pct.abs())
                } else {
                    format!("raises {} by {:.0} % ({words}: worse)", o.name(), pct)
                }
            }
        })
        .collect()
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}
