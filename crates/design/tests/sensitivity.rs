//! The Sobol' index estimators against functions with analytic indices.

use quarter_sweep_design::{sobol_indices, Bounds, Design, DesignKind, Scale, SensitivityError};
use std::f64::consts::PI;

/// Ishigami, `sin x1 + a sin^2 x2 + b x3^4 sin x1` on `[-pi, pi]^3`.
fn ishigami(x: &[f64]) -> f64 {
    let (a, b) = (7.0, 0.1);
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

fn outputs(design: &Design, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let d = design.bounds().len();
    let mut x = vec![0.0; d];
    (0..design.points())
        .map(|i| {
            for (j, slot) in x.iter_mut().enumerate() {
                *slot = design.value(i, j);
            }
            f(&x)
        })
        .collect()
}

#[test]
fn ishigami_indices_converge_to_the_analytic_values() {
    // Analytic indices for a = 7, b = 0.1 (Ishigami and Homma 1990; Sobol' and Levitan
    // 1999; the values SALib's documentation quotes): S1 = 0.314, 0.442, 0;
    // ST = 0.558, 0.442, 0.244.
    let (s1, st) = ([0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]);
    let range = Bounds {
        min: -PI,
        max: PI,
        scale: Scale::Linear,
    };
    let design = Design::new(DesignKind::Saltelli, 1 << 14, 1, vec![range; 3]);
    let y = outputs(&design, ishigami);
    let got = sobol_indices(&y, 3, 200, 9).unwrap();
    for j in 0..3 {
        assert!((got.s1[j] - s1[j]).abs() < 0.02, "S1[{j}] = {}", got.s1[j]);
        assert!((got.st[j] - st[j]).abs() < 0.02, "ST[{j}] = {}", got.st[j]);
        // The intervals are honest: they hold the analytic value, and are narrow.
        assert!(
            got.s1_conf[j] > 0.0 && got.s1_conf[j] < 0.05,
            "{:?}",
            got.s1_conf
        );
        assert!(
            (got.s1[j] - s1[j]).abs() < 2.0 * got.s1_conf[j] + 0.005,
            "S1[{j}]"
        );
        assert!(
            (got.st[j] - st[j]).abs() < 2.0 * got.st_conf[j] + 0.005,
            "ST[{j}]"
        );
    }
    // A wrong estimator fails this: at N = 2^8 the error is larger, at 2^14 smaller.
    let small = Design::new(DesignKind::Saltelli, 1 << 8, 1, vec![range; 3]);
    let coarse = sobol_indices(&outputs(&small, ishigami), 3, 0, 0).unwrap();
    let err = |s: &[f64]| (0..3).map(|j| (s[j] - st[j]).abs()).fold(0.0, f64::max);
    assert!(err(&got.st) < err(&coarse.st) + 1e-3);
}

#[test]
fn a_linear_function_has_its_squared_weights_as_indices() {
    // y = sum c_j x_j with x_j uniform: S1_j = ST_j = c_j^2 / sum c^2 (no interactions).
    let c = [3.0, 2.0, 1.0, 0.0];
    let unit = Bounds {
        min: 0.0,
        max: 1.0,
        scale: Scale::Linear,
    };
    let design = Design::new(DesignKind::Saltelli, 4096, 3, vec![unit; 4]);
    let y = outputs(&design, |x| x.iter().zip(&c).map(|(x, c)| x * c).sum());
    let got = sobol_indices(&y, 4, 0, 0).unwrap();
    let total: f64 = c.iter().map(|c| c * c).sum();
    for j in 0..4 {
        let want = c[j] * c[j] / total;
        assert!(
            (got.s1[j] - want).abs() < 0.01,
            "S1[{j}] {} vs {want}",
            got.s1[j]
        );
        assert!(
            (got.st[j] - want).abs() < 0.01,
            "ST[{j}] {} vs {want}",
            got.st[j]
        );
    }
    assert!(got.s1_conf.is_empty());
    // An unused parameter's total index is exactly zero: its AB rows equal A.
    assert_eq!(got.st[3], 0.0);
}

#[test]
fn bad_layouts_and_failed_runs_are_errors() {
    assert!(matches!(
        sobol_indices(&[1.0; 11], 3, 0, 0),
        Err(SensitivityError::Layout {
            rows: 11,
            block: 5,
            ..
        })
    ));
    assert!(matches!(
        sobol_indices(&[], 3, 0, 0),
        Err(SensitivityError::Empty { .. })
    ));
    let mut y = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    y[3] = f64::NAN;
    assert_eq!(
        sobol_indices(&y, 2, 0, 0),
        Err(SensitivityError::NotFinite { count: 1, rows: 8 })
    );
    // A constant output has zero indices (as SALib returns), not NaN.
    let flat = sobol_indices(&[2.0; 8], 2, 10, 0).unwrap();
    assert_eq!(flat.s1, vec![0.0, 0.0]);
}
