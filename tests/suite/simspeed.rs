//! The CSV-only skip of the ISO 2631-1 evaluation of a simulated output against the evaluation
//! itself. (The modal hot loop against the sequential recurrences and the matrix exponential is a
//! unit test of `response::time`, where the loop is.)

use cushionopt::exposure::{self, ChannelWeighting, Options};

#[test]
fn a_quiet_evaluation_is_one_without_warnings_or_refusal() {
    // evaluates_quietly must say exactly when evaluate succeeds with no warning.
    let wave = |n: usize, amplitude: f64| -> Vec<f64> {
        (0..n)
            .map(|k| amplitude * (0.01 * k as f64).sin())
            .collect()
    };
    let mut cases: Vec<(Vec<f64>, f64)> = Vec::new();
    for rate in [100.0, 198.0, 200.0, 640.0, 2000.0, 0.0, -5.0, f64::NAN] {
        for n in [0, 1, 2, 150, 199, 200, 640, 2000, 2001, 5000] {
            cases.push((wave(n, 1.0), rate));
        }
    }
    let mut loud = wave(5000, 1.0);
    loud[4000] = 2e6;
    cases.push((loud, 2000.0));
    let mut bad = wave(5000, 1.0);
    bad[17] = f64::NAN;
    cases.push((bad, 2000.0));
    cases.push((wave(5000, 1e6), 2000.0));
    let mut quiet = 0;
    for (signal, rate) in &cases {
        let evaluated = exposure::evaluate(
            signal,
            *rate,
            ChannelWeighting::Wk,
            Options { remove_mean: false },
        );
        let silent = matches!(&evaluated, Ok(e) if e.warnings.is_empty());
        assert_eq!(
            exposure::evaluates_quietly(signal, *rate),
            silent,
            "{} samples at {rate} Hz: {:?}",
            signal.len(),
            evaluated.map(|e| e.warnings)
        );
        quiet += silent as usize;
    }
    assert!(quiet >= 5, "{quiet} quiet cases");
}
