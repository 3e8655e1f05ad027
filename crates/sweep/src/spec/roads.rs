//! Road entries of a spec expanded into road realisations (each with its seed).

use super::raw::{RawBump, RawRoad, RawStep};
use super::validate::{Checker, Rule};
use super::RoadCase;
use crate::error::SpecError;
use quarter_sweep_model::{Cutoff, Iso8608, Road, RoadClass, RoadKind, SEED_CUTOFF_HZ};
use serde_saphyr::Spanned;

/// Seed of the white noise of replicate `replicate` of road entry `entry`: SplitMix64 of
/// the spec seed and the realisation's identity, never of a thread or batch. Classes and
/// speeds of one entry share the noise (common random numbers), so comparisons between
/// them are not blurred by different roads.
pub fn road_seed(spec_seed: u64, entry: usize, replicate: u32) -> u64 {
    let mut x = spec_seed
        ^ (entry as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ u64::from(replicate).wrapping_mul(0xD1B5_4A32_D192_ED03);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

pub(super) fn road_cases(
    c: &Checker,
    roads: &Spanned<Vec<RawRoad>>,
    seed: u64,
) -> Result<Vec<RoadCase>, SpecError> {
    if roads.value.is_empty() {
        return Err(c.invalid(
            &roads.referenced,
            "roads",
            "[]",
            "a non-empty list of step, bump, sine or iso8608 entries",
        ));
    }
    let mut out = Vec::new();
    for (entry, r) in roads.value.iter().enumerate() {
        let k = |key: &str, kind: &str| format!("roads[{entry}].{kind}.{key}");
        if let RawRoad::Step(RawStep {
            warmup_s: Some(w), ..
        })
        | RawRoad::Bump(RawBump {
            warmup_s: Some(w), ..
        }) = r
        {
            let kind = if matches!(r, RawRoad::Step(_)) {
                "step"
            } else {
                "bump"
            };
            return Err(c.invalid(
                &w.referenced,
                &k("warmup_s", kind),
                match &w.value {
                    crate::param::Values::Scalar(v) => v.to_string(),
                    other => format!("{other:?}"),
                },
                "no window key: step and bump runs are measured over [0, duration_s]; \
                 simulation.warmup_s applies to sine and iso8608 roads only",
            ));
        }
        match r {
            RawRoad::Step(s) => {
                let (amp, _) = c.param(
                    &s.amplitude_m,
                    &k("amplitude_m", "step"),
                    0.05,
                    Rule::NonZero,
                )?;
                let (t0, _) = c.param(&s.t0_s, &k("t0_s", "step"), 0.0, Rule::NonNegative)?;
                for &a in &amp {
                    for &t in &t0 {
                        out.push(RoadCase {
                            kind: RoadKind::Step,
                            road: Road::Step {
                                amplitude_m: a,
                                t0_s: t,
                            },
                            class: None,
                            speed_mps: None,
                            replicate: None,
                            params: vec![("amplitude_m", a), ("t0_s", t)],
                        });
                    }
                }
            }
            RawRoad::Bump(b) => {
                let (h, _) = c.param(&b.height_m, &k("height_m", "bump"), 0.05, Rule::NonZero)?;
                let (len, _) = c.param(&b.length_m, &k("length_m", "bump"), 1.0, Rule::Positive)?;
                let (v, _) =
                    c.param(&b.speed_mps, &k("speed_mps", "bump"), 10.0, Rule::Positive)?;
                let (t0, _) = c.param(&b.t0_s, &k("t0_s", "bump"), 0.0, Rule::NonNegative)?;
                for &hh in &h {
                    for &l in &len {
                        for &vv in &v {
                            for &t in &t0 {
                                out.push(RoadCase {
                                    kind: RoadKind::Bump,
                                    road: Road::Bump {
                                        height_m: hh,
                                        length_m: l,
                                        speed_mps: vv,
                                        t0_s: t,
                                    },
                                    class: None,
                                    speed_mps: Some(vv),
                                    replicate: None,
                                    params: vec![("height_m", hh), ("length_m", l), ("t0_s", t)],
                                });
                            }
                        }
                    }
                }
            }
            RawRoad::Sine(s) => {
                let (amp, _) = c.param(
                    &s.amplitude_m,
                    &k("amplitude_m", "sine"),
                    0.02,
                    Rule::NonZero,
                )?;
                let (f, _) = c.param(
                    &s.frequency_hz,
                    &k("frequency_hz", "sine"),
                    1.5,
                    Rule::Positive,
                )?;
                for &a in &amp {
                    for &ff in &f {
                        out.push(RoadCase {
                            kind: RoadKind::Sine,
                            road: Road::Sine {
                                amplitude_m: a,
                                frequency_hz: ff,
                            },
                            class: None,
                            speed_mps: None,
                            replicate: None,
                            params: vec![("amplitude_m", a), ("frequency_hz", ff)],
                        });
                    }
                }
            }
            RawRoad::Iso8608(iso) => {
                let roughness: Vec<(Option<RoadClass>, f64)> = match (&iso.class, &iso.gd_n0_m3) {
                    (Some(cl), Some(g)) => {
                        let _ = cl;
                        return Err(c.invalid(
                            &g.referenced,
                            &k("gd_n0_m3", "iso8608"),
                            "given with class",
                            "either class or gd_n0_m3, not both",
                        ));
                    }
                    (Some(cl), None) => {
                        if cl.value.0.is_empty() {
                            return Err(c.invalid(
                                &cl.referenced,
                                &k("class", "iso8608"),
                                "[]",
                                "a class letter A-H or a non-empty list of them",
                            ));
                        }
                        let mut v = Vec::new();
                        for s in &cl.value.0 {
                            let class = RoadClass::from_letter(s).ok_or_else(|| {
                                c.invalid(
                                    &cl.referenced,
                                    &k("class", "iso8608"),
                                    format!("{s:?}"),
                                    "ISO 8608 class letters A, B, C, D, E, F, G or H",
                                )
                            })?;
                            v.push((Some(class), class.gd_n0_m3()));
                        }
                        v
                    }
                    (None, Some(_)) => c
                        .param(
                            &iso.gd_n0_m3,
                            &k("gd_n0_m3", "iso8608"),
                            0.0,
                            Rule::Range(1e-9, 1.0),
                        )?
                        .0
                        .into_iter()
                        .map(|g| (None, g))
                        .collect(),
                    (None, None) => vec![(Some(RoadClass::C), RoadClass::C.gd_n0_m3())],
                };
                let (speeds, _) = c.param(
                    &iso.speed_mps,
                    &k("speed_mps", "iso8608"),
                    20.0,
                    Rule::Range(0.1, 200.0),
                )?;
                let replicates = match &iso.replicates {
                    None => 1,
                    Some(r) if r.value >= 1 => r.value,
                    Some(r) => {
                        return Err(c.invalid(
                            &r.referenced,
                            &k("replicates", "iso8608"),
                            r.value,
                            "an integer >= 1",
                        ))
                    }
                };
                let cutoffs: Vec<(Cutoff, &'static str, f64)> =
                    match (&iso.cutoff_hz, &iso.cutoff_cycles_per_m) {
                        (Some(_), Some(n)) => {
                            return Err(c.invalid(
                                &n.referenced,
                                &k("cutoff_cycles_per_m", "iso8608"),
                                "given with cutoff_hz",
                                "either cutoff_hz or cutoff_cycles_per_m, not both",
                            ))
                        }
                        (_, Some(_)) => c
                            .param(
                                &iso.cutoff_cycles_per_m,
                                &k("cutoff_cycles_per_m", "iso8608"),
                                0.011,
                                Rule::Range(1e-5, 1.0),
                            )?
                            .0
                            .into_iter()
                            .map(|n| (Cutoff::CyclesPerM(n), "cutoff_cycles_per_m", n))
                            .collect(),
                        _ => c
                            .param(
                                &iso.cutoff_hz,
                                &k("cutoff_hz", "iso8608"),
                                SEED_CUTOFF_HZ,
                                Rule::Range(1e-4, 10.0),
                            )?
                            .0
                            .into_iter()
                            .map(|f| (Cutoff::Hz(f), "cutoff_hz", f))
                            .collect(),
                    };
                for &(class, gd) in &roughness {
                    for &v in &speeds {
                        for &(cutoff, ckey, cval) in &cutoffs {
                            for rep in 0..replicates {
                                let road = Road::Iso8608(Iso8608 {
                                    gd_n0_m3: gd,
                                    speed_mps: v,
                                    cutoff,
                                    seed: road_seed(seed, entry, rep),
                                });
                                out.push(RoadCase {
                                    kind: RoadKind::Iso8608,
                                    road,
                                    class,
                                    speed_mps: Some(v),
                                    replicate: Some(rep),
                                    params: vec![("gd_n0_m3", gd), (ckey, cval)],
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}
