//! ISO 8608 road: spectrum against the standard, variance against the closed form,
//! reproducibility; deterministic roads against their definitions.

use quarter_sweep_model::{Cutoff, Iso8608, Road, RoadClass};
use rustfft::{num_complex::Complex, FftPlanner};

/// One-sided Welch PSD (Hann window, 50 % overlap) of samples at spacing `dx`.
/// Returns (frequency, psd) with psd in units^2 per (1/dx).
fn welch(x: &[f64], dx: f64, seg: usize) -> Vec<(f64, f64)> {
    let mut planner = FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let window: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos())
        .collect();
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let mut acc = vec![0.0; seg / 2 + 1];
    let mut buf = vec![Complex::new(0.0, 0.0); seg];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let mean = x[start..start + seg].iter().sum::<f64>() / seg as f64;
        for i in 0..seg {
            buf[i] = Complex::new((x[start + i] - mean) * window[i], 0.0);
        }
        fft.process(&mut buf);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += buf[k].norm_sqr();
        }
        count += 1;
        start += seg / 2;
    }
    let fs = 1.0 / dx;
    acc.iter()
        .enumerate()
        .skip(1)
        .map(|(k, a)| {
            (
                k as f64 * fs / seg as f64,
                2.0 * a / (count as f64 * fs * w2),
            )
        })
        .collect()
}

fn profile(class: RoadClass, cutoff: Cutoff, seed: u64, h_s: f64, len: usize) -> Vec<f64> {
    let iso = Iso8608 {
        gd_n0_m3: class.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff,
        seed,
    };
    let mut z = vec![0.0; len];
    iso.fill(h_s, &mut z);
    z
}

#[test]
fn class_roughness_is_iso_geometric_mean() {
    // ISO 8608 Table: A 16, C 256, E 4096, H 262144 (x 1e-6 m^3).
    for (c, g) in [
        (RoadClass::A, 16.0),
        (RoadClass::C, 256.0),
        (RoadClass::E, 4096.0),
        (RoadClass::H, 262_144.0),
    ] {
        assert!((c.gd_n0_m3() / 1e-6 - g).abs() < 1e-9);
    }
}

#[test]
fn spatial_psd_matches_iso8608_for_classes_a_c_e() {
    // 20 m/s, samples every dt/2 = 0.5 ms: dx = 0.01 m. 2^16-sample segments (655 m).
    let h_s = 0.5e-3;
    let dx = 20.0 * h_s;
    let seg = 1 << 16;
    for (i, class) in [RoadClass::A, RoadClass::C, RoadClass::E]
        .into_iter()
        .enumerate()
    {
        let z = profile(class, Cutoff::default(), 11 + i as u64, h_s, seg * 96);
        let psd = welch(&z, dx, seg);
        let gd = class.gd_n0_m3();
        // Log-spaced bands from 0.05 to 2 cycle/m; compare the band mean to the band
        // mean of the ISO 8608 straight line G_d(n0) (n/n0)^-2.
        let bands = 16;
        for b in 0..bands {
            let lo = 0.05 * (2.0f64 / 0.05).powf(b as f64 / bands as f64);
            let hi = 0.05 * (2.0f64 / 0.05).powf((b + 1) as f64 / bands as f64);
            let inband: Vec<_> = psd.iter().filter(|(n, _)| *n >= lo && *n < hi).collect();
            assert!(inband.len() >= 8, "band {lo}-{hi} too narrow");
            let est: f64 = inband.iter().map(|(_, p)| p).sum::<f64>() / inband.len() as f64;
            let iso: f64 = inband
                .iter()
                .map(|(n, _)| gd * (n / 0.1f64).powi(-2))
                .sum::<f64>()
                / inband.len() as f64;
            let ratio = est / iso;
            assert!(
                (0.9..=1.1).contains(&ratio),
                "class {class:?}: band {lo:.3}-{hi:.3} cycle/m: Welch {est:e} vs ISO {iso:e} (ratio {ratio:.3})"
            );
        }
    }
}

#[test]
fn variance_matches_filtered_noise_closed_form() {
    // sigma^2 = pi G_d(n0) n0^2 / (2 n00) (ECOSYSTEM.md, ISO 8608 with a first-order
    // cut-off). Averaged over seeds so the estimate's own scatter is about 1 %.
    for cutoff in [Cutoff::default(), Cutoff::CyclesPerM(0.011)] {
        let iso = Iso8608 {
            gd_n0_m3: RoadClass::C.gd_n0_m3(),
            speed_mps: 20.0,
            cutoff,
            seed: 0,
        };
        let expected = iso.variance_m2();
        let mut total = 0.0;
        let seeds = 24;
        for seed in 0..seeds {
            // 2 ms spacing, 4e6 samples = 160 km at 20 m/s per seed.
            let z = profile(RoadClass::C, cutoff, 1000 + seed, 2e-3, 4_000_000);
            total += z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        }
        let var = total / seeds as f64;
        assert!(
            (var / expected - 1.0).abs() < 0.05,
            "{cutoff:?}: variance {var:e} vs closed form {expected:e}"
        );
    }
}

#[test]
fn same_seed_same_profile_other_seed_other_profile() {
    let road = |seed| {
        Road::Iso8608(Iso8608 {
            gd_n0_m3: RoadClass::C.gd_n0_m3(),
            speed_mps: 20.0,
            cutoff: Cutoff::default(),
            seed,
        })
        .profile(1e-3, 2000)
    };
    assert_eq!(road(7), road(7));
    assert_ne!(road(7).half_step_m(), road(8).half_step_m());
    assert_eq!(road(7).half_step_m().len(), 4001);
    assert_eq!(road(7).initial_height_m(), road(7).half_step_m()[0]);
}

#[test]
fn deterministic_roads_follow_their_definitions() {
    let step = Road::Step {
        amplitude_m: 0.05,
        t0_s: 0.5,
    }
    .profile(1e-3, 1000);
    assert_eq!(step.at_step(499), 0.0);
    assert_eq!(step.at_step(500), 0.05);
    assert_eq!(step.initial_height_m(), 0.0);
    let bump = Road::Bump {
        height_m: 0.05,
        length_m: 1.0,
        speed_mps: 10.0,
        t0_s: 0.1,
    }
    .profile(1e-3, 1000);
    // Peak at t0 + length / (2 v) = 0.15 s; zero outside [0.1, 0.2].
    assert!((bump.at_step(150) - 0.05).abs() < 1e-12);
    assert_eq!(bump.at_step(99), 0.0);
    assert_eq!(bump.at_step(201), 0.0);
    let sine = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(1e-3, 1000);
    // sin(2 pi 1.5 t) peaks at t = 1/6 s: half-step index 1000/3 is not on the grid, so
    // check a quarter period that is: f = 1.5 Hz, t = 0.5 s gives sin(1.5 pi) = -1.
    assert!((sine.at_step(500) + 0.02).abs() < 1e-12);
    assert!(
        (sine.half_step_m()[1] - 0.02 * (2.0 * std::f64::consts::PI * 1.5 * 0.5e-3).sin()).abs()
            < 1e-15
    );
}
