//! Rank a small clinic's cushion stock for one client through the library API.
//!
//! The clinic keeps four cushions; the client rides mostly on a class C pavement at walking pace.
//! We want a low weighted head acceleration (comfort) without a cushion that sags too far.
//!
//! Run with `cargo run --example rank_clinic`.

use cushionopt::prelude::*;

const CLINIC_STOCK: &str = "\
id,name,category,stiffness_n_per_m,damping_n_s_per_m,price_eur
roho-low-profile,Roho Low Profile,air,68600,1015,420
jay-j2,Jay J2 Deep Contour,gel,39970,571,510
comfort-mate,Comfort Mate Foam,foam,183200,1689,95
house-foam,House foam (measured 2026),foam,120000,900,60
";

fn main() -> Result<(), Error> {
    let catalog = Catalog::from_csv_str(CLINIC_STOCK, "clinic-stock.csv")?;
    // The seed model, with this client's head a little heavier than the model's 5.5 kg.
    let model = Model::built_in("weerapong2021").expect("built in");
    let heavier_head = Change::new(Parameter::Mass("head".into()), 6.0); // kg
    let scenario = Scenario::from_changes(model, catalog, Some("house-foam"), vec![heavier_head])?;
    let question = ObjectiveQuestion {
        names: vec!["head-weighted".into(), "static-sag".into()],
        band_hz: Setting::DEFAULT_BAND_HZ,
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: parse_speed("1m/s")?,
        route: None,
    };
    let study = rank(&scenario, &question)?;
    let (catalog, ranking) = (&scenario.catalog, &study.ranking);
    println!("rank  pareto  cushion                      a_w head (m/s²)  sag (mm)  price (EUR)");
    for r in ranking {
        let c = &catalog.cushions[r.cushion];
        let price = c
            .extra
            .iter()
            .find(|(k, _)| k == "price_eur")
            .map(|(_, v)| v.as_str());
        println!(
            "{:>4}  {:>6}  {:<27}  {:>15.4}  {:>8.2}  {:>11}",
            r.rank,
            r.pareto_rank,
            c.name,
            r.objectives[0],
            r.objectives[1] * 1e3,
            price.unwrap_or("-")
        );
    }
    // Every cushion on the first front is a defensible choice; the clinician weighs the rest.
    // The first front checked by brute force: exactly the cushions no other one dominates.
    let dominates = |a: &[f64], b: &[f64]| {
        a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
    };
    for r in ranking {
        let dominated = ranking
            .iter()
            .any(|o| dominates(&o.objectives, &r.objectives));
        assert_eq!(r.pareto_rank == 1, !dominated, "front of {}", r.cushion);
    }

    // The same under this client's limits: at most 15 mm of sag and a budget of 300 EUR (a
    // column of the stock file). Cushions that meet both are ranked; the others say why not.
    let limits = [
        ConstraintSpec::parse_for_catalog("static-sag<=15mm", &scenario.model, catalog)?,
        ConstraintSpec::on_column("price_eur", 300.0),
    ];
    let limited = rank_constrained(&scenario, &question, &[], &limits)?;
    println!("\nunder {}:", {
        let d: Vec<String> = limits.iter().map(|c| c.describe()).collect();
        d.join(", ")
    });
    for r in &limited.ranking {
        let c = &catalog.cushions[r.cushion];
        let why: Vec<String> = r
            .feasibility
            .violations
            .iter()
            .map(|v| {
                let limit = &limits[v.constraint];
                format!(
                    "{} {} > {}",
                    v.name,
                    limit.show(v.value),
                    limit.given.echo()
                )
            })
            .collect();
        println!(
            "{:>4}  {:<27}  {}",
            r.rank,
            c.name,
            if why.is_empty() {
                "meets the limits".into()
            } else {
                why.join("; ")
            }
        );
    }
    // The verdicts checked against the unlimited ranking's own sag and the stock file's prices.
    for r in &limited.ranking {
        let unlimited = ranking
            .iter()
            .find(|u| u.cushion == r.cushion)
            .expect("ranked");
        let price: f64 = catalog.cushions[r.cushion]
            .extra
            .iter()
            .find(|(k, _)| k == "price_eur")
            .and_then(|(_, v)| v.parse().ok())
            .expect("every stock row has a price");
        let meets = unlimited.objectives[1] <= 15e-3 && price <= 300.0;
        assert_eq!(r.feasibility.feasible(), meets, "verdict on {}", r.cushion);
    }
    Ok(())
}
