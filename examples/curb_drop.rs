//! Simulate a curb drop through the library's prelude: the seed model on the Jay J2 cushion rolls
//! 1 m of level ground at 1 m/s, drops 50 mm and rolls on for 8 m.
//!
//! The head's displacement, measured from the static equilibrium on the upper level, must come
//! to rest 50 mm lower: every ground link has dropped by 50 mm, and a linear chair on lower
//! ground sits in the same equilibrium shifted by the drop (a check of statics beside the
//! dynamics).
//!
//! Run with `cargo run --example curb_drop`.

use cushionopt::prelude::*;

fn main() -> Result<(), Error> {
    let model = Model::built_in("weerapong2021").expect("built in");
    let scenario = Scenario::new(model, Catalog::built_in(), Some("jay-j2"), &[])?;
    let head = scenario
        .model
        .head_dof()
        .expect("the seed model names its head");
    let drop_m = parse_length("-50mm")?;
    let curb = [
        Segment::Flat { length_m: 1.0 },
        Segment::Step { height_m: drop_m },
        Segment::Flat { length_m: 8.0 },
    ];
    let run = |quantity| {
        let options = SimulateOptions::new(vec![head], quantity);
        simulate(&scenario, &curb, 1.0, &options)
    };
    let (moved, shaken) = (run(Quantity::Displacement)?, run(Quantity::Acceleration)?);
    let (x, a) = (&moved.responses[0], &shaken.responses[0]);
    println!(
        "curb drop of {} mm at 1 m/s on {}: head peak acceleration {:.2} m/s² at {:.3} s, \
         largest excursion {:.1} mm, at rest {:.2} mm below the start",
        -drop_m * 1e3,
        scenario.cushion.name,
        a.peak,
        a.peak_time_s,
        x.peak * 1e3,
        -x.values.last().expect("samples") * 1e3
    );
    // At rest 8 s after the drop: 50 mm lower, to a hundredth of a millimetre.
    let settled = x.values.last().expect("samples");
    assert!(
        (settled - drop_m).abs() < 1e-5,
        "the head settles at {settled} m, not {drop_m} m"
    );
    // The drop shakes the head; before it the ride is level, so nothing moves.
    let before = moved
        .time_s
        .iter()
        .position(|&t| t >= 0.9)
        .expect("1 m at 1 m/s");
    assert!(x.values[..before].iter().all(|v| v.abs() < 1e-9));
    assert!(a.peak_time_s > 1.0);
    Ok(())
}
