//! The "where" section's air-spring stiffness at rest: which side of a stiffness a region
//! along V0 or P0 is.

use quarter_sweep_report::{air_stiffness_side, Claims};

fn seed() -> Claims {
    Claims {
        claims: Vec::new(),
        seed_point: vec![("p0_pa".into(), 7e5), ("v0_m3".into(), 0.095)],
    }
}

#[test]
fn a_region_of_larger_volumes_is_a_softer_spring() {
    // Reductions along V0 at P0 = 0.7 MPa: negative below 0.14 m^3, positive from it.
    let line = [(0.065, -9.0), (0.095, -3.0), (0.14, 2.0), (0.2, 6.0)];
    let good = [0.14, 0.2];
    let text = air_stiffness_side(
        "air_passive",
        "v0_m3",
        &good,
        &line,
        &seed(),
        ("p0_pa", 7e5),
    )
    .expect("one side");
    // Polytropic bag at rest, k(0) = n P0 A^2 / V0 + (P0 - Pa) A' (DESIGN section 1),
    // with A = A_e(0) and A' = A_e'(0) of the seed's geometry: 15.41 kN/m at 0.14 m^3
    // (the value `sweep check` prints for v0_m3 = 0.14 at p0_pa = 7e5).
    assert_eq!(text, "i.e. k_air(0) <= 15.41 kN/m");
    // Higher pressures are stiffer: a region of low pressures is "<=", of high ">=".
    let p_line = [(4e5, 3.0), (5.5e5, 1.0), (7e5, -2.0)];
    let low = air_stiffness_side(
        "air_passive",
        "p0_pa",
        &[4e5, 5.5e5],
        &p_line,
        &seed(),
        ("v0_m3", 0.095),
    );
    assert!(low.as_deref().is_some_and(|t| t.contains("<=")), "{low:?}");
    let high = air_stiffness_side(
        "air_passive",
        "p0_pa",
        &[7e5],
        &p_line,
        &seed(),
        ("v0_m3", 0.095),
    );
    assert!(
        high.as_deref().is_some_and(|t| t.contains(">=")),
        "{high:?}"
    );
}

#[test]
fn no_stiffness_for_linear_springs_other_axes_or_split_regions() {
    let line = [(0.065, 1.0), (0.095, -3.0), (0.14, 2.0)];
    assert_eq!(
        air_stiffness_side(
            "linear_passive",
            "v0_m3",
            &[0.14],
            &line[1..],
            &seed(),
            ("p0_pa", 7e5)
        ),
        None
    );
    assert_eq!(
        air_stiffness_side(
            "air_skyhook",
            "zeta_sky",
            &[0.4],
            &[(0.2, -1.0), (0.4, 1.0)],
            &seed(),
            ("p0_pa", 7e5)
        ),
        None
    );
    // Good at both ends, bad in the middle: not one side of a stiffness.
    assert_eq!(
        air_stiffness_side(
            "air_passive",
            "v0_m3",
            &[0.065, 0.14],
            &line,
            &seed(),
            ("p0_pa", 7e5)
        ),
        None
    );
}
