//! Values that are accepted but unlikely to be meant: a catalogue or model cushion outside what a
//! real cushion can be (stiffness outside 1 kN/m–10 MN/m, damping outside 1–100 000 N·s/m, a
//! static sag over 150 mm: [`crate::model::ranges`]), most often a unit slip such as kN/m
//! written as N/m. Returned as data; a front end shows them (the command line on stderr).

use crate::design::catalog::Catalog;
use crate::error::{Location, Result};
use crate::model::ranges::{cushion_warnings, Warning};
use crate::model::system::System;
use crate::model::Model;
use crate::response::cushion_sweep::CushionSweep;

/// Warnings for the cushion written in `model` (read from `model_source`, a path or a name for
/// people) and for every cushion of `catalog` (from `catalog_source`), with the static sag each
/// gives on `model`.
pub fn warnings(
    model: &Model,
    model_source: &str,
    catalog: &Catalog,
    catalog_source: &str,
) -> Result<Vec<Warning>> {
    let sweep = CushionSweep::new(&System::assemble(model), &[], &[])?;
    let sag = |k: f64, c: f64| sweep.response(k, c).static_sag_m;
    let link = model.cushion();
    let (k, c) = (link.stiffness_n_per_m, link.damping_n_s_per_m);
    let link_field = format!("link `{}`", link.id);
    let mut out = cushion_warnings(
        &format!("the cushion of model {}", model.id()),
        k,
        c,
        Some(sag(k, c)),
        |f| Location::new(model_source).field(format!("{link_field}.{f}")),
    );
    for (i, x) in catalog.cushions.iter().enumerate() {
        out.extend(cushion_warnings(
            &format!("cushion `{}` (entry {} of the catalogue)", x.id, i + 1),
            x.stiffness_n_per_m,
            x.damping_n_s_per_m,
            Some(sag(x.stiffness_n_per_m, x.damping_n_s_per_m)),
            |f| Location::new(catalog_source).field(format!("{}.{f}", x.id)),
        ));
    }
    Ok(out)
}

/// Warnings for what-if changes that set the cushion's stiffness or damping (`cushion.stiffness=45`:
/// 45 N/m, most likely meant as kN/m), by the same ranges as a catalogue cushion's, each located
/// at the change as given. The static sag is that of the scenario's model (all changes applied).
pub fn change_warnings(scenario: &super::Scenario) -> Vec<Warning> {
    use crate::model::Parameter;
    let model = &scenario.model;
    let cushion = model.cushion();
    let on_cushion = |id: &str| {
        model
            .link_index(id)
            .is_some_and(|i| model.links()[i].id == cushion.id)
    };
    let (k, c) = (cushion.stiffness_n_per_m, cushion.damping_n_s_per_m);
    let sag = CushionSweep::new(&System::assemble(model), &[], &[])
        .ok()
        .map(|s| s.response(k, c).static_sag_m);
    let mut out = Vec::new();
    for change in &scenario.changes {
        let field = match &change.parameter {
            Parameter::Stiffness(id) if on_cushion(id) => "stiffness_n_per_m",
            Parameter::Damping(id) if on_cushion(id) => "damping_n_s_per_m",
            _ => continue,
        };
        let given = change.to_string();
        let stiffness = field == "stiffness_n_per_m";
        let (unit, low) = if stiffness {
            (
                "N/m",
                crate::model::ranges::PLAUSIBLE_CUSHION_STIFFNESS_N_PER_M.0,
            )
        } else {
            (
                "N*s/m",
                crate::model::ranges::PLAUSIBLE_CUSHION_DAMPING_N_S_PER_M.0,
            )
        };
        let v = crate::units::significant(change.value, 6);
        let p = &change.parameter;
        let hint = match (change.value < low, stiffness) {
            (true, true) => format!(
                "a value without a unit is in N/m: if {v} is in kN/m, write its unit (`{p}={v}kN/m`)"
            ),
            (true, false) => format!(
                "a value without a unit is in N*s/m: if {v} is in kN*s/m, write {} (`{p}={}N*s/m`)",
                crate::units::significant(change.value * 1e3, 6),
                crate::units::significant(change.value * 1e3, 6)
            ),
            (false, true) => {
                format!("a value without a unit is in {unit}: check it, or write its unit (`{p}=30kN/m`)")
            }
            (false, false) => format!(
                "a value without a unit is in {unit}: check it, or write its unit (`{p}=840N*s/m`)"
            ),
        };
        out.extend(
            cushion_warnings(
                &format!("the cushion of model {} as changed", model.id()),
                k,
                c,
                sag,
                |f| Location::given(crate::error::Input::Set, given.clone()).field(f),
            )
            .into_iter()
            .filter(|w| w.location.field.as_deref() == Some(field))
            .map(|w| Warning {
                hint: hint.clone(),
                ..w
            }),
        );
    }
    out
}

/// A warning when a route's legs hold steps, bumps, gaps or measured profiles and the
/// scenario's model has no wheels: every ground link then rides the profile as a point, so a
/// curb is an ideal jump of the ground under the whole chair at once, and VDV and MTVV (which
/// weigh peaks to the fourth power) come out several times those of a chair rolling over it on
/// wheels (the example route's seat-vdv-daily is about 4× the wheeled model's for the same
/// cushion). Empty when the scenario's model has wheels or the route has only flat and ISO
/// 8608 legs.
pub fn route_warnings(
    scenario: &super::Scenario,
    route: Option<&crate::load::route::Route>,
) -> Vec<Warning> {
    use crate::load::profile::Segment;
    let model = &scenario.model;
    let Some(route) = route else {
        return Vec::new();
    };
    if !model.wheels().is_empty() {
        return Vec::new();
    }
    let sharp: Vec<String> = route
        .segments
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let what = match &s.segment {
                Segment::Step { .. } => "a step",
                Segment::Bump { .. } => "a bump",
                Segment::Gaps { .. } => "gaps",
                Segment::File { .. } => "a measured profile",
                Segment::Flat { .. } | Segment::Iso8608 { .. } => return None,
            };
            Some(format!("leg {} ({what})", i + 1))
        })
        .collect();
    if sharp.is_empty() {
        return Vec::new();
    }
    vec![Warning {
        location: Location::new(&route.source),
        message: format!(
            "model {} has no wheels, so the route's {} {} ridden as by a point under the whole chair at once: \
             a curb is an ideal jump, and the route objectives (VDV, MTVV, A(8)) come out several times too high",
            model.id(),
            sharp.join(", "),
            if sharp.len() == 1 { "is" } else { "are" }
        ),
        hint: "use a model with wheels (the built-in weerapong2021-wheels: 8-in casters ahead of 24-in rear wheels) for a route with steps, bumps or gaps".into(),
    }]
}
