//! Where the linear model stops being true on a client's route: each cushion's peak compression
//! over one trip (static sag plus dynamic travel, the time domain's one rule,
//! [`crate::response::time::CushionCompression`]) beside its thickness, where the catalogue
//! gives one (`thickness_mm`).
//!
//! A cushion compressed to its thickness has bottomed out: the occupant sits on the seat pan
//! through it, the real cushion stiffens sharply where the linear spring and damper go on as
//! before, so the response computed beyond that instant is not the chair's, and the tissue under
//! the pelvis takes the impact. The margin is what the objective `bottoming-margin` measures.

use crate::error::Result;
use crate::objective::route::RouteSweep;
use crate::study::{ObjectiveQuestion, Scenario};
use rayon::prelude::*;

/// One cushion's compression over the route.
#[derive(Debug, Clone, PartialEq)]
pub struct CushionBottoming {
    /// Index into the catalogue's cushions.
    pub cushion: usize,
    /// The static sag under the seat and occupant, m (the spectral objectives' static-sag).
    pub static_sag_m: f64,
    /// The largest compression over one trip, m.
    pub peak_compression_m: f64,
    /// The cushion's thickness, m, when the catalogue gives it.
    pub thickness_m: Option<f64>,
}

impl CushionBottoming {
    /// Thickness minus peak compression, m, when the thickness is known.
    pub fn margin_m(&self) -> Option<f64> {
        self.thickness_m.map(|t| t - self.peak_compression_m)
    }

    /// Whether the cushion bottoms out on the route (known only with a thickness).
    pub fn bottoms_out(&self) -> Option<bool> {
        self.margin_m().map(|m| m <= 0.0)
    }
}

/// Every cushion of the scenario's catalogue's peak compression on its model over the
/// question's route (None without a route), in the catalogue's order.
pub fn catalog_compression(
    scenario: &Scenario,
    question: &ObjectiveQuestion,
) -> Result<Option<Vec<CushionBottoming>>> {
    let (model, catalog) = (&scenario.model, &scenario.catalog);
    let Some(route) = &question.route else {
        return Ok(None);
    };
    let sweep = RouteSweep::tracking_compression(model, route, question.band_hz, &[], true)?;
    let rows = catalog
        .cushions
        .par_iter()
        .enumerate()
        .map(|(i, c)| {
            let v = sweep.evaluate(c.stiffness_n_per_m, c.damping_n_s_per_m)?;
            let sag = crate::model::system::System::assemble(
                &model.with_cushion(c.stiffness_n_per_m, c.damping_n_s_per_m)?,
            )
            .static_sag_m()?;
            Ok(CushionBottoming {
                cushion: i,
                static_sag_m: sag,
                peak_compression_m: v
                    .peak_compression_m
                    .expect("the sweep tracks the compression"),
                thickness_m: c.thickness_m(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Some(rows))
}
