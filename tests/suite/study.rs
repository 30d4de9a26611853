//! The study layer as a front end uses it: typed inputs in, plain data out.

use crate::common;

use cushionopt::design::catalog::Catalog;
use cushionopt::error::{Error, Input};
use cushionopt::load::road::{RoadClass, Surface};
use cushionopt::model::system::System;
use cushionopt::model::{Model, ModelBuilder};
use cushionopt::objective::{Setting, OBJECTIVES};
use cushionopt::response::frf::{frequency_response_reported, Excitation, Method};
use cushionopt::study::rank::rank;
use cushionopt::study::ObjectiveQuestion;

/// A 4-DOF chair and occupant whose masses are not called `head` or `seat`; the file names
/// them instead.
const CUSTOM: &str = r#"
[model]
id = "custom"
cushion_link = "pad"
head = "skull"
seat = "platform"

[[mass]]
id = "frame"
mass_kg = 15.0
[[mass]]
id = "platform"
mass_kg = 2.0
[[mass]]
id = "trunk"
mass_kg = 50.0
[[mass]]
id = "skull"
mass_kg = 5.0

[[link]]
id = "wheels"
from = "ground"
to = "frame"
stiffness_n_per_m = 60000
damping_n_s_per_m = 800
[[link]]
id = "pad"
from = "frame"
to = "platform"
stiffness_n_per_m = 80000
damping_n_s_per_m = 700
[[link]]
id = "buttocks"
from = "platform"
to = "trunk"
stiffness_n_per_m = 30000
damping_n_s_per_m = 500
[[link]]
id = "neck"
from = "trunk"
to = "skull"
stiffness_n_per_m = 40000
damping_n_s_per_m = 300
"#;

fn question(names: &[&str]) -> ObjectiveQuestion {
    ObjectiveQuestion {
        names: names.iter().map(|s| s.to_string()).collect(),
        band_hz: Setting::DEFAULT_BAND_HZ,
        surface: Surface::Iso8608(RoadClass::C),
        speed_m_s: 1.0,
        route: None,
    }
}

#[test]
fn a_model_that_names_its_head_and_seat_runs_every_objective() {
    let model = Model::from_toml_str(CUSTOM, "custom.toml").unwrap();
    assert_eq!(model.head_dof(), Some(3));
    assert_eq!(model.seat_dof(), Some(1));
    let mut names: Vec<&str> = OBJECTIVES.iter().map(|o| o.0).collect();
    names.extend(["weighted-acceleration:trunk", "peak:trunk"]);
    let study = rank(
        &common::scenario(&model, &Catalog::built_in()),
        &question(&names),
    )
    .unwrap();
    assert_eq!(study.objectives.len(), names.len());
    for r in &study.ranking {
        assert!(
            r.objectives.iter().all(|v| v.is_finite() && *v > 0.0),
            "{r:?}"
        );
    }
    // The named head is the skull: head-weighted equals the general form at `skull`.
    let both = rank(
        &common::scenario(&model, &Catalog::built_in()),
        &question(&[
            "head-weighted",
            "weighted-acceleration:skull",
            "head-peak",
            "peak:skull",
        ]),
    )
    .unwrap();
    for r in &both.ranking {
        assert_eq!(r.objectives[0], r.objectives[1]);
        assert_eq!(r.objectives[2], r.objectives[3]);
    }
}

/// Refused as a change of the cushion's own value: an input error located at the `--set`
/// change as written, in the words of the study that refuses it.
fn refused_as_a_cushion_change<T>(result: cushionopt::error::Result<T>, study: &str) {
    let Err(Error::Input(e)) = result else {
        panic!("{study}: a change of the cushion's own value must be refused");
    };
    let at = e.location.expect("located at the change");
    assert_eq!(
        (at.input, at.source.as_str()),
        (Some(Input::Set), "cushion.damping"),
        "{study}"
    );
    assert!(
        e.message.contains("has no effect") && e.message.contains(study),
        "{study}: {}",
        e.message
    );
    assert!(
        e.hint.unwrap().contains("add it to the catalogue"),
        "{study}"
    );
}

#[test]
fn the_catalogue_studies_themselves_refuse_a_change_of_the_cushions_own_value() {
    use cushionopt::design::optimize::Bounds;
    use cushionopt::model::{Change, Parameter};
    use cushionopt::study::optimize::{optimize, SearchSpec};
    use cushionopt::study::rank::{rank_constrained, rank_weighted};
    use cushionopt::study::robust::{robust_rank, RobustSpec, Uncertainty};
    use cushionopt::study::Scenario;
    let model = Model::built_in("weerapong2021").unwrap();
    // Each cushion of the catalogue brings its own damping: the change would be overridden.
    let damped = Scenario::from_changes(
        model.clone(),
        Catalog::built_in(),
        None,
        vec![Change::new(Parameter::Damping("cushion".into()), 900.0)],
    )
    .unwrap();
    let q = question(&["head-peak"]);
    refused_as_a_cushion_change(rank(&damped, &q), "ranking a catalogue");
    refused_as_a_cushion_change(rank_weighted(&damped, &q, &[1.0]), "ranking a catalogue");
    refused_as_a_cushion_change(
        rank_constrained(&damped, &q, &[], &[]),
        "ranking a catalogue",
    );
    let spec = RobustSpec {
        uncertainty: Uncertainty::default(),
        samples: 2,
        seed: 1,
    };
    refused_as_a_cushion_change(
        robust_rank(&damped, &q, &[], &[], &spec),
        "ranking a catalogue",
    );
    let search = SearchSpec {
        bounds: Bounds::DEFAULT,
        constraints: vec![],
        grid: 9,
        thickness_m: None,
    };
    refused_as_a_cushion_change(optimize(&damped, &q, &search), "optimising the cushion");
    // A change elsewhere is a what-if the ranking takes.
    let heavier = Scenario::from_changes(
        model,
        Catalog::built_in(),
        None,
        vec![Change::new(Parameter::Mass("head".into()), 6.0)],
    )
    .unwrap();
    assert_eq!(rank(&heavier, &q).unwrap().ranking.len(), 7);
}

#[test]
fn a_model_without_a_head_refuses_head_objectives_with_the_fix() {
    let text = CUSTOM.replace("head = \"skull\"\n", "");
    let model = Model::from_toml_str(&text, "custom.toml").unwrap();
    assert_eq!(model.head_dof(), None);
    let Err(Error::Input(e)) = rank(
        &common::scenario(&model, &Catalog::built_in()),
        &question(&["head-weighted"]),
    ) else {
        panic!("head-weighted without a head must be refused");
    };
    assert_eq!(e.location.unwrap().input, Some(Input::Objective));
    let hint = e.hint.unwrap();
    assert!(hint.contains("head = ") && hint.contains("skull"), "{hint}");
    // The general form still works on any mass.
    rank(
        &common::scenario(&model, &Catalog::built_in()),
        &question(&["weighted-acceleration:skull"]),
    )
    .unwrap();
}

#[test]
fn the_frequency_response_says_which_method_ran() {
    let model = Model::built_in("weerapong2021").unwrap();
    let system = System::assemble(&model);
    let f: Vec<f64> = (1..=50).map(|i| 0.5 * i as f64).collect();
    let modal =
        frequency_response_reported(&system, Excitation::Ground, &[8], &f, Method::Modal).unwrap();
    assert_eq!(modal.method, Method::Modal);
    assert!(modal.fallback_reason.is_none());
    let direct =
        frequency_response_reported(&system, Excitation::Ground, &[8], &f, Method::Direct).unwrap();
    assert_eq!(direct.method, Method::Direct);
    for (a, b) in modal.values[0].iter().zip(&direct.values[0]) {
        assert!((a - b).norm() <= 1e-9 * b.norm());
    }
}

#[test]
fn a_defective_system_falls_back_to_the_direct_solve_and_says_why() {
    // A critically damped oscillator has one double real pole with one eigenvector: the
    // pole-residue expansion does not exist, so the modal path must not be used.
    let k = 1000.0;
    let m = 1.0;
    let model = ModelBuilder::new("critical")
        .mass("a", None, m)
        .link("c", "ground", "a", k, 2.0 * (k * m).sqrt())
        .cushion_link("c")
        .build()
        .unwrap();
    let system = System::assemble(&model);
    let f: Vec<f64> = (1..=40).map(|i| 0.25 * i as f64).collect();
    let r =
        frequency_response_reported(&system, Excitation::Ground, &[0], &f, Method::Modal).unwrap();
    assert_eq!(
        r.method,
        Method::Direct,
        "the modal path was used on a defective system"
    );
    assert!(r.fallback_reason.is_some());
    // And the fallback is right: the closed form of a base-excited oscillator.
    for (h, &fi) in r.values[0].iter().zip(&f) {
        let s = num_complex::Complex64::new(0.0, 2.0 * std::f64::consts::PI * fi);
        let c = 2.0 * (k * m).sqrt();
        let exact = (c * s + k) / (m * s * s + c * s + k);
        assert!((h - exact).norm() <= 1e-12 * exact.norm());
    }
}

#[test]
fn without_a_cushion_id_the_model_files_own_cushion_is_used() {
    use cushionopt::study::Scenario;
    // The custom model's pad (80 kN/m, 700 N*s/m) is no catalogue cushion.
    let model = Model::from_toml_str(CUSTOM, "custom.toml").unwrap();
    let s = Scenario::new(model, Catalog::built_in(), None, &[]).unwrap();
    assert_eq!(s.cushion.id, Scenario::MODEL_CUSHION_ID);
    assert_eq!(
        (s.cushion.stiffness_n_per_m, s.cushion.damping_n_s_per_m),
        (80_000.0, 700.0)
    );
    assert_eq!(s.model.cushion().stiffness_n_per_m, 80_000.0);
    // The seed model's file holds Vector's values: the catalogue entry is recognised.
    let seed = Model::built_in("weerapong2021").unwrap();
    let s = Scenario::new(seed, Catalog::built_in(), None, &[]).unwrap();
    assert_eq!(s.cushion.id, "vector-vicair");
    // A named cushion replaces the model's.
    let model = Model::from_toml_str(CUSTOM, "custom.toml").unwrap();
    let s = Scenario::new(model, Catalog::built_in(), Some("jay-j2"), &[]).unwrap();
    assert_eq!(s.model.cushion().stiffness_n_per_m, 39_970.0);
}

/// A catalogue in which the first objective alone and the compromise disagree: `soft` is best
/// on head-weighted but sags the most; `middle` is never far from the best on either.
const DISAGREE: &str = "id,stiffness_n_per_m,damping_n_s_per_m\n\
soft,25000,400\n\
middle,90000,1200\n\
stiff,240000,2900\n\
other,60000,500\n";

#[test]
fn the_compromise_pick_is_the_definition_evaluated_by_brute_force() {
    use cushionopt::study::rank::rank_weighted;
    let model = Model::built_in("weerapong2021").unwrap();
    let catalog = Catalog::from_csv_str(DISAGREE, "disagree.csv").unwrap();
    let q = question(&["head-weighted", "static-sag"]);
    for weights in [vec![1.0, 1.0], vec![1.0, 4.0], vec![4.0, 1.0]] {
        let study = rank_weighted(&common::scenario(&model, &catalog), &q, &weights).unwrap();
        // Brute force: shortfalls over the catalogue, score = max weighted shortfall.
        let v: Vec<Vec<f64>> = (0..catalog.cushions.len())
            .map(|i| {
                study
                    .ranking
                    .iter()
                    .find(|r| r.cushion == i)
                    .unwrap()
                    .objectives
                    .clone()
            })
            .collect();
        let score = |i: usize| {
            (0..2)
                .map(|j| {
                    let lo = v.iter().map(|x| x[j]).fold(f64::INFINITY, f64::min);
                    let hi = v.iter().map(|x| x[j]).fold(f64::NEG_INFINITY, f64::max);
                    weights[j] * (v[i][j] - lo) / (hi - lo)
                })
                .fold(0.0, f64::max)
        };
        let pick = (0..v.len())
            .filter(|&i| {
                study
                    .ranking
                    .iter()
                    .find(|r| r.cushion == i)
                    .unwrap()
                    .pareto_rank
                    == 1
            })
            .min_by(|&a, &b| score(a).total_cmp(&score(b)))
            .unwrap();
        assert_eq!(study.ranking[0].cushion, pick, "weights {weights:?}");
        assert!((study.ranking[0].compromise_score.unwrap() - score(pick)).abs() < 1e-12);
        // best_on is each objective's own best, whatever the pick.
        for j in 0..2 {
            let b = (0..v.len())
                .min_by(|&a, &b| v[a][j].total_cmp(&v[b][j]))
                .unwrap();
            assert_eq!(study.best_on[j], b);
        }
    }
    let equal = rank_weighted(&common::scenario(&model, &catalog), &q, &[]).unwrap();
    let first_alone = equal.best_on[0];
    assert_ne!(
        equal.ranking[0].cushion, first_alone,
        "the catalogue is built so that the first objective alone and the compromise disagree"
    );
    // Weights change the pick: sag heavily weighted moves it to the stiffest cushion.
    let sag_heavy = rank_weighted(&common::scenario(&model, &catalog), &q, &[1.0, 10.0]).unwrap();
    assert_ne!(sag_heavy.ranking[0].cushion, equal.ranking[0].cushion);
    // One objective: the order is the value's alone.
    let one = rank(
        &common::scenario(&model, &catalog),
        &question(&["head-weighted"]),
    )
    .unwrap();
    assert!(one
        .ranking
        .windows(2)
        .all(|w| w[0].objectives[0] <= w[1].objectives[0]));
    assert!(one.ranking.iter().all(|r| r.compromise_score.is_none()));
}

#[test]
fn each_cushions_response_for_a_figure_is_the_direct_solve_with_that_cushion() {
    // `catalog_response` (the data the Bode and ratio figures draw) beside an independent route:
    // the model with that cushion assembled by hand and solved directly (one LU per frequency).
    use cushionopt::response::direct::direct_response;
    use cushionopt::study::frf::catalog_response;
    use cushionopt::study::Scenario;
    let model = Model::built_in("weerapong2021").unwrap();
    let scenario = Scenario::new(model.clone(), Catalog::built_in(), None, &[]).unwrap();
    let (head, pelvis) = (
        model.head_dof().unwrap(),
        model.mass_index("pelvis").unwrap(),
    );
    let f: Vec<f64> = (0..40).map(|i| 0.5 * 1.12f64.powi(i)).collect();
    let data = catalog_response(&scenario, Some(&[5, 1, 42]), &[head, pelvis], &f).unwrap();
    // Indices past the catalogue are not drawn; the order asked for is kept.
    assert_eq!(
        data.cushions.iter().map(|c| c.cushion).collect::<Vec<_>>(),
        [5, 1]
    );
    assert_eq!(data.output_ids, ["head", "pelvis"]);
    for c in &data.cushions {
        let cushion = &scenario.catalog.cushions[c.cushion];
        let system = System::assemble(
            &model
                .with_cushion(cushion.stiffness_n_per_m, cushion.damping_n_s_per_m)
                .unwrap(),
        );
        for (k, &hz) in f.iter().enumerate() {
            let y = direct_response(&system, Excitation::Ground, hz).unwrap();
            for (j, &dof) in [head, pelvis].iter().enumerate() {
                let e = (c.response[j][k] - y[dof]).norm() / y[dof].norm();
                // The modal expansion is checked against the direct solve to 1e-9
                // (response::modal); a few ulps of conditioning beside that.
                assert!(e < 1e-8, "{} at {hz} Hz: {e}", cushion.id);
            }
        }
    }
}

#[test]
fn the_modes_name_each_shape_entry_by_its_dof() {
    use cushionopt::study::modes::modes;
    use cushionopt::study::Scenario;
    let model = Model::built_in("weerapong2021").unwrap();
    let scenario = Scenario::new(model.clone(), Catalog::built_in(), None, &[]).unwrap();
    let m = modes(&scenario).unwrap();
    assert_eq!(m.undamped.len(), 9);
    assert_eq!(m.dof_ids, model.dof_ids());
    // Mass normalisation: Σ m_i φ_i² = 1 for each mode (M diagonal in this model).
    for i in 0..m.undamped.len() {
        let norm: f64 = m
            .named_shape(i)
            .iter()
            .map(|(id, x)| model.masses()[model.mass_index(id).unwrap()].mass_kg * x * x)
            .sum();
        assert!((norm - 1.0).abs() < 1e-10, "mode {}: {norm}", i + 1);
    }
    assert!(m
        .undamped
        .windows(2)
        .all(|w| w[0].frequency_hz <= w[1].frequency_hz));
}

#[test]
fn a_dof_list_and_a_drive_are_read_by_one_grammar() {
    use cushionopt::response::frf::Excitation;
    use cushionopt::study::frf::parse_drive;
    use cushionopt::study::{dof, dofs};
    let model = Model::built_in("weerapong2021").unwrap();
    let all: Vec<usize> = (0..model.masses().len()).collect();
    assert_eq!(dofs(&model, "all", Input::Output).unwrap(), all);
    assert_eq!(
        dofs(&model, "", Input::Output).unwrap(),
        Vec::<usize>::new()
    );
    let (head, pelvis) = (
        dof(&model, "head", Input::Output).unwrap(),
        dof(&model, "pelvis", Input::Output).unwrap(),
    );
    assert_eq!(
        dofs(&model, "head, pelvis", Input::Output).unwrap(),
        [head, pelvis]
    );
    // A wrong id is located at the input, with the model's masses to choose from.
    let Err(Error::Input(e)) = dofs(&model, "head,heda", Input::RelativeTo) else {
        panic!("a wrong id is bad input")
    };
    assert!(e.to_string().contains("heda"), "{e}");
    assert_eq!(parse_drive(&model, "ground").unwrap(), Excitation::Ground);
    let seat = dof(&model, "seat", Input::Drive).unwrap();
    assert_eq!(
        parse_drive(&model, "force:seat").unwrap(),
        Excitation::Force(seat)
    );
    assert!(matches!(
        parse_drive(&model, "shaker"),
        Err(Error::Input(_))
    ));
    assert!(matches!(
        parse_drive(&model, "force:wing"),
        Err(Error::Input(_))
    ));
}

#[test]
fn typed_changes_make_the_scenario_the_written_ones_make() {
    use cushionopt::model::{Change, Parameter};
    use cushionopt::study::Scenario;
    let model = Model::built_in("weerapong2021").unwrap();
    let written = Scenario::new(
        model.clone(),
        Catalog::built_in(),
        Some("jay-j2"),
        &["head.mass=6kg".into(), "rear-tires.stiffness=3kN/m".into()],
    )
    .unwrap();
    let typed = Scenario::from_changes(
        model.clone(),
        Catalog::built_in(),
        Some("jay-j2"),
        vec![
            Change::new(Parameter::Mass("head".into()), 6.0),
            Change::new(Parameter::Stiffness("rear-tires".into()), 3000.0),
        ],
    )
    .unwrap();
    assert_eq!(typed.changes, written.changes);
    assert_eq!(
        System::assemble(&typed.model).stiffness,
        System::assemble(&written.model).stiffness
    );
    assert_eq!(
        typed.model.masses()[typed.model.mass_index("head").unwrap()].mass_kg,
        6.0
    );
    // A typed change is checked as it is applied: an unknown mass is bad input.
    let wrong = Scenario::from_changes(
        model,
        Catalog::built_in(),
        None,
        vec![Change::new(Parameter::Mass("wing".into()), 6.0)],
    );
    assert!(matches!(wrong, Err(Error::Input(_))));
}
