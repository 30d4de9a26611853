//! The rigid-disc wheel envelope over a road with a threshold, slats and curbs, written out for
//! bench/wheel_envelope_vs_numpy.py, which recomputes it by brute force in numpy.
//!
//! The profile is laid as `simulate` lays it at 1 m/s and 2000 Hz (points every 0.5 mm): an
//! ISO 8608 class C road of `--length` metres, a 13 mm threshold, 10 mm slats every 100 mm, a
//! 20 mm step up, a class E stretch, a 50 mm curb drop and level ground. Both wheels of
//! `weerapong2021-wheels` (casters R = 101.6 mm, rear wheels R = 305 mm, 0.42 m behind) are
//! rolled over it at the samples of a 2000 Hz record.
//!
//! Writes `DIR/points.csv` (x_m,z_m) and `DIR/envelope.csv` (x_m,front_m,rear_m), all values in
//! shortest round-trip form, and prints one line of JSON with the in-process times (best of
//! `--repeats`) of `envelope` and of the brute-force `envelope_reference` on the same input.
//!
//! Run with `cargo run --release --example wheel_envelope -- [DIR] [--length 20] [--repeats 3]`
//! (DIR defaults to `cushionopt-wheel-envelope` in the system's temporary folder).

use cushionopt::load::profile::{Profile, Realisation, Segment};
use cushionopt::load::road::RoadClass;
use cushionopt::model::wheel;
use std::fmt::Write as _;
use std::time::Instant;

const SPEED_M_S: f64 = 1.0;
const RATE_HZ: f64 = 2000.0;
const RADII_M: [f64; 2] = [0.1016, 0.305];
const WHEELBASE_M: f64 = 0.42;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).peekable();
    // Without a DIR (as CI runs every example), the files go to the system's temporary folder.
    let dir = match args.next_if(|a| !a.starts_with("--")) {
        Some(d) => std::path::PathBuf::from(d),
        None => std::env::temp_dir().join("cushionopt-wheel-envelope"),
    };
    let (mut length_m, mut repeats) = (20.0, 3usize);
    while let Some(flag) = args.next() {
        let value = args.next().ok_or("a flag needs a value")?;
        match flag.as_str() {
            "--length" => length_m = value.parse()?,
            "--repeats" => repeats = value.parse()?,
            other => return Err(format!("unknown option {other}").into()),
        }
    }
    let segments = [
        Segment::Iso8608 {
            class: RoadClass::C,
            length_m,
        },
        Segment::Bump {
            height_m: 0.013,
            length_m: 0.06,
        },
        Segment::Flat { length_m: 0.5 },
        Segment::Gaps {
            width_m: 0.01,
            spacing_m: 0.1,
            length_m: 2.0,
        },
        Segment::Step { height_m: 0.02 },
        Segment::Iso8608 {
            class: RoadClass::E,
            length_m: 3.0,
        },
        Segment::Step { height_m: -0.05 },
        Segment::Flat { length_m: 1.0 },
    ];
    let h = 1.0 / RATE_HZ;
    let path = Profile::build(
        &segments,
        &Realisation {
            seed: 7,
            band_cycles_per_m: (0.5 / SPEED_M_S, 80.0 / SPEED_M_S),
            max_spacing_m: SPEED_M_S * h,
        },
    )?;
    let samples = ((path.length_m() + WHEELBASE_M) / SPEED_M_S * RATE_HZ) as usize + 1;
    // The front wheel's abscissae; the rear wheel's are a wheelbase behind (the same grid as
    // `simulate`, x = v·t − behind).
    let front_x: Vec<f64> = (0..samples).map(|k| SPEED_M_S * (k as f64 * h)).collect();
    let rear_x: Vec<f64> = front_x.iter().map(|x| x - WHEELBASE_M).collect();

    let mut time_fast = f64::INFINITY;
    let mut time_reference = f64::INFINITY;
    let mut fast = Vec::new();
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        fast = vec![
            wheel::envelope(&path.points, RADII_M[0], &front_x),
            wheel::envelope(&path.points, RADII_M[1], &rear_x),
        ];
        time_fast = time_fast.min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let reference = [
            wheel::envelope_reference(&path.points, RADII_M[0], &front_x),
            wheel::envelope_reference(&path.points, RADII_M[1], &rear_x),
        ];
        time_reference = time_reference.min(t0.elapsed().as_secs_f64());
        let same = fast
            .iter()
            .zip(&reference)
            .all(|(f, r)| f.iter().zip(r).all(|(a, b)| a.to_bits() == b.to_bits()));
        if !same {
            return Err("envelope and envelope_reference differ".into());
        }
    }

    std::fs::create_dir_all(&dir)?;
    let mut text = String::from("x_m,z_m\n");
    for (x, z) in &path.points {
        writeln!(text, "{x:?},{z:?}")?;
    }
    std::fs::write(dir.join("points.csv"), text)?;
    let mut text = String::from("x_front_m,x_rear_m,front_m,rear_m\n");
    for k in 0..samples {
        writeln!(
            text,
            "{:?},{:?},{:?},{:?}",
            front_x[k], rear_x[k], fast[0][k], fast[1][k]
        )?;
    }
    std::fs::write(dir.join("envelope.csv"), text)?;
    println!(
        "{{\"points\": {}, \"samples\": {samples}, \"radii_m\": [{}, {}], \"threads\": {}, \
         \"envelope_s\": {time_fast:.6}, \"envelope_reference_s\": {time_reference:.6}}}",
        path.points.len(),
        RADII_M[0],
        RADII_M[1],
        rayon::current_num_threads()
    );
    Ok(())
}
