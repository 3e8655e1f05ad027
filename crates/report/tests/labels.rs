//! Axis and table labels: units from the column's suffix.

/// Axis labels take the unit from a column's suffix, except where the suffix is a name:
/// `polytropic_n` is the exponent n, not newtons (issue 17's "a `_n` suffix is not
/// newtons").
#[test]
fn labels_do_not_read_the_polytropic_exponent_as_newtons() {
    use quarter_sweep_report::label;
    assert_eq!(label("polytropic_n"), "polytropic_n");
    assert_eq!(label("rms_tire_force_n"), "rms_tire_force (N)");
    assert_eq!(label("rms_acc_m_s2"), "rms_acc (m/s^2)");
}

/// A long title (many filters) gets a smaller face until it fits the figure's width, and
/// is shortened only when it does not fit even at 11 px (issue 17: titles were cut off
/// at the heat map's left edge).
#[test]
fn titles_fit_the_width() {
    use quarter_sweep_report::fit_title;
    assert_eq!(
        fit_title("rms_acc (m/s^2)", 900),
        ("rms_acc (m/s^2)".into(), 20)
    );
    let long = "rms_acc (m/s^2) [model=air_skyhook, road=iso8608, road_class=C, speed_mps=20], mean of up to 8 runs per cell";
    let (shown, size) = fit_title(long, 770);
    assert_eq!(shown, long);
    assert!((11..20).contains(&size), "{size}");
    assert!(long.len() as f64 * 0.5 * f64::from(size) <= 740.0);
    let (shown, size) = fit_title(&long.repeat(3), 770);
    assert_eq!(size, 11);
    assert!(shown.ends_with("...") && shown.len() < long.len() * 3);
}
