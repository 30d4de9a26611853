//! Design a cushion and ask a suspension what-if, through the library's study layer.
//!
//! 1. The (k2, c2) that minimises the ISO 2631-1 weighted head acceleration on a class C
//!    pavement at 1 m/s, with the cushion's static sag held to 10 mm.
//! 2. The Pareto front between comfort and sag, and where the paper's cushions stand.
//! 3. The same optimum with softer rear tyres (a suspension what-if).
//!
//! Run with `cargo run --example design_cushion`.

use cushionopt::prelude::*;
use cushionopt::study::optimize::place_catalog;

fn main() -> Result<(), Error> {
    let model = Model::built_in("weerapong2021").expect("built in");
    // The model with its own cushion, and the paper's cushions to place against the results.
    let scenario = Scenario::new(model.clone(), Catalog::built_in(), None, &[])?;
    let comfort = ObjectiveQuestion {
        names: vec!["head-weighted".into()],
        band_hz: Setting::DEFAULT_BAND_HZ,
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: 1.0,
        route: None,
    };
    let sag_limit = ConstraintSpec::parse("static-sag<=10mm", &model)?;
    let search = SearchSpec {
        bounds: Bounds::DEFAULT,
        constraints: vec![sag_limit.clone()],
        grid: 33,
        thickness_m: None,
    };

    // 1. One objective, one constraint; the study keys values by the evaluator's names.
    let best = optimize(&scenario, &comfort, &search)?;
    let sag = best.evaluator.index_of("static-sag").expect("constrained");
    let d = &best.outcome.optimum;
    println!(
        "best cushion with sag <= {} mm: k2 = {:.0} N/m, c2 = {:.0} N*s/m, a_w head = {:.4} m/s², sag = {:.2} mm",
        sag_limit.limit * 1e3,
        d.stiffness_n_per_m,
        d.damping_n_s_per_m,
        d.values[0],
        d.values[sag] * 1e3
    );
    assert!(d.values[sag] <= sag_limit.limit * (1.0 + 1e-9));

    // 2. The trade-off itself, with the paper's cushions placed against it.
    let both = comfort.with_names(&["head-weighted".into(), "static-sag".into()]);
    let front_study = optimize(
        &scenario,
        &both,
        &SearchSpec {
            constraints: vec![],
            ..search.clone()
        },
    )?;
    let front = &front_study.outcome.front;
    println!(
        "Pareto front: {} designs from a_w {:.3} m/s² (sag {:.1} mm) to a_w {:.3} m/s² (sag {:.1} mm)",
        front.len(),
        front[0].values[0],
        front[0].values[1] * 1e3,
        front[front.len() - 1].values[0],
        front[front.len() - 1].values[1] * 1e3
    );
    let catalog = &scenario.catalog;
    for p in place_catalog(&scenario, &front_study)? {
        println!(
            "  {:<18} a_w {:.3} m/s², sag {:>5.2} mm{}",
            catalog.cushions[p.index].id,
            p.values[0],
            p.values[1] * 1e3,
            if p.dominated_by_front {
                "  (a design on the front beats it in both)"
            } else {
                ""
            }
        );
    }

    // 3. What-if: rear tyres half as stiff (a typed change, validated with the whole model).
    let softer = Scenario::new(
        model,
        scenario.catalog.clone(),
        None,
        &["rear-tires.stiffness=3000".to_string()],
    )?;
    let soft = optimize(&softer, &comfort, &search)?.outcome.optimum;
    println!(
        "with rear tyres at 3000 N/m: k2 = {:.0} N/m, c2 = {:.0} N*s/m, a_w head = {:.4} m/s² ({:+.2} %)",
        soft.stiffness_n_per_m,
        soft.damping_n_s_per_m,
        soft.values[0],
        100.0 * (soft.values[0] / d.values[0] - 1.0)
    );
    Ok(())
}
