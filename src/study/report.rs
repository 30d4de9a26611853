//! The report's question answered as data: the ranking, the optimum of the first objective, the
//! front of the first two, the decision, the curves and modes its figures draw, the paper
//! comparison, the ranking under uncertainty and the margin against bottoming out.
//! The presentation stage's `present::report::render` lays a [`ReportData`] out as one HTML page;
//! a web page or a notebook can show the same numbers without it.

use super::bottoming::{catalog_compression, CushionBottoming};
use super::decision::{decide, ClientContext, Decision, DecisionRequest};
use super::frf::{catalog_response, CatalogResponse};
use super::modes::{modes, ModesStudy};
use super::optimize::{optimize_observed, FrontSpec, OptimizeStudy, SearchSpec};
use super::paper::{paper_comparison, ClaimRow};
use super::progress::Progress;
use super::rank::rank_constrained;
use super::robust::{robust_rank_observed, RobustSpec, RobustStudy};
use super::{ObjectiveQuestion, Scenario};
use crate::design::catalog::Catalog;
use crate::design::constraint::ConstraintSpec;
use crate::design::rank::RankedCushion;
use crate::error::Result;
use crate::model::Model;
use crate::objective::Evaluator;
use crate::response::frf::{frequency_grid, Spacing};

/// The default objectives of a report: comfort, sag (they conflict) and the paper's peak.
pub const REPORT_DEFAULT_OBJECTIVES: [&str; 3] = ["head-weighted", "static-sag", "head-peak"];

/// Cushions whose transfer functions the report computes: a bigger catalogue by the best of its
/// ranking (a figure's palette stays distinct for 20).
pub const FIGURE_CURVES: usize = 20;

/// The band of the head-to-pelvis ratio, Hz: the paper's Figure 2.
pub const RATIO_BAND_HZ: (f64, f64) = (0.5, 11.0);

/// What a report is about and how it was asked for.
pub struct ReportRequest<'a> {
    /// The model, catalogue, cushion and changes.
    pub scenario: &'a Scenario,
    /// The objectives (the first leads the ranking figure and the optimum; the first two make
    /// the front) and their setting.
    pub question: &'a ObjectiveQuestion,
    /// The optimiser's bounds and constraints.
    pub search: &'a SearchSpec,
    /// The front's refinement and the compromise weights of the first two objectives.
    pub front: &'a FrontSpec,
    /// The compromise weights of the ranking, one per objective (empty for 1 each).
    pub weights: &'a [f64],
    /// Limits on the ranking (objectives or catalogue columns); those on objectives should also
    /// be in `search`, so that the optimum and the front meet them.
    pub constraints: &'a [ConstraintSpec],
    /// Frequencies of the transfer functions computed for the figures, and their spacing.
    pub points: usize,
    /// The spacing of those frequencies.
    pub spacing: Spacing,
    /// The changes as the user wrote them (`rear-tires.stiffness=3000`).
    pub changes_text: &'a [String],
    /// The model description as read (built-in text or the file's), embedded for reproduction.
    pub model_text: &'a str,
    /// Where the catalogue comes from, for people.
    pub catalog_source: &'a str,
    /// How the report was asked for (a command line), shown so that it can be reproduced.
    pub command: &'a str,
    /// The client the report is for: pseudonymous id, body mass (kg) and the catalogue index of
    /// the current cushion.
    pub client: Option<(&'a str, Option<f64>, Option<usize>)>,
    /// The client file as read, to carry in the report: (file name, text, the date of the
    /// report as the front end gives it, `2026-12-17`).
    pub client_file: Option<(&'a str, &'a str, &'a str)>,
    /// A ranking under uncertainty to add, when asked for.
    pub robust: Option<RobustSpec>,
    /// How to get the whole ranking as a table (a command line), for a big catalogue.
    pub full_ranking: &'a str,
    /// Told of the optimisations' and the uncertainty's evaluations as they run.
    pub progress: &'a dyn Progress,
}

/// The client file as carried in the report: its name, its text and the date of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ClientFileShown {
    /// The file's name (no directory), for saving it back out.
    pub name: String,
    /// The file's text, as read.
    pub text: String,
    /// The date the report was made (`2026-12-17`), given by the front end.
    pub date: String,
}

/// Everything a report shows, computed: owned data, no presentation.
pub struct ReportData {
    /// cushionopt's version.
    pub version: String,
    /// The command line that made the report.
    pub command: String,
    /// The model ranked on (the scenario's: cushion and changes in).
    pub model: Model,
    /// The model description as read (built-in text or the file), embedded for reproduction.
    pub model_text: String,
    /// The what-if changes applied on top of the description, as written.
    pub changes: Vec<String>,
    /// The catalogue ranked.
    pub catalog: Catalog,
    /// Where the catalogue comes from, for people.
    pub catalog_source: String,
    /// The evaluator of the ranking (its setting is the report's band and surface).
    pub evaluator: Evaluator,
    /// The catalogue's ranking by the evaluator's objectives.
    pub ranking: Vec<RankedCushion>,
    /// The limits the ranking was computed under (empty for none).
    pub constraints: Vec<ConstraintSpec>,
    /// The optimum of the first objective within the search bounds.
    pub optimum: OptimizeStudy,
    /// Every objective of the ranking at the optimum design (in the evaluator's order).
    pub optimum_all: Vec<f64>,
    /// The Pareto front of the first two objectives, with two or more.
    pub front: Option<OptimizeStudy>,
    /// How to get the whole ranking as a table, in the front end's words (a command line);
    /// shown when the report summarises a big catalogue.
    pub full_ranking: String,
    /// The comparison with the paper's claims (on the paper's own seven cushions), when the
    /// model has the paper's masses.
    pub validation: Option<Vec<ClaimRow>>,
    /// The decision in words ([`decide`]).
    pub decision: Decision,
    /// The catalogue index of the client's current cushion, when there is one.
    pub client_current: Option<usize>,
    /// The client file the report was made from, carried in it; `None` without a client.
    pub client_file: Option<ClientFileShown>,
    /// The ranking under uncertainty, when one was asked for.
    pub robust: Option<RobustStudy>,
    /// With a route: each cushion's peak compression over it beside its thickness, in the
    /// catalogue's order ([`catalog_compression`]).
    pub bottoming: Option<Vec<CushionBottoming>>,
    /// The catalogue indices of the cushions whose transfer functions are computed (the best
    /// [`FIGURE_CURVES`] of the ranking, ascending).
    pub curves: Vec<usize>,
    /// Ground to head of those cushions over the question's band (the paper's Figure 3), when
    /// the model names its head.
    pub transmissibility: Option<CatalogResponse>,
    /// Ground to head and to pelvis over [`RATIO_BAND_HZ`] (the paper's Figure 2 is their
    /// ratio), when the model has both.
    pub head_to_pelvis: Option<CatalogResponse>,
    /// The spacing of the transfer functions' frequencies.
    pub spacing: Spacing,
    /// The modes of the model with the scenario's cushion.
    pub modes: ModesStudy,
}

/// The catalogue indices of the first `top` cushions of `ranking`, ascending.
pub fn best_indices(ranking: &[RankedCushion], top: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = ranking.iter().take(top).map(|r| r.cushion).collect();
    idx.sort_unstable();
    idx
}

/// What a report is called where it refuses a change of the cushion's own values
/// ([`Scenario::refuse_cushion_changes`]).
pub(crate) const REPORTING: &str = "ranking and optimising the cushion";

/// Computes everything a report shows. Refuses a what-if change of the cushion's own stiffness
/// or damping ([`Scenario::refuse_cushion_changes`]), before any work: the ranking and the
/// optimum give every cushion its own.
pub fn report(r: &ReportRequest) -> Result<ReportData> {
    let scenario = r.scenario;
    scenario.refuse_cushion_changes(REPORTING)?;
    let model = &scenario.model;
    let catalog = &scenario.catalog;
    let names = &r.question.names;
    let ranked = rank_constrained(scenario, r.question, r.weights, r.constraints)?;

    // The optimum of the first objective, and the front of the first two.
    let optimum = optimize_observed(
        scenario,
        &r.question.with_names(&names[..1]),
        r.search,
        &FrontSpec::default(),
        r.progress,
    )?;
    let front = if names.len() >= 2 {
        Some(optimize_observed(
            scenario,
            &r.question.with_names(&names[..2]),
            r.search,
            r.front,
            r.progress,
        )?)
    } else {
        None
    };

    // The transfer functions of the best of the ranking, and the modes.
    let curves = best_indices(&ranked.ranking, FIGURE_CURVES);
    let (transmissibility, head_to_pelvis) = match model.head_dof() {
        Some(head) => {
            let band = frequency_grid(
                r.question.band_hz.0,
                r.question.band_hz.1,
                r.points,
                r.spacing,
            )?;
            let ratio = match model.mass_index("pelvis") {
                Some(pelvis) => {
                    let band =
                        frequency_grid(RATIO_BAND_HZ.0, RATIO_BAND_HZ.1, r.points, r.spacing)?;
                    Some(catalog_response(
                        scenario,
                        Some(&curves),
                        &[head, pelvis],
                        &band,
                    )?)
                }
                None => None,
            };
            (
                Some(catalog_response(scenario, Some(&curves), &[head], &band)?),
                ratio,
            )
        }
        None => (None, None),
    };

    // The paper's claims are compared on its own seven cushions, whatever catalogue the report
    // ranks.
    let validation = paper_comparison(scenario)?;
    let robust = match &r.robust {
        Some(spec) => Some(robust_rank_observed(
            scenario,
            r.question,
            r.weights,
            r.constraints,
            spec,
            r.progress,
        )?),
        None => None,
    };
    let decision = decide(&DecisionRequest {
        scenario,
        catalog_source: r.catalog_source,
        evaluator: &ranked.evaluator,
        ranking: &ranked.ranking,
        constraints: r.constraints,
        weights: r.weights,
        client: r.client.map(|(id, body_mass_kg, current)| ClientContext {
            id,
            body_mass_kg,
            current,
        }),
        robust: robust.as_ref(),
    })?;
    // Every objective of the ranking at the optimum, so that none of them is hidden.
    let o = &optimum.outcome.optimum;
    let optimum_all = ranked
        .evaluator
        .evaluate(o.stiffness_n_per_m, o.damping_n_s_per_m)?;
    Ok(ReportData {
        version: crate::VERSION.to_string(),
        command: r.command.to_string(),
        model: model.clone(),
        model_text: r.model_text.to_string(),
        changes: r.changes_text.to_vec(),
        catalog: catalog.clone(),
        catalog_source: r.catalog_source.to_string(),
        bottoming: catalog_compression(scenario, r.question)?,
        evaluator: ranked.evaluator,
        ranking: ranked.ranking,
        constraints: r.constraints.to_vec(),
        optimum,
        optimum_all,
        front,
        full_ranking: r.full_ranking.to_string(),
        validation,
        decision,
        client_current: r.client.and_then(|(_, _, current)| current),
        client_file: r.client_file.map(|(name, text, date)| ClientFileShown {
            name: name.to_string(),
            text: text.to_string(),
            date: date.to_string(),
        }),
        robust,
        curves,
        transmissibility,
        head_to_pelvis,
        spacing: r.spacing,
        modes: modes(scenario)?,
    })
}
