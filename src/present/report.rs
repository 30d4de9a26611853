//! A self-contained HTML report: inline CSS and SVG, no external references.
//!
//! [`crate::study::report::report`] computes everything the report shows (ranking, optimum,
//! front, decision, transfer functions, modes, validation) and [`render`] lays it out and draws
//! its figures, so the report states exactly what was run and can be reproduced from it.

use super::figures;
use super::plot::Scale;
use crate::design::catalog::Catalog;
use crate::design::constraint::{ConstraintSpec, Feasibility};
use crate::design::optimize::Bound;
use crate::design::rank::RankedCushion;
use crate::error::Result;
use crate::model::End;
use crate::response::frf::Spacing;
use crate::study::report::{best_indices, ReportData, FIGURE_CURVES};
use std::fmt::Write as _;

/// A figure with its title and a sentence on how to read it.
pub struct Figure {
    /// The HTML id (for links).
    pub id: String,
    /// The title above it.
    pub title: String,
    /// How to read it, in a sentence or two.
    pub caption: String,
    /// The figure as SVG text.
    pub svg: String,
}

/// Percent-encodes text for a `data:` URL (RFC 3986 unreserved characters kept).
fn percent_encode(text: &str) -> String {
    let mut s = String::with_capacity(text.len() * 3);
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
            s.push(b as char);
        } else {
            let _ = write!(s, "%{b:02X}");
        }
    }
    s
}

/// Rows of the ranking the report shows: a bigger catalogue is summarised (its best
/// `REPORT_TOP`, the front and counts) and the report says how to get the whole table.
pub const REPORT_TOP: usize = 50;

/// Rows of the short list in the decision section (it must print on one A4 page).
pub const DECISION_ROWS: usize = 8;

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

pub use crate::units::significant;

/// Four significant figures, the report's precision.
fn num(x: f64) -> String {
    significant(x, 4)
}

fn table(out: &mut String, header: &[String], rows: &[Vec<String>], highlight: &[bool]) {
    table_with_class(out, "", header, rows, highlight);
}

/// A table whose columns `text` (indices) hold words, left-aligned; numbers stay right-aligned.
fn table_text_cols(
    out: &mut String,
    header: &[String],
    rows: &[Vec<String>],
    highlight: &[bool],
    text: &[usize],
) {
    let cell = |i: usize| {
        if text.contains(&i) {
            " class=\"l\""
        } else {
            ""
        }
    };
    out.push_str("<table><thead><tr>");
    for (i, h) in header.iter().enumerate() {
        let _ = write!(out, "<th{}>{}</th>", cell(i), escape(h));
    }
    out.push_str("</tr></thead><tbody>");
    for (k, r) in rows.iter().enumerate() {
        if highlight.get(k).copied().unwrap_or(false) {
            out.push_str("<tr class=\"front\">");
        } else {
            out.push_str("<tr>");
        }
        for (i, c) in r.iter().enumerate() {
            let _ = write!(out, "<td{}>{}</td>", cell(i), escape(c));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n");
}

fn table_with_class(
    out: &mut String,
    class: &str,
    header: &[String],
    rows: &[Vec<String>],
    highlight: &[bool],
) {
    if class.is_empty() {
        out.push_str("<table><thead><tr>");
    } else {
        let _ = write!(out, "<table class=\"{class}\"><thead><tr>");
    }
    for h in header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead><tbody>");
    for (i, r) in rows.iter().enumerate() {
        if highlight.get(i).copied().unwrap_or(false) {
            out.push_str("<tr class=\"front\">");
        } else {
            out.push_str("<tr>");
        }
        for c in r {
            let _ = write!(out, "<td>{}</td>", escape(c));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n");
}

/// Opens a block shown on screen when its label is clicked (a checkbox and CSS, no script) and
/// always printed; the caller closes it with `</div>`.
fn more_open(out: &mut String, id: &str, label: &str) {
    let _ = write!(
        out,
        "<input type=\"checkbox\" class=\"more\" id=\"more-{id}\"><label class=\"more\" for=\"more-{id}\">{}</label><div class=\"more\">",
        escape(label)
    );
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

const STYLE: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}h3{margin:1em 0 .3em}\
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}th,td{border:1px solid #ddd;padding:.25em .6em;text-align:right}\
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}th.l,td.l{text-align:left}tr.front td{background:#e8f1fb}table.text td,table.text th{text-align:left}\
figure{margin:1.2em 0}figure svg{max-width:100%;height:auto;border:1px solid #eee}figcaption{font-size:.9em;color:#444}\
.lead{font-size:1.05em;background:#f8f8f2;border-left:4px solid #1f77b4;padding:.6em 1em}.lead.client{border-left-color:#2ca02c}.note{font-size:.85em;color:#555}\
.warn{background:#fff3f0;border-left:4px solid #d62728;padding:.5em 1em}.scope{font-size:.9em;font-style:italic}.meta{color:#555;margin:0}\
.key td{vertical-align:top}.key td:first-child{max-width:10em}.key td:last-child{font-size:.85em;color:#444;min-width:18em}\
.clinic{border:1px solid #bbb;padding:.3em .8em;margin:.6em 0}.clinic label{font-weight:600}.field{display:inline-block;min-width:16em;border-bottom:1px solid #888;min-height:1.2em}\
.field.short{min-width:8em}.field.notes{display:block;min-height:4em;border:1px solid #ccc;margin:.2em 0 .4em}\
input.more{display:none}label.more{display:block;cursor:pointer;color:#1f4e99;margin:.4em 0}label.more::before{content:'\\25B8  '}\
div.more{display:none}input.more:checked+label.more+div.more{display:block}\
dl.glossary dt{font-weight:600;margin-top:.5em}dl.glossary dd{margin:0 0 0 1.2em}\
pre{background:#f6f6f6;padding:.8em;overflow-x:auto;font-size:.8em}nav a{margin-right:1em}\
@page{size:A4;margin:10mm}\
@media print{body{max-width:none;margin:0;padding:0;font-size:8.5pt;line-height:1.25}nav{display:none}\
h1{font-size:14pt;margin:0 0 .1em}h2{font-size:11pt;margin:.5em 0 .2em;break-after:avoid}h3{font-size:9.5pt;margin:.35em 0 .15em;break-after:avoid}\
table{font-size:7.5pt;margin:.25em 0}th,td{padding:.05em .3em}.lead{font-size:8.5pt;padding:.25em .5em;margin:.3em 0}\
.warn{padding:.25em .5em;margin:.3em 0}.scope{margin:.3em 0}p{margin:.3em 0}.key td:last-child{font-size:7pt}\
section{break-before:auto}tr{break-inside:avoid}\
div.more{display:block}label.more{display:none}.screen{display:none}pre{white-space:pre-wrap;font-size:7pt}\
figure{break-inside:avoid;margin:.4em 0}figure svg{max-height:125mm;width:auto;max-width:100%}#figure-ranking svg{max-height:none}figcaption{font-size:7.5pt}a{color:inherit;text-decoration:none}}";

/// A cushion's broken limits in the units they were given in: `static-sag 20.3 mm > 10 mm`.
fn violation_words(constraints: &[ConstraintSpec], f: &Feasibility) -> String {
    f.violations
        .iter()
        .map(|v| {
            let c = &constraints[v.constraint];
            let sign = if c.at_least { "<" } else { ">" };
            format!("{} {} {sign} {}", v.name, c.show(v.value), c.given.echo())
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// A search bound in words: `lower stiffness bound (20 kN/m)`.
fn bound_words(b: Bound, value: f64) -> String {
    let side = if b.is_lower() { "lower" } else { "upper" };
    if b.is_stiffness() {
        format!("{side} stiffness bound ({} kN/m)", num(value / 1e3))
    } else {
        format!("{side} damping bound ({} N·s/m)", num(value))
    }
}

/// The reference words for a value of an objective: ISO 2631-1 Annex C comfort words for an
/// overall weighted r.m.s., Annex B and 2002/44/EC health words for a daily A(8) or VDV.
fn band(o: &dyn crate::objective::Objective, v: f64) -> String {
    crate::study::decision::short_band_words(o.name(), v)
}

/// An objective's column header in the unit people read.
fn human_header(o: &dyn crate::objective::Objective) -> String {
    crate::present::figures::objective_axis(o)
}

/// The header of the objective called `name` (looked up among the report's objectives).
fn named_header(r: &ReportData, name: &str) -> String {
    r.evaluator
        .objectives
        .iter()
        .find(|o| o.name() == name)
        .map(|o| human_header(o.as_ref()))
        .unwrap_or_else(|| name.to_string())
}

/// A value of the objective called `name`, as a number in the unit of [`named_header`].
fn named_value(r: &ReportData, name: &str, v: f64) -> String {
    let factor = r
        .evaluator
        .objectives
        .iter()
        .find(|o| o.name() == name)
        .map(|o| crate::present::figures::human_unit(o.unit()).0)
        .unwrap_or(1.0);
    num(v * factor)
}

/// Whether the comfort words beside objective `o` are the seat's (with the seat's value): `o` is
/// the head's weighted r.m.s. and the decision computed the seat's for reference.
fn seat_beside(r: &ReportData, o: &dyn crate::objective::Objective) -> bool {
    o.name() == "head-weighted" && !r.decision.seat_weighted_m_s2.is_empty()
}

/// The headings of the reference columns after objective `o` in a table with comfort words:
/// the seat's value and words beside the head's objective, else the words' own heading.
fn band_headings(r: &ReportData, o: &dyn crate::objective::Objective) -> Vec<String> {
    if seat_beside(r, o) {
        vec![
            "seat-weighted (m/s²), for reference".into(),
            crate::study::decision::band_heading("seat-weighted").into(),
        ]
    } else {
        vec![crate::study::decision::band_heading(o.name()).into()]
    }
}

/// Whether an objective gets reference words (comfort or health) beside its values.
fn is_weighted(o: &dyn crate::objective::Objective) -> bool {
    crate::study::decision::has_band(o.name())
}

/// The plain-words glossary: every term the report uses, and only those.
/// The rows of a ranking table for its first `shown` cushions: `lead` gives each row's first
/// cells, then the Pareto rank (several objectives), each objective in the unit people read
/// (with its ISO 2631-1 comfort band after a weighted acceleration when `comfort`), the
/// catalogue's own columns and, when `violations`, the limits the cushion breaks. The second
/// vector shades the feasible non-dominated rows.
fn ranked_rows(
    r: &ReportData,
    shown: usize,
    lead: impl Fn(&RankedCushion, &crate::design::catalog::Cushion) -> Vec<String>,
    comfort_band: bool,
    violations: bool,
    extra_of: &dyn Fn(&crate::design::catalog::Cushion) -> Vec<String>,
) -> (Vec<Vec<String>>, Vec<bool>) {
    let objectives = &r.evaluator.objectives;
    let listed = || r.ranking.iter().take(shown);
    let rows = listed()
        .map(|x| {
            let c = &r.catalog.cushions[x.cushion];
            let mut row = lead(x, c);
            if objectives.len() > 1 {
                row.push(x.pareto_rank.to_string());
            }
            for (j, o) in objectives.iter().enumerate() {
                let (factor, _) = crate::present::figures::human_unit(o.unit());
                row.push(num(x.objectives[j] * factor));
                if comfort_band && is_weighted(o.as_ref()) {
                    // The head's objective: the seat's value and words beside it, as ISO 2631-1
                    // gives its comfort words for the seat.
                    match seat_beside(r, o.as_ref()).then(|| r.decision.seat_weighted_of(x.cushion))
                    {
                        Some(Some(seat)) => {
                            row.push(num(seat));
                            row.push(crate::study::decision::short_band_words(
                                "seat-weighted",
                                seat,
                            ));
                        }
                        Some(None) => {
                            row.push(String::new());
                            row.push(String::new());
                        }
                        None => row.push(band(o.as_ref(), x.objectives[j])),
                    }
                }
            }
            row.extend(extra_of(c));
            if violations {
                // The decision's words (borderline where within the uncertainty).
                let said = r
                    .decision
                    .excluded
                    .iter()
                    .find(|e| e.cushion == x.cushion && !e.why.starts_with("implausible"))
                    .map(|e| e.why.clone());
                row.push(said.unwrap_or_else(|| violation_words(&r.constraints, &x.feasibility)));
            }
            row
        })
        .collect();
    let shade = listed()
        .map(|x| x.pareto_rank == 1 && x.feasibility.feasible())
        .collect();
    (rows, shade)
}

fn glossary(r: &ReportData) -> Vec<(&'static str, String)> {
    let names = r.evaluator.names();
    let has = |n: &str| names.contains(&n);
    let setting = &r.evaluator.setting;
    let mut g: Vec<(&'static str, String)> = Vec::new();
    if has("head-weighted") {
        g.push(("head-weighted", format!(
            "How strongly the head is shaken, as people feel it: the head's vertical acceleration, weighted by frequency \
             as ISO 2631-1 prescribes (its Wk filter counts 4–8 Hz most, where the body is most sensitive) and averaged \
             as a root mean square, for the road surface and speed given ({} at {} m/s). In m/s²; lower is more comfortable.",
            setting.surface.describe(),
            num(setting.speed_m_s)
        )));
    }
    if has("seat-weighted") {
        g.push((
            "seat-weighted",
            "The same as head-weighted, measured at the seat (on the cushion's top surface)."
                .into(),
        ));
    }
    if has("head-peak") {
        g.push(("head-peak", "The largest amplification of ground motion at the head over the frequency band: 4 means that at the worst \
                 frequency the head moves four times as far as the ground. No unit; lower is better.".into()));
    }
    if has("static-sag") {
        g.push(("static-sag", "How far the cushion is pressed down by the sitter's weight when the chair stands still, in mm. \
                 More sag is a softer seat, but too much means sinking in and bottoming out.".into()));
    }
    if has("cushion-travel") {
        g.push((
            "cushion-travel",
            "How far the cushion squeezes and recovers while driving (root mean square), in mm."
                .into(),
        ));
    }
    let route_words: [(&str, &str); 10] = [
        ("seat-aw-route", "The seat's frequency-weighted r.m.s. acceleration (ISO 2631-1 Wk) over one trip of the route, simulated in time, in m/s²: the route's counterpart of seat-weighted; lower is more comfortable."),
        ("head-aw-route", "The head's frequency-weighted r.m.s. acceleration (ISO 2631-1 Wk) over one trip of the route, simulated in time, in m/s²; lower is better. ISO 2631-1 measures at the seat; the head's value is secondary."),
        ("seat-vdv", "The seat's vibration dose value over one trip (ISO 2631-1: the fourth root of the integral of the weighted acceleration to the fourth power), in m/s^1.75. It weighs jolts such as a curb far more than the r.m.s. does; lower is better."),
        ("head-vdv", "The head's vibration dose value over one trip (ISO 2631-1: the fourth root of the integral of the weighted acceleration to the fourth power), in m/s^1.75. It weighs jolts such as a curb far more than the r.m.s. does; lower is better. ISO 2631-1 measures at the seat; the head's value is secondary."),
        ("seat-mtvv", "The seat's maximum transient vibration value: the largest 1-second running r.m.s. of the weighted acceleration over the trip, in m/s² (the worst second)."),
        ("head-mtvv", "The head's maximum transient vibration value: the largest 1-second running r.m.s. of the weighted acceleration over the trip, in m/s² (the worst second)."),
        ("seat-a8", "The seat's daily exposure A(8): the trip's weighted r.m.s. spread over the trips of a day and expressed over 8 hours, in m/s², the quantity of ISO 2631-1 Annex B (caution zone 0.45–0.9 m/s²) and of Directive 2002/44/EC (action value 0.5, limit value 1.15 m/s²)."),
        ("head-a8", "The head's daily exposure A(8): the trip's weighted r.m.s. at the head spread over the trips of a day and expressed over 8 hours, in m/s². ISO 2631-1 Annex B and Directive 2002/44/EC give values for the seat only, so none is applied to the head."),
        ("seat-vdv-daily", "The seat's daily vibration dose: the trip's VDV times (trips a day)^¼, in m/s^1.75; ISO 2631-1 Annex B caution zone 8.5–17, Directive 2002/44/EC action value 9.1, limit value 21."),
        ("head-vdv-daily", "The head's daily vibration dose: the trip's VDV at the head times (trips a day)^¼, in m/s^1.75. ISO 2631-1 Annex B and Directive 2002/44/EC give values for the seat only, so none is applied to the head."),
    ];
    for (name, words) in route_words {
        if has(name) {
            g.push((name, words.to_string()));
        }
    }
    if r.bottoming.is_some() || r.constraints.iter().any(|c| c.name == "bottoming-margin") {
        g.push(("bottoming-margin", "The cushion's uncompressed thickness (the catalogue's thickness_mm) minus its largest \
                 compression over one trip of the route (static sag plus the dynamic travel, simulated), in mm. At zero or below \
                 the cushion bottoms out: the sitter rests on the seat pan, the tissue under the pelvis takes the impact, and the \
                 linear model of the cushion no longer holds. It is a limit from below (bottoming-margin>=10mm), never minimised.".into()));
    }
    if names
        .iter()
        .any(|n| n.ends_with("-a8") || n.ends_with("-vdv-daily"))
    {
        g.push(("health words", format!(
            "For a daily A(8) or VDV: whether it is below, in or above ISO 2631-1 Annex B's health guidance caution zone, and below \
             or above Directive 2002/44/EC's action and limit values. {}.",
            crate::exposure::daily::GUIDANCE_NOTE
        )));
    }
    g.push(("borderline", format!(
        "A cushion whose value crosses a limit by less than the uncertainty of the value (within its 10th–90th percentiles when \
         the ranking under uncertainty was run, else within {:.0} % of the limit) is called borderline: excluded by the limit as \
         written, but a reason to look again rather than a verdict.",
        100.0 * crate::study::decision::BORDERLINE_RELATIVE
    )));
    g.push(("comfort band", format!(
        "ISO 2631-1 Annex C's words for how people commonly react to a weighted vibration level: below 0.315 m/s² \
         \"not uncomfortable\", 0.315–0.63 \"a little uncomfortable\", 0.5–1 \"fairly uncomfortable\", 0.8–1.6 \
         \"uncomfortable\", 1.25–2.5 \"very uncomfortable\", above 2 \"extremely uncomfortable\" (the bands overlap). They are for the \
         overall weighted r.m.s. at the seat, where the standard measures; at the head they are an indication only. {}.",
        crate::exposure::daily::GUIDANCE_NOTE
    )));
    if names.len() > 1 {
        g.push(("non-dominated", "A cushion is non-dominated when no other cushion in the list is at least as good on every objective \
                 and better on one. Choosing among non-dominated cushions is a matter of priorities, not of right and wrong.".into()));
        g.push(("Pareto rank", "1 for the non-dominated cushions; 2 for those that only rank-1 cushions beat; and so on. Lower is better.".into()));
        g.push(("pick in stock", "The cushion the decision names: among the catalogue's cushions that meet the limits and are plausible, \
                 the one that falls least far behind on its worst objective. For each objective a cushion's shortfall is how far it \
                 is from the best cushion in the list, as a share of the distance between the best and the worst (0 % = the best, \
                 100 % = the worst); the pick has the smallest largest shortfall. A share of that distance is not a share of the \
                 value: the key figures say both.".into()));
        g.push(("balanced design", "The design on the Pareto front (of the first two objectives, within the search bounds) with the \
                 smallest largest shortfall from the front's own best: a cushion to make, drawn circled in the Pareto figure. It is \
                 not the pick in stock: the pick is chosen among the cushions you can buy, on all the report's objectives; the \
                 balanced design among every stiffness and damping within the bounds, on the front's two.".into()));
        g.push(("Pareto front", "The best trade-offs any cushion within the search bounds could reach: for each level of one objective, \
                 the best possible level of the other. A catalogue cushion far from the front is beaten on both by a design on it.".into()));
        g.push(("knee", "The point of the front where giving up a little of one objective buys the most of the other.".into()));
    }
    g.push(("design, optimum", "A design is a cushion described only by its stiffness k2 (N/m, how hard it pushes back per mm pressed) and \
             damping c2 (N·s/m, how much it slows bouncing). The optimum is the best design within the search bounds; it may \
             not exist in any catalogue.".into()));
    g.push(("transmissibility", "How much of the ground's up-and-down motion reaches a body part, frequency by frequency: 1 = the same \
             motion, above 1 = amplified, below 1 = absorbed.".into()));
    g.push(("mode", "A natural way the chair and body vibrate, at its own frequency, with each part moving by the amount drawn.".into()));
    g
}

/// The cushions of the ranking's first [`REPORT_TOP`] that bottom out on the route, in ranking
/// order, with their row.
fn bottoming_out(r: &ReportData) -> Vec<&crate::study::bottoming::CushionBottoming> {
    let Some(rows) = &r.bottoming else {
        return Vec::new();
    };
    r.ranking
        .iter()
        .take(REPORT_TOP)
        .filter_map(|x| rows.iter().find(|b| b.cushion == x.cushion))
        .filter(|b| b.bottoms_out() == Some(true))
        .collect()
}

/// The decision's warning when a cushion the report shows bottoms out on the route: where the
/// linear model stops being true and the tissue is at risk.
fn bottoming_warning(r: &ReportData) -> Option<String> {
    let out = bottoming_out(r);
    if out.is_empty() {
        return None;
    }
    let named: Vec<String> = out
        .iter()
        .take(6)
        .map(|b| {
            format!(
                "{} (compressed to {} mm of its {} mm)",
                r.catalog.cushions[b.cushion].name,
                mm(b.peak_compression_m),
                mm(b.thickness_m.unwrap_or(0.0))
            )
        })
        .collect();
    let more = if out.len() > 6 {
        format!(" and {} more", out.len() - 6)
    } else {
        String::new()
    };
    let pick = r
        .decision
        .pick
        .filter(|p| out.iter().any(|b| b.cushion == *p))
        .map(|p| {
            format!(
                " The pick, {}, is one of them: choose it only with a thicker cushion or a limit bottoming-margin>=10mm.",
                r.catalog.cushions[p].name
            )
        })
        .unwrap_or_default();
    Some(format!(
        "{} {} bottom{} out on the route: {}{more}. There the occupant sits on the seat pan through a fully \
         compressed cushion, the tissue under the pelvis takes the impact, and the linear model no longer holds (a real \
         cushion stiffens sharply when compressed to its thickness), so this report's figures for {} are not the chair's \
         there.{pick}",
        out.len(),
        if out.len() == 1 { "cushion" } else { "cushions" },
        if out.len() == 1 { "s" } else { "" },
        named.join(", "),
        if out.len() == 1 { "it" } else { "them" },
    ))
}

/// Millimetres to 3 significant figures.
fn mm(m: f64) -> String {
    crate::units::significant(m * 1e3, 3)
}

/// The ranking section's table of each shown cushion's peak compression over the route beside
/// its thickness.
fn bottoming_table(r: &ReportData, out: &mut String) {
    let Some(rows) = &r.bottoming else {
        return;
    };
    out.push_str("<h3 id=\"bottoming\">Compression on the route: bottoming out</h3>");
    let _ = write!(
        out,
        "<p>Each cushion's largest compression over one trip of the route (its static sag under the sitter plus the \
         dynamic travel, simulated), beside its uncompressed thickness from the catalogue's <code>thickness_mm</code> column. \
         A cushion compressed to its thickness bottoms out: the tissue under the pelvis is at risk, and the model, a linear \
         spring and damper, no longer holds there. The margin is what the limit <code>bottoming-margin</code> checks \
         (for example <code>--constraint 'bottoming-margin&gt;=10mm'</code>).{}</p>",
        if rows.iter().any(|b| b.thickness_m.is_none()) {
            " A cushion without a thickness in the catalogue cannot be judged: add its thickness_mm."
        } else {
            ""
        }
    );
    let header = strings(&[
        "rank",
        "cushion",
        "thickness (mm)",
        "static sag (mm)",
        "peak compression (mm)",
        "margin (mm)",
        "on the route",
    ]);
    let mut table: Vec<Vec<String>> = Vec::new();
    for x in r.ranking.iter().take(REPORT_TOP) {
        let Some(b) = rows.iter().find(|b| b.cushion == x.cushion) else {
            continue;
        };
        table.push(vec![
            x.rank.to_string(),
            r.catalog.cushions[b.cushion].name.clone(),
            b.thickness_m.map(mm).unwrap_or_else(|| "not given".into()),
            mm(b.static_sag_m),
            mm(b.peak_compression_m),
            b.margin_m().map(mm).unwrap_or_default(),
            match b.bottoms_out() {
                Some(true) => "BOTTOMS OUT: tissue at risk".into(),
                Some(false) => "keeps its margin".into(),
                None => "not judged (no thickness)".into(),
            },
        ]);
    }
    table_text_cols(out, &header, &table, &[], &[1, 6]);
}

/// The report's figures, in order, drawn from its data: the paper's Figures 3 and 2, the modes,
/// the ranking and the front.
fn figures_of(r: &ReportData) -> Result<Vec<Figure>> {
    let axis = match r.spacing {
        Spacing::Log => Scale::Log,
        Spacing::Linear => Scale::Linear,
    };
    let n = r.catalog.cushions.len();
    let names = r.evaluator.names();
    let mut figs = Vec::new();
    let drawn = if n > FIGURE_CURVES {
        format!(
            " The catalogue has {n} cushions: the best {FIGURE_CURVES} of the ranking are drawn."
        )
    } else {
        String::new()
    };
    if let Some(data) = &r.transmissibility {
        figs.push(Figure {
            id: "figure-bode".into(),
            title: "Ground-to-head transmissibility per cushion (the paper's Figure 3)".into(),
            caption: "Upper: |H91|, head displacement per unit ground displacement; 1 means the head moves as the ground, \
                      above 1 the chair and body amplify it. Lower: phase, lag negative. Lower and flatter is better."
                .to_string() + &drawn,
            svg: figures::bode(data, 0, axis)?,
        });
    }
    if let Some(data) = &r.head_to_pelvis {
        figs.push(Figure {
            id: "figure-ratio".into(),
            title: "Head-to-pelvis acceleration ratio (the paper's Figure 2)".into(),
            caption: "The body's own amplification above the seat, 0.5–11 Hz. The cushion sits below the pelvis, so all \
                      cushions give the same curve."
                .into(),
            svg: figures::ratio(data, (0, 1), axis)?,
        });
    }
    figs.push(Figure {
        id: "figure-modes".into(),
        title: "Undamped mode shapes".into(),
        caption: format!(
            "Mass-normalised shapes of the model with cushion {}.",
            r.modes.cushion_id
        ),
        svg: figures::modes(&r.modes)?,
    });
    figs.push(Figure {
        id: "figure-ranking".into(),
        title: format!("Catalogue ranked by {}", names.join(", ")),
        caption: format!("Each row is one cushion, in the order of the ranking (best at the top), one panel per objective; shorter is better. \
                  Blue bars are on the first Pareto front of all the report's objectives.{}",
                  if n > REPORT_TOP { format!(" The best {REPORT_TOP} of the {n} cushions are shown.") } else { String::new() }),
        svg: figures::ranking(&r.evaluator, &r.catalog, &r.ranking, REPORT_TOP)?,
    });
    if let Some(p) = &r.front {
        // The best of the ranking drawn against the front, each with the ranking's own verdict
        // (objectives and catalogue columns).
        let shown = best_indices(&r.ranking, REPORT_TOP);
        let points = Catalog {
            name: r.catalog.name.clone(),
            cushions: shown
                .iter()
                .map(|&i| r.catalog.cushions[i].clone())
                .collect(),
        };
        let point_feasible: Vec<bool> = shown
            .iter()
            .map(|&i| {
                r.ranking
                    .iter()
                    .find(|x| x.cushion == i)
                    .is_some_and(|x| x.feasibility.feasible())
            })
            .collect();
        figs.push(Figure {
            id: "figure-pareto".into(),
            title: format!("Pareto front of {} against {}", names[0], names[1]),
            caption: "The line joins the best trade-offs any cushion within the bounds can reach; triangles are the catalogue's \
                      cushions. A cushion far above and to the right of the line is beaten on both counts by a design on it. \
                      The circled balanced design is the design on the front never far behind the front's best on either \
                      objective (the smallest worst shortfall): a cushion to make, not the pick in stock of the decision; the knee is where a little more of one buys the most of the other. Dashed lines are limits; \
                      crossed cushions break one."
                .to_string() + &if n > REPORT_TOP { format!(" The best {REPORT_TOP} of the {n} cushions are drawn.") } else { String::new() },
            svg: figures::pareto(
                &p.evaluator,
                &p.outcome.front,
                &points,
                (0, 1),
                &r.constraints,
                Some(&point_feasible),
                p.compromise.as_ref().map(|c| c.index),
                p.knee.as_ref().map(|k| k.index),
            )?,
        });
    }
    Ok(figs)
}

/// The cushion's values of the catalogue's extra columns `extra` (empty where it has none).
fn extra_cells(extra: &[String], c: &crate::design::catalog::Cushion) -> Vec<String> {
    extra
        .iter()
        .map(|k| {
            c.extra
                .iter()
                .find(|(f, _)| f == k)
                .map(|(_, v)| v.clone())
                .unwrap_or_default()
        })
        .collect()
}

/// The report as one HTML document.
pub fn render(r: &ReportData) -> Result<String> {
    let mut out = String::new();
    header_section(&mut out, r);
    decision_section(&mut out, r);
    glossary_section(&mut out, r);
    figures_section(&mut out, r)?;
    ranking_section(&mut out, r);
    optimum_section(&mut out, r);
    front_section(&mut out, r);
    model_section(&mut out, r);
    validation_section(&mut out, r);
    run_section(&mut out, r);
    Ok(out)
}

/// The document head, the title, the client line and the navigation.
fn header_section(out: &mut String, r: &ReportData) {
    let d = &r.decision;
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n",
        escape(&d.title)
    );
    let _ = writeln!(out, "<h1>{}</h1>", escape(&d.title));
    if let Some(f) = &r.client_file {
        let _ = writeln!(
            out,
            "<p class=\"meta\">Date: {} · client file <code>{}</code> · model {} · cushionopt {}</p>",
            escape(&f.date),
            escape(&f.name),
            escape(r.model.id()),
            escape(&r.version)
        );
    }
    out.push_str("<nav><a href=\"#decision\">Decision</a><a href=\"#glossary\">Terms</a><a href=\"#figures\">Figures</a><a href=\"#ranking\">Ranking</a><a href=\"#optimum\">Optimum</a><a href=\"#front\">Pareto front</a><a href=\"#model\">Model</a><a href=\"#validation\">Validation</a><a href=\"#run\">Reproduce</a></nav>\n");
}

/// The decision: the client first, then the answer in words and in the units people read.
fn decision_section(out: &mut String, r: &ReportData) {
    let d = &r.decision;
    out.push_str("<section id=\"decision\"><h2>Decision</h2>");
    if let Some(sentence) = &d.client {
        let _ = write!(out, "<p class=\"lead client\">{}</p>", escape(sentence));
    }
    for w in &d.warnings {
        let _ = write!(out, "<p class=\"warn\">Warning: {}</p>", escape(w));
    }
    if let Some(w) = bottoming_warning(r) {
        let _ = write!(out, "<p class=\"warn\">Warning: {}</p>", escape(&w));
    }
    let pick_name = d.pick.map(|i| r.catalog.cushions[i].name.clone());
    let mut lead = escape(&d.lead);
    if let Some(name) = &pick_name {
        let e = escape(name);
        lead = lead.replacen(&e, &format!("<strong>{e}</strong>"), 1);
    }
    let _ = write!(out, "<p class=\"lead\">{lead}</p>");
    let _ = write!(out, "<p class=\"scope\">{}</p>", escape(&d.scope));
    if let Some(name) = &pick_name {
        key_figures_table(out, r, name);
    }
    if !d.excluded.is_empty() {
        excluded_line(out, r);
    }
    if let Some(f) = &r.client_file {
        clinic_notes(out, f);
    }
    if r.decision.pick.is_some() {
        short_list(out, r);
    }
    if !r.changes.is_empty() {
        let _ = write!(
            out,
            "<p>What-if changes applied to the model: <code>{}</code>.</p>",
            escape(&r.changes.join(", "))
        );
    }
    if let Some(robust) = &r.robust {
        robust_section(out, r, robust);
    }
    let _ = write!(
        out,
        "<p class=\"note\">Comfort and health bands: {}.</p>",
        escape(crate::exposure::daily::GUIDANCE_NOTE)
    );
    out.push_str("</section>\n");
}

/// The key figures' table: the pick (`name`) beside the client's current cushion and the best in
/// stock on each objective, with the reference to judge it by.
fn key_figures_table(out: &mut String, r: &ReportData, name: &str) {
    let d = &r.decision;
    out.push_str("<h3>Key figures</h3>");
    let current = r
        .decision
        .key_figures
        .first()
        .and_then(|k| k.current.as_ref())
        .is_some();
    let current_name = r
        .client_current
        .map(|i| r.catalog.cushions[i].name.clone())
        .unwrap_or_default();
    let mut header = vec!["objective".to_string(), format!("{name} (pick)")];
    if current {
        header.push(format!("{current_name} (now)"));
    }
    header.extend([
        "best in stock".to_string(),
        "pick against it".to_string(),
        "reference".to_string(),
    ]);
    let cell = |v: &str, band: &str| {
        if band.is_empty() {
            v.to_string()
        } else {
            format!("{v}: {band}")
        }
    };
    let rows: Vec<Vec<String>> = d
        .key_figures
        .iter()
        .map(|k| {
            let mut row = vec![
                format!("{} ({})", k.words, k.name),
                cell(&k.pick, &k.pick_band),
            ];
            if let Some((v, band)) = &k.current {
                row.push(cell(v, band));
            }
            row.push(format!("{}: {}", k.best_name, k.best));
            row.push(k.against_best_short.clone());
            row.push(k.reference.clone());
            row
        })
        .collect();
    let text: Vec<usize> = (0..header.len()).collect();
    out.push_str("<div class=\"key\">");
    table_text_cols(out, &header, &rows, &[], &text);
    out.push_str("</div>");
}

/// The line naming the cushions the limits or plausibility leave out (the first 12, and how
/// many more), each with why.
fn excluded_line(out: &mut String, r: &ReportData) {
    let d = &r.decision;
    let shown = d.excluded.len().min(12);
    let items: Vec<String> = d.excluded[..shown]
        .iter()
        .map(|e| {
            format!(
                "{} ({})",
                escape(&r.catalog.cushions[e.cushion].name),
                escape(&e.why)
            )
        })
        .collect();
    let _ = write!(
        out,
        "<p>Excluded by the limits or as implausible: {}{}.</p>",
        items.join(", "),
        if d.excluded.len() > shown {
            format!(" and {} more (see the ranking)", d.excluded.len() - shown)
        } else {
            String::new()
        }
    );
}

/// The clinician's fields to fill in (name, date seen, notes) and the link that saves the client
/// file the report carries.
fn clinic_notes(out: &mut String, f: &crate::study::report::ClientFileShown) {
    out.push_str(
        "<div class=\"clinic\"><p><label>Clinician:</label> <span class=\"field\" contenteditable=\"true\"></span> \
         <label>Date seen:</label> <span class=\"field short\" contenteditable=\"true\"></span></p>\
         <p><label>Notes:</label></p><div class=\"field notes\" contenteditable=\"true\"></div></div>",
    );
    let _ = write!(
        out,
        "<p class=\"note\">The client file this report was made from is carried in it: <a download=\"{}\" href=\"data:application/toml;charset=utf-8,{}\">save the client file</a> \
         (make the report again from it as the client file; a route it names is read relative to it).</p>",
        escape(&f.name),
        percent_encode(&f.text)
    );
}

/// The short list: the ranking's first cushions with their objectives, comfort bands, the
/// catalogue's own columns and, when a listed cushion breaks one, its broken limits.
fn short_list(out: &mut String, r: &ReportData) {
    let names = r.evaluator.names();
    let objectives = &r.evaluator.objectives;
    let extra = r.catalog.extra_field_names();
    let extra_of = |c: &crate::design::catalog::Cushion| extra_cells(&extra, c);
    let shown = r.ranking.len().min(DECISION_ROWS);
    // A "limits broken" column only when a listed cushion breaks one.
    let breaks = r
        .ranking
        .iter()
        .take(shown)
        .any(|x| !x.feasibility.feasible());
    let _ = write!(
        out,
        "<h3>Short list</h3><p class=\"note\">The first {shown} of the {} ranked cushions, in the order of the ranking{}; the full ranking is <a href=\"#ranking\">below</a>.</p>",
        r.ranking.len(),
        if names.len() > 1 { " (Pareto rank, then the compromise)" } else { "" }
    );
    let mut header = vec!["#".to_string(), "cushion".to_string()];
    if names.len() > 1 {
        header.push("Pareto rank".into());
    }
    for o in objectives {
        header.push(human_header(o.as_ref()));
        if is_weighted(o.as_ref()) {
            header.extend(band_headings(r, o.as_ref()));
        }
    }
    let first_extra = header.len();
    header.extend(extra.iter().cloned());
    if breaks {
        header.push("limits broken".into());
    }
    let mut text_cols: Vec<usize> = vec![1];
    if breaks {
        text_cols.push(header.len() - 1);
    }
    let mut k = if names.len() > 1 { 3 } else { 2 };
    for o in objectives {
        k += 1;
        if is_weighted(o.as_ref()) {
            // The words are text; a seat value before them is a number.
            k += band_headings(r, o.as_ref()).len() - 1;
            text_cols.push(k);
            k += 1;
        }
    }
    for (i, name) in extra.iter().enumerate() {
        let numeric = r.catalog.cushions.iter().all(|c| {
            c.extra
                .iter()
                .find(|(f, _)| f == name)
                .is_none_or(|(_, v)| v.trim().parse::<f64>().is_ok())
        });
        if !numeric {
            text_cols.push(first_extra + i);
        }
    }
    let (rows, shade) = ranked_rows(
        r,
        shown,
        |x, c| vec![x.rank.to_string(), c.name.clone()],
        true,
        breaks,
        &extra_of,
    );
    out.push_str("<div class=\"short\">");
    table_text_cols(out, &header, &rows, &shade, &text_cols);
    out.push_str("</div>");
}

/// The terms the report uses.
fn glossary_section(out: &mut String, r: &ReportData) {
    out.push_str(
        "<section id=\"glossary\"><h2>Terms used in this report</h2><dl class=\"glossary\">",
    );
    for (term, words) in glossary(r) {
        let _ = write!(out, "<dt>{}</dt><dd>{}</dd>", escape(term), escape(&words));
    }
    out.push_str("</dl></section>\n");
}

/// The figures, drawn from the report's data.
fn figures_section(out: &mut String, r: &ReportData) -> Result<()> {
    out.push_str("<section id=\"figures\"><h2>Figures</h2>");
    for f in &figures_of(r)? {
        let _ = write!(
            out,
            "<figure id=\"{}\"><h3>{}</h3>{}<figcaption>{}</figcaption></figure>",
            escape(&f.id),
            escape(&f.title),
            f.svg.trim_start_matches(|c: char| c != '<'),
            escape(&f.caption)
        );
        out.push('\n');
    }
    out.push_str("</section>\n");

    Ok(())
}

/// The ranking of the catalogue.
fn ranking_section(out: &mut String, r: &ReportData) {
    let setting = &r.evaluator.setting;
    let names = r.evaluator.names();
    let objectives = &r.evaluator.objectives;
    let big = r.ranking.len() > REPORT_TOP;
    let extra = r.catalog.extra_field_names();
    let extra_of = |c: &crate::design::catalog::Cushion| extra_cells(&extra, c);
    let limited = !r.constraints.is_empty();
    out.push_str("<section id=\"ranking\"><h2>Ranking of the catalogue</h2>");
    let _ = write!(
        out,
        "<p>Ordered by Pareto rank (1 = no other cushion is better in every objective; shaded), then by {}.{} Band {}–{} Hz, surface {}, speed {} m/s.{}</p>",
        if names.len() > 1 { "the compromise (the smallest worst shortfall)".to_string() } else { escape(names[0]) },
        if limited {
            " Cushions that meet every limit come first; the others follow with the limits they break."
        } else {
            ""
        },
        num(setting.fmin_hz),
        num(setting.fmax_hz),
        escape(&setting.surface.describe()),
        num(setting.speed_m_s),
        match &r.evaluator.route {
            Some(sweep) => format!(
                " The route objectives are simulated over the route {}.",
                escape(&sweep.route.describe())
            ),
            None => String::new(),
        }
    );
    if big {
        let front = r.ranking.iter().filter(|x| x.pareto_rank == 1).count();
        let _ = write!(
            out,
            "<p class=\"lead\">The catalogue has {} cushions: this report shows the best {REPORT_TOP} of the ranking ({front} cushions are non-dominated). \
             For the full table: <code>{}</code></p>",
            r.ranking.len(),
            escape(&r.full_ranking)
        );
    }
    let mut header = strings(&["rank", "cushion", "category", "k2 (N/m)", "c2 (N·s/m)"]);
    if names.len() > 1 {
        header.push("Pareto rank".into());
    }
    for o in objectives {
        header.push(human_header(o.as_ref()));
    }
    let first_extra = header.len();
    header.extend(extra.iter().cloned());
    if limited {
        header.push("limits broken".into());
    }
    let (rrows, shade) = ranked_rows(
        r,
        REPORT_TOP,
        |x, c| {
            vec![
                x.rank.to_string(),
                c.name.clone(),
                c.category.clone().unwrap_or_default(),
                num(c.stiffness_n_per_m),
                num(c.damping_n_s_per_m),
            ]
        },
        false,
        limited,
        &extra_of,
    );
    let mut text_cols = vec![1, 2];
    text_cols.extend((first_extra..header.len()).filter(|i| {
        rrows
            .iter()
            .any(|row| !row[*i].is_empty() && row[*i].trim().parse::<f64>().is_err())
    }));
    table_text_cols(out, &header, &rrows, &shade, &text_cols);
    bottoming_table(r, out);
    out.push_str("</section>\n");
}

/// The optimum: an engineering result, not a cushion in stock; every objective of it shown.
fn optimum_section(out: &mut String, r: &ReportData) {
    let objectives = &r.evaluator.objectives;
    // Optimum: an engineering result, not a cushion in stock; every objective of it is shown.
    out.push_str("<section id=\"optimum\"><h2>Optimum</h2>");
    let single = &r.optimum;
    let onames = single.evaluator.names();
    let d = &single.outcome.optimum;
    let evaluations = single.outcome.evaluations;
    let _ = write!(
        out,
        "<p>The design (k2, c2) that minimises {}{} within the search bounds, found from {} evaluations. It is a design to \
         make, not a cushion in stock, so the decision above does not name it.</p>",
        escape(onames[0]),
        if r.constraints.iter().any(|c| c.target == crate::design::constraint::Limited::Objective) {
            " that meets the limits on objectives"
        } else {
            ""
        },
        evaluations
    );
    let mut h = strings(&["k2 (N/m)", "c2 (N·s/m)"]);
    let mut row = vec![num(d.stiffness_n_per_m), num(d.damping_n_s_per_m)];
    h.extend(objectives.iter().map(|o| human_header(o.as_ref())));
    row.extend(
        objectives
            .iter()
            .zip(&r.optimum_all)
            .map(|(o, v)| num(v * crate::present::figures::human_unit(o.unit()).0)),
    );
    table(out, &h, &[row], &[]);
    let on_bounds = single.on_bounds(d);
    if !on_bounds.is_empty() {
        let on: Vec<String> = on_bounds
            .iter()
            .map(|b| bound_words(*b, b.value(&single.bounds)))
            .collect();
        let _ = write!(
            out,
            "<p>The optimum sits on the {}, so a design past {} might do better by {}: it is where the search stopped, \
             not a cushion to make as it is. Widen the search bounds to look further.</p>",
            on.join(" and the "),
            if on.len() > 1 { "them" } else { "it" },
            escape(onames[0])
        );
    }
    let front_on_bounds = r
        .front
        .as_ref()
        .map(|p| (p.front_points_on_bounds(), p.outcome.front.len()));
    if let Some((n, of)) = front_on_bounds.filter(|(n, _)| *n > 0) {
        let _ = write!(
            out,
            "<p>{n} of the {of} points of the Pareto front sit on a search bound.</p>"
        );
    }
    out.push_str("</section>\n");
}

/// The Pareto front of the first two objectives.
fn front_section(out: &mut String, r: &ReportData) {
    out.push_str("<section id=\"front\"><h2>Pareto front</h2>");
    match &r.front {
        Some(p) => {
            let fnames = p.evaluator.names();
            let front = &p.outcome.front;
            let _ = write!(
                out,
                "<p>{} designs on the front of {} against {}: no design within the bounds is better in both.</p>",
                front.len(),
                escape(fnames[0]),
                escape(fnames[1])
            );
            let mut h = strings(&["#", "k2 (N/m)", "c2 (N·s/m)"]);
            h.extend(fnames.iter().map(|n| named_header(r, n)));
            let rows: Vec<Vec<String>> = front
                .iter()
                .enumerate()
                .map(|(i, d)| {
                    let mut row = vec![
                        (i + 1).to_string(),
                        num(d.stiffness_n_per_m),
                        num(d.damping_n_s_per_m),
                    ];
                    row.extend(
                        fnames
                            .iter()
                            .zip(&d.values)
                            .map(|(n, v)| named_value(r, n, *v)),
                    );
                    row
                })
                .collect();
            // About a dozen evenly spread points in view, all of them one click away.
            let step = rows.len().div_ceil(12).max(1);
            let shown: Vec<Vec<String>> = rows
                .iter()
                .enumerate()
                .filter(|(i, _)| i % step == 0 || *i + 1 == rows.len())
                .map(|(_, r)| r.clone())
                .collect();
            out.push_str("<div class=\"screen\">");
            table(out, &h, &shown, &[]);
            out.push_str("</div>");
            more_open(
                out,
                "front",
                &format!("all {} designs of the front", rows.len()),
            );
            table(out, &h, &rows, &[]);
            out.push_str("</div>");
        }
        None => out.push_str("<p>Not computed.</p>"),
    }
    out.push_str("</section>\n");
}

/// The model's parameters.
fn model_section(out: &mut String, r: &ReportData) {
    out.push_str("<section id=\"model\"><h2>Model</h2>");
    let _ = write!(
        out,
        "<p>{} — {}</p>",
        escape(r.model.id()),
        escape(r.model.source())
    );
    let mrows: Vec<Vec<String>> = r
        .model
        .masses()
        .iter()
        .enumerate()
        .map(|(i, m)| {
            vec![
                (i + 1).to_string(),
                m.id.clone(),
                m.name.clone(),
                num(m.mass_kg),
            ]
        })
        .collect();
    table_text_cols(
        out,
        &strings(&["#", "id", "name", "mass (kg)"]),
        &mrows,
        &[],
        &[1, 2],
    );
    let end = |e: End| match e {
        End::Ground => "ground".to_string(),
        End::Mass(i) => r.model.masses()[i].id.clone(),
    };
    let lrows: Vec<Vec<String>> = r
        .model
        .links()
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let id = if i == r.model.cushion_link_index() && l.id != "cushion" {
                format!("{} (cushion)", l.id)
            } else {
                l.id.clone()
            };
            vec![
                id,
                end(l.from),
                end(l.to),
                num(l.stiffness_n_per_m),
                num(l.damping_n_s_per_m),
            ]
        })
        .collect();
    table_text_cols(
        out,
        &strings(&["link", "from", "to", "stiffness (N/m)", "damping (N·s/m)"]),
        &lrows,
        &[],
        &[0, 1, 2],
    );
    out.push_str("</section>\n");
}

/// The comparison with the paper's claims.
fn validation_section(out: &mut String, r: &ReportData) {
    out.push_str("<section id=\"validation\"><h2>Validation against the paper</h2>");
    match &r.validation {
        Some(rows) => {
            out.push_str("<p>Claims of Weerapong et al. (2021) beside what this model computes (recomputed for this report; docs/validation.md explains each difference), always on the paper's own seven cushions, whatever catalogue the report ranks. The model is not tuned to the text.</p>");
            let cells: Vec<Vec<String>> = rows
                .iter()
                .map(|c| vec![c.claim.clone(), c.paper.clone(), c.computed.clone(), c.verdict.clone()])
                .collect();
            table_with_class(out, "text", &strings(&["claim", "paper", "cushionopt", "verdict"]), &cells, &[]);
        }
        None => out.push_str("<p>This model does not have the paper's masses (chassis, pelvis, head): no comparison with the paper applies.</p>"),
    }
    out.push_str("</section>\n");
}

/// What was run, to reproduce the report.
fn run_section(out: &mut String, r: &ReportData) {
    let n = r.catalog.cushions.len();
    let extra = r.catalog.extra_field_names();
    let extra_of = |c: &crate::design::catalog::Cushion| extra_cells(&extra, c);
    out.push_str("<section id=\"run\"><h2>What was run</h2>");
    let _ = write!(
        out,
        "<p>cushionopt {} — <code>{}</code></p><p>Catalogue: {} ({n} cushions). Model description as read:</p>",
        escape(&r.version),
        escape(&r.command),
        escape(&r.catalog_source),
    );
    more_open(out, "model-file", "model file");
    let _ = write!(out, "<pre>{}</pre></div>", escape(&r.model_text));
    let crows: Vec<Vec<String>> = r
        .catalog
        .cushions
        .iter()
        .take(REPORT_TOP)
        .map(|c| {
            let mut row = vec![
                c.id.clone(),
                c.name.clone(),
                c.category.clone().unwrap_or_default(),
                num(c.stiffness_n_per_m),
                num(c.damping_n_s_per_m),
            ];
            row.extend(extra_of(c));
            row
        })
        .collect();
    more_open(
        out,
        "catalogue",
        &format!(
            "catalogue{}",
            if n > REPORT_TOP {
                format!(" (the first {REPORT_TOP} of {n} rows; the file holds them all)")
            } else {
                String::new()
            }
        ),
    );
    let mut h = strings(&["id", "name", "category", "k2 (N/m)", "c2 (N·s/m)"]);
    h.extend(extra.iter().cloned());
    let mut cols = vec![0, 1, 2];
    cols.extend((5..h.len()).filter(|i| {
        crows
            .iter()
            .any(|row| !row[*i].is_empty() && row[*i].trim().parse::<f64>().is_err())
    }));
    table_text_cols(out, &h, &crows, &[], &cols);
    out.push_str("</div></section>\n</body></html>\n");
}

/// The ranking under uncertainty: the verdict in words, then per cushion how often it is the
/// pick and each objective's median and 10th–90th percentiles.
fn robust_section(out: &mut String, r: &ReportData, robust: &crate::study::robust::RobustStudy) {
    let ids: Vec<&str> = r.catalog.cushions.iter().map(|c| c.name.as_str()).collect();
    let u = &robust.spec.uncertainty;
    let _ = write!(
        out,
        "<p>Under uncertainty (log-normal, independent per value; relative standard deviation: occupant {} %, cushion {} %, chair {} %; {} samples, seed {}): <strong>{}</strong>.</p>",
        num(100.0 * u.occupant),
        num(100.0 * u.cushion),
        num(100.0 * u.chair),
        robust.spec.samples,
        robust.spec.seed,
        escape(&robust.verdict(&ids))
    );
    let objectives = &r.evaluator.objectives;
    let mut header = strings(&[
        "cushion",
        "pick in stock (% of samples)",
        "in the top three (%)",
    ]);
    header.extend(objectives.iter().map(|o| {
        format!(
            "{}: median [10th–90th percentile]",
            human_header(o.as_ref())
        )
    }));
    let rows: Vec<Vec<String>> = r
        .ranking
        .iter()
        .map(|x| {
            let c = &robust.cushions[x.cushion];
            let mut row = vec![
                r.catalog.cushions[x.cushion].name.clone(),
                format!(
                    "{:.1} ± {:.1}",
                    100.0 * c.p_best,
                    100.0 * robust.standard_error(c.p_best)
                ),
                format!("{:.1}", 100.0 * c.p_top3),
            ];
            row.extend(c.objectives.iter().zip(objectives).map(|(s, o)| {
                let f = crate::present::figures::human_unit(o.unit()).0;
                format!(
                    "{} [{}–{}]",
                    num(s.median * f),
                    num(s.p10 * f),
                    num(s.p90 * f)
                )
            }));
            row
        })
        .collect();
    table(out, &header, &rows, &[]);
}
