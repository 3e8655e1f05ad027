//! ISO 2631-1 comfort: the Wk weighting against the standard's table, and the weighted RMS
//! of a simulated random-road run against a frequency-domain integral.

use quarter_sweep_analysis::{
    comfort_class, wk_magnitude, LinearQuarterCar, MetricAccumulator, MetricConfig, WkFilter,
};
use quarter_sweep_engine::simulate;
use quarter_sweep_model::{CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Road, RoadClass};

/// ISO 2631-1:1997 Table 3, principal weighting Wk, factors x 1000 at the one-third-octave
/// centre frequencies 0.5-31.5 Hz (as quoted in ../shared/ECOSYSTEM.md).
const TABLE_3_WK: [(f64, f64); 19] = [
    (0.5, 418.0),
    (0.63, 459.0),
    (0.8, 477.0),
    (1.0, 482.0),
    (1.25, 484.0),
    (1.6, 494.0),
    (2.0, 531.0),
    (2.5, 631.0),
    (3.15, 804.0),
    (4.0, 967.0),
    (5.0, 1039.0),
    (6.3, 1054.0),
    (8.0, 1036.0),
    (10.0, 988.0),
    (12.5, 902.0),
    (16.0, 768.0),
    (20.0, 636.0),
    (25.0, 513.0),
    (31.5, 405.0),
];

#[test]
fn digital_weighting_matches_iso_table_3_within_2_percent() {
    let filter = WkFilter::new(1e-3);
    let mut worst: f64 = 0.0;
    for (f, w1000) in TABLE_3_WK {
        let want = w1000 / 1000.0;
        let got = filter.magnitude(f);
        let rel = (got / want - 1.0).abs();
        assert!(rel < 0.02, "{f} Hz: |Wk| {got:.4} vs table {want:.3}");
        worst = worst.max(rel);
    }
    eprintln!(
        "worst relative deviation from Table 3: {:.2} %",
        100.0 * worst
    );
}

#[test]
fn analog_weighting_gives_the_check_values() {
    // ../shared/ECOSYSTEM.md: |Wk| = 0.482 at 1 Hz, 1.054 at 6.3 Hz, 0.132 at 80 Hz.
    for (f, want) in [(1.0, 0.482), (6.3, 1.054), (80.0, 0.132)] {
        let got = wk_magnitude(f);
        assert!((got / want - 1.0).abs() < 0.01, "{f} Hz: {got} vs {want}");
    }
    // The digital filter follows the analog one within 0.3 % to 31.5 Hz at dt = 1 ms.
    let filter = WkFilter::new(1e-3);
    for (f, _) in TABLE_3_WK {
        let rel = (filter.magnitude(f) / wk_magnitude(f) - 1.0).abs();
        assert!(rel < 0.003, "{f} Hz: digital vs analog {rel}");
    }
}

#[test]
fn coarse_steps_drop_only_the_sections_they_cannot_hold() {
    // At dt = 10 ms (100 Hz sampling) the 100 Hz low-pass cannot be represented; the rest
    // still follows the weighting at low frequency.
    let filter = WkFilter::new(0.01);
    for f in [0.5, 1.0, 2.0, 4.0] {
        let rel = (filter.magnitude(f) / wk_magnitude(f) - 1.0).abs();
        assert!(rel < 0.05, "{f} Hz: {rel}");
    }
    assert!(filter.magnitude(1.0).is_finite());
}

#[test]
fn comfort_labels_follow_annex_c() {
    assert_eq!(comfort_class(0.0), "not uncomfortable");
    assert_eq!(comfort_class(0.3), "not uncomfortable");
    assert_eq!(comfort_class(0.315), "a little uncomfortable");
    assert_eq!(comfort_class(0.7), "fairly uncomfortable");
    assert_eq!(comfort_class(1.2), "uncomfortable");
    assert_eq!(comfort_class(2.0), "very uncomfortable");
    assert_eq!(comfort_class(3.0), "extremely uncomfortable");
}

/// Weighted RMS of `linear_passive` on a class C road at 20 m/s: the simulation (digital
/// biquads on the kernel's a_s) against `sqrt(int |Wk|^2 |H_acc|^2 S_z df)` with the analog
/// Wk, faer's frequency response and the road's temporal PSD `G_d(f / v) / v`.
#[test]
fn weighted_rms_matches_the_frequency_domain_integral() {
    let car = CarParams::default();
    let base = Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed: 0,
    };
    let lin = LinearQuarterCar::linear(&car);
    // Trapezoid on a log grid, 1e-3 to 500 Hz (the sampling's Nyquist frequency).
    let n = 40_000;
    let (lo, hi) = (1e-3f64.ln(), 500f64.ln());
    let integrand = |f: f64| {
        let h = lin.frequency_response(f).a_s.norm();
        let s_z = base.spatial_psd_m3(f / base.speed_mps) / base.speed_mps;
        (wk_magnitude(f) * h).powi(2) * s_z
    };
    let mut var = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=n {
        let f = (lo + (hi - lo) * i as f64 / n as f64).exp();
        let g = integrand(f);
        if let Some((f0, g0)) = prev {
            var += 0.5 * (g + g0) * (f - f0);
        }
        prev = Some((f, g));
    }
    let want = var.sqrt();

    // 8 road realisations x 150 s, the weighted mean square averaged over them.
    let dt = 1e-3;
    let config = MetricConfig {
        dt_s: dt,
        warmup_steps: 10_000,
        step: None,
    };
    let mut sum_sq = 0.0;
    let replicates = 8;
    for seed in 0..replicates {
        let road = Road::Iso8608(Iso8608 {
            seed: 200 + seed,
            ..base
        })
        .profile(dt, 150_000);
        let out = simulate(
            ModelKind::LINEAR_PASSIVE,
            &[car],
            &road,
            ControlMode::PerStep,
            |_| MetricAccumulator::new(&config),
        );
        let (outcome, acc) = &out[0];
        assert!(outcome.status.is_ok());
        let m = acc.finish().unwrap();
        assert!(m.rms_acc_wk_m_s2 < m.rms_acc_m_s2, "Wk attenuates");
        assert!(m.vdv_m_s1_75 > 0.0);
        sum_sq += m.rms_acc_wk_m_s2.powi(2);
    }
    let got = (sum_sq / replicates as f64).sqrt();
    let rel = (got / want - 1.0).abs();
    eprintln!(
        "weighted RMS: simulated {got:.4} m/s^2, frequency domain {want:.4} m/s^2 ({:.1} %)",
        100.0 * rel
    );
    assert!(rel < 0.05, "simulated {got} vs frequency domain {want}");
}
