//! Time histories drawn at two points per pixel column keep every extreme.

use quarter_sweep_report::decimate_min_max;

#[test]
fn min_max_decimation_keeps_every_columns_extremes_in_order() {
    // 20,000 points of a fast sine with one spike: 200 columns give at most 400 points.
    let pts: Vec<(f64, f64)> = (0..20_000)
        .map(|i| {
            let t = i as f64 * 1e-3;
            let spike = if i == 12_345 { 10.0 } else { 0.0 };
            (t, (t * 2.0 * std::f64::consts::PI * 37.0).sin() + spike)
        })
        .collect();
    let out = decimate_min_max(&pts, 0.0, 20.0, 200);
    assert!(out.len() <= 400 && out.len() >= 200, "{}", out.len());
    // The spike and the global minimum survive.
    let max = out.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let min = out.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let true_min = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert_eq!(max, pts[12_345].1);
    assert_eq!(min, true_min);
    // Each column's min and max are its own, in time order, and every point is one of
    // the input points.
    assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
    for p in &out {
        assert!(pts.contains(p));
    }
    for c in 0..200 {
        let (a, b) = (c as f64 * 0.1, (c + 1) as f64 * 0.1);
        let col: Vec<&(f64, f64)> = pts.iter().filter(|p| p.0 >= a && p.0 < b).collect();
        let kept: Vec<&(f64, f64)> = out.iter().filter(|p| p.0 >= a && p.0 < b).collect();
        let hi = col.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let lo = col.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert!(
            kept.iter().any(|p| p.1 == hi) && kept.iter().any(|p| p.1 == lo),
            "column {c}"
        );
    }
    // A window keeps only its points; a short line is kept whole.
    let window = decimate_min_max(&pts, 5.0, 6.0, 1000);
    assert!(window.iter().all(|p| (5.0..=6.0).contains(&p.0)));
    assert_eq!(window.len(), 1001);
    assert_eq!(
        decimate_min_max(&pts[..10], 0.0, 20.0, 200),
        pts[..10].to_vec()
    );
}
