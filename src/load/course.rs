//! A course: the path a chair travels, segment after segment, each crossed at its own speed, and
//! the ground each of the chair's ground links meets on it. `simulate` (one speed over a profile)
//! and the route objectives (a client's route, a speed per segment) lay the chair by these rules.
//!
//! * **The path** is the segments laid end to end from x = 0 ([`Profile::build_with`]); an
//!   ISO 8608 segment is realised over the wavenumbers the time band reaches at its own speed
//!   (band / v) on a grid no coarser than one sample's travel (v·h).
//! * **The leading wheel's position** is piecewise linear in time: over each run of consecutive
//!   segments at one speed, x(t) = x₀ + v·(t − t₀). At one speed that is v·t exactly.
//! * **The trip** ends when the last wheel has left the path, travelling on at the last speed:
//!   the duration is the runs' times before the last, plus the last run's length and the
//!   wheelbase over its speed ((L + wheelbase)/v at one speed).
//! * **The ground under a link** is the path's envelope under its wheel ([`wheel::envelope`]) at
//!   the link's distance behind the leading wheel; links with the same wheel (every link without
//!   one) share one trace.
//! * **The sample rate** follows [`sample_rate_rules`] for the fastest, shortest feature of the
//!   course (the study module `crate::study::simulate` explains both needs).

use crate::error::Result;
use crate::load::profile::{Profile, Realisation, Segment};
use crate::load::route::{Route, RouteSegment};
use crate::model::system::System;
use crate::model::wheel;
use crate::model::Model;
use rayon::prelude::*;

/// Default sample rate ≥ this many times the top of the band.
pub const BAND_FACTOR_DEFAULT: f64 = 20.0;
/// Refused below this many times the top of the band.
pub const BAND_FACTOR_MIN: f64 = 8.0;
/// Default samples across the shortest feature.
pub const FEATURE_SAMPLES_DEFAULT: f64 = 10.0;
/// Refused below this many samples across the shortest feature.
pub const FEATURE_SAMPLES_MIN: f64 = 4.0;

/// The smallest of 1, 2, 5 × 10^k not below `x`.
fn nice_ceiling(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|&r| r >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * decade)
}

/// The default sample rate and the lowest one accepted (Hz) for a band top, a speed and the
/// profile's shortest feature.
pub fn sample_rate_rules(
    band_top_hz: f64,
    speed_m_s: f64,
    shortest_feature_m: Option<f64>,
) -> (f64, f64) {
    let crossing = shortest_feature_m.map(|l| speed_m_s / l);
    let default = (BAND_FACTOR_DEFAULT * band_top_hz)
        .max(crossing.map_or(0.0, |c| FEATURE_SAMPLES_DEFAULT * c));
    let minimum =
        (BAND_FACTOR_MIN * band_top_hz).max(crossing.map_or(0.0, |c| FEATURE_SAMPLES_MIN * c));
    (nice_ceiling(default), minimum)
}

/// Where one ground link meets the ground: its wheel's position along the chair and its radius
/// (both 0 for a link without a wheel: a point contact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelPlace {
    /// The link's index in the model.
    pub link: usize,
    /// The wheel's position along the chair, m.
    pub position_m: f64,
    /// The wheel's radius, m.
    pub radius_m: f64,
}

/// How a chair stands on the ground: where each of the system's ground inputs meets it, and the
/// leading wheel's position.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelLayout {
    /// The leading wheel's position along the chair, m ([`Model::lead_position_m`]).
    pub lead_m: f64,
    /// One place for each ground input of the system, in its order.
    pub places: Vec<WheelPlace>,
}

impl WheelLayout {
    /// The layout of `model`'s ground links, in the order of `system`'s ground inputs (`system`
    /// assembled from `model`).
    pub fn of(model: &Model, system: &System) -> WheelLayout {
        let places = system
            .ground_inputs
            .iter()
            .map(|g| {
                let w = model.wheel_of_link(g.link);
                WheelPlace {
                    link: g.link,
                    position_m: w.map_or(0.0, |w| w.position_m),
                    radius_m: w.map_or(0.0, |w| w.radius_m),
                }
            })
            .collect();
        WheelLayout {
            lead_m: model.lead_position_m(),
            places,
        }
    }

    /// The distance from the leading wheel to the last one, m (0 without wheels).
    pub fn wheelbase_m(&self) -> f64 {
        self.places
            .iter()
            .map(|p| self.lead_m - p.position_m)
            .fold(0.0, f64::max)
    }

    /// Each place's (position, radius), m, in the order of the ground inputs.
    pub fn geometry(&self) -> Vec<(f64, f64)> {
        self.places
            .iter()
            .map(|p| (p.position_m, p.radius_m))
            .collect()
    }

    /// How many distinct ground traces the layout meets (links with one wheel share one).
    pub fn distinct_traces(&self) -> usize {
        let mut g = self.geometry();
        g.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        g.dedup();
        g.len()
    }
}

/// The ground a layout meets on a course: each distinct trace once, and which trace each ground
/// input meets.
#[derive(Debug, Clone, PartialEq)]
pub struct LaidGround {
    /// The distinct traces, m, sampled at t_k = k·h, in the order the places first meet them.
    pub traces: Vec<Vec<f64>>,
    /// For each place of the layout, the index of its trace.
    pub trace_of: Vec<usize>,
}

/// Samples per task of a point contact's trace: each task works out its abscissae and heights in
/// memory it reuses, not in record-long buffers.
const POINT_CHUNK: usize = 1 << 15;

/// A run of consecutive segments crossed at one speed: where and when the leading wheel starts
/// it, the speed and its length.
#[derive(Debug, Clone, Copy)]
struct Run {
    start_s: f64,
    start_m: f64,
    speed_m_s: f64,
    length_m: f64,
}

/// A path of segments, each crossed at its own speed, and the seed of its ISO 8608 realisations.
#[derive(Debug, Clone, PartialEq)]
pub struct Course {
    /// The segments in order, each with its speed (m/s, positive and finite: the callers check).
    pub legs: Vec<RouteSegment>,
    /// The seed of the ISO 8608 realisations.
    pub seed: u64,
}

impl Course {
    /// `profile` crossed at one speed.
    pub fn at_speed(profile: &[Segment], speed_m_s: f64, seed: u64) -> Course {
        Course {
            legs: profile
                .iter()
                .map(|s| RouteSegment {
                    segment: s.clone(),
                    speed_m_s,
                })
                .collect(),
            seed,
        }
    }

    /// A client's route, each segment at its speed.
    pub fn of_route(route: &Route) -> Course {
        Course {
            legs: route.segments.clone(),
            seed: route.seed,
        }
    }

    /// The path's length, m.
    pub fn length_m(&self) -> f64 {
        self.legs.iter().map(|l| l.segment.length_m()).sum()
    }

    /// The shortest feature of any segment, m (None: no segment has one).
    pub fn shortest_feature_m(&self) -> Option<f64> {
        self.legs
            .iter()
            .filter_map(|l| l.segment.shortest_feature_m())
            .min_by(|a, b| a.total_cmp(b))
    }

    /// The default sample rate and the lowest one accepted (Hz) for the band top `band_top_hz`:
    /// what the most demanding segment asks at its speed ([`sample_rate_rules`]). At one speed
    /// that is the rule at the shortest feature (the rule is monotone in the feature's length).
    pub fn sample_rate_rules(&self, band_top_hz: f64) -> (f64, f64) {
        let featureless = sample_rate_rules(band_top_hz, 1.0, None);
        self.legs.iter().fold(featureless, |(d, m), l| {
            let (dl, ml) =
                sample_rate_rules(band_top_hz, l.speed_m_s, l.segment.shortest_feature_m());
            (d.max(dl), m.max(ml))
        })
    }

    /// The runs of consecutive segments at one speed, with their start times and positions.
    fn runs(&self) -> Vec<Run> {
        let mut runs: Vec<Run> = Vec::new();
        for leg in &self.legs {
            match runs.last_mut() {
                Some(run) if run.speed_m_s == leg.speed_m_s => {
                    run.length_m += leg.segment.length_m();
                }
                _ => {
                    let (start_s, start_m) = runs.last().map_or((0.0, 0.0), |r| {
                        (r.start_s + r.length_m / r.speed_m_s, r.start_m + r.length_m)
                    });
                    runs.push(Run {
                        start_s,
                        start_m,
                        speed_m_s: leg.speed_m_s,
                        length_m: leg.segment.length_m(),
                    });
                }
            }
        }
        runs
    }

    /// The time until the last wheel, `wheelbase_m` behind the leading one, has left the path, s.
    pub fn duration_s(&self, wheelbase_m: f64) -> f64 {
        match self.runs().last() {
            Some(r) => r.start_s + (r.length_m + wheelbase_m) / r.speed_m_s,
            None => 0.0,
        }
    }

    /// The realisation of segment `i` for the band `band_hz` at the step `step_s`.
    fn realisation(&self, i: usize, band_hz: (f64, f64), step_s: f64) -> Realisation {
        let v = self.legs[i].speed_m_s;
        Realisation {
            seed: self.seed,
            band_cycles_per_m: (band_hz.0 / v, band_hz.1 / v),
            max_spacing_m: v * step_s,
        }
    }

    /// Lays the path for the time band `band_hz` sampled at the step `step_s`.
    pub fn realise(&self, band_hz: (f64, f64), step_s: f64) -> Result<Profile> {
        let segments: Vec<Segment> = self.legs.iter().map(|l| l.segment.clone()).collect();
        Profile::build_with(&segments, |i| self.realisation(i, band_hz, step_s))
    }

    /// The ground each place of `layout` meets on `path` (this course, realised) at the
    /// `samples` times t_k = k·`step_s`.
    pub fn lay(
        &self,
        path: &Profile,
        layout: &WheelLayout,
        samples: usize,
        step_s: f64,
    ) -> LaidGround {
        let runs = self.runs();
        // The leading wheel's position at t: on the last run started by then.
        let lead_at = |t: f64| -> f64 {
            let j = runs.partition_point(|r| r.start_s <= t).saturating_sub(1);
            let r = runs[j];
            r.start_m + r.speed_m_s * (t - r.start_s)
        };
        let mut keys: Vec<(f64, f64)> = Vec::new();
        let mut traces: Vec<Vec<f64>> = Vec::new();
        let mut trace_of = Vec::with_capacity(layout.places.len());
        for place in &layout.places {
            let key = (place.position_m, place.radius_m);
            if let Some(g) = keys.iter().position(|&k| k == key) {
                trace_of.push(g);
                continue;
            }
            let behind = layout.lead_m - place.position_m;
            let at = |k0: usize, len: usize| -> Vec<f64> {
                (k0..k0 + len)
                    .map(|k| lead_at(k as f64 * step_s) - behind)
                    .collect()
            };
            let trace = if runs.is_empty() || samples == 0 {
                vec![0.0; samples]
            } else if place.radius_m == 0.0 {
                // A point contact, a chunk at a time (no record-long abscissae).
                let mut height = vec![0.0; samples];
                height
                    .par_chunks_mut(POINT_CHUNK)
                    .enumerate()
                    .for_each(|(c, out)| {
                        let x = at(c * POINT_CHUNK, out.len());
                        out.copy_from_slice(&wheel::envelope(&path.points, 0.0, &x));
                    });
                height
            } else {
                wheel::envelope(&path.points, place.radius_m, &at(0, samples))
            };
            keys.push(key);
            traces.push(trace);
            trace_of.push(traces.len() - 1);
        }
        LaidGround { traces, trace_of }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(length_m: f64) -> Segment {
        Segment::Flat { length_m }
    }

    #[test]
    fn at_one_speed_the_lead_is_v_t_and_the_trip_l_plus_wheelbase_over_v() {
        let c = Course::at_speed(
            &[flat(1.3), Segment::Step { height_m: -0.05 }, flat(2.1)],
            0.7,
            0,
        );
        let runs = c.runs();
        assert_eq!(runs.len(), 1);
        assert_eq!(c.duration_s(0.45), (c.length_m() + 0.45) / 0.7);
    }

    #[test]
    fn runs_start_where_and_when_the_last_one_ends() {
        let c = Course {
            legs: vec![
                RouteSegment {
                    segment: flat(10.0),
                    speed_m_s: 1.0,
                },
                RouteSegment {
                    segment: flat(6.0),
                    speed_m_s: 1.0,
                },
                RouteSegment {
                    segment: flat(3.0),
                    speed_m_s: 0.5,
                },
                RouteSegment {
                    segment: flat(4.0),
                    speed_m_s: 2.0,
                },
            ],
            seed: 0,
        };
        let runs = c.runs();
        assert_eq!(runs.len(), 3);
        assert_eq!((runs[1].start_s, runs[1].start_m), (16.0, 16.0));
        assert_eq!((runs[2].start_s, runs[2].start_m), (22.0, 19.0));
        // 16 s + 6 s + (4 m + 1 m)/(2 m/s)
        assert_eq!(c.duration_s(1.0), 24.5);
    }

    #[test]
    fn the_rules_at_one_speed_are_the_rule_at_the_shortest_feature() {
        let bump = |l: f64| Segment::Bump {
            height_m: 0.01,
            length_m: l,
        };
        for v in [0.3, 1.0, 2.7, 9.0] {
            let c = Course::at_speed(&[bump(0.2), flat(1.0), bump(0.013), bump(0.05)], v, 0);
            assert_eq!(
                c.sample_rate_rules(80.0),
                sample_rate_rules(80.0, v, Some(0.013))
            );
            let plain = Course::at_speed(&[flat(1.0)], v, 0);
            assert_eq!(
                plain.sample_rate_rules(80.0),
                sample_rate_rules(80.0, v, None)
            );
        }
    }
}
