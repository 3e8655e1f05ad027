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
