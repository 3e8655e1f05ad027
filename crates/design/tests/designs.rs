//! The samplers against independent references: scipy's unscrambled Sobol' and Halton
//! points, the (t, m, s)-net property of scrambled Sobol' points, one Latin hypercube
//! point per stratum, bounds and independence of the point from anything but its index.

use quarter_sweep_design::{halton, lhs, Bounds, Design, DesignKind, Scale, Sobol};

/// `scipy.stats.qmc.Sobol(d=64, scramble=False, bits=32).random(70000)[i] * 2**32`
/// (scipy 1.17.1, which ships the same Joe-Kuo numbers), for the points below.
const SCIPY_POINTS: [u64; 6] = [1, 2, 3, 100, 1023, 65535];
#[rustfmt::skip]
const SCIPY_SOBOL: [[u32; 64]; 6] = [
    // point 1
    [2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648, 2147483648],
    // point 2
    [3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472, 3221225472, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 1073741824, 1073741824, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472],
    // point 3
    [1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824, 1073741824, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 3221225472, 3221225472, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472, 1073741824, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824],
    // point 100
    [1778384896, 1107296256, 3321888768, 3120562176, 3791650816, 3187671040, 100663296, 2046820352, 2717908992, 2986344448, 1979711488, 2919235584, 2046820352, 3657433088, 1375731712, 2113929216, 2919235584, 3187671040, 3590324224, 1442840576, 3254779904, 1711276032, 33554432, 2113929216, 100663296, 33554432, 4060086272, 2852126720, 1040187392, 3120562176, 3053453312, 1778384896, 1107296256, 1107296256, 1577058304, 2852126720, 4194304000, 2046820352, 3858759680, 570425344, 3053453312, 2852126720, 1778384896, 2113929216, 1107296256, 2583691264, 1174405120, 3053453312, 3120562176, 2852126720, 3791650816, 3456106496, 301989888, 3590324224, 1644167168, 3321888768, 369098752, 1174405120, 1778384896, 704643072, 2113929216, 100663296, 1979711488, 2785017856],
    // point 1023
    [4194304, 3233808384, 2629828608, 624951296, 801112064, 1883242496, 599785472, 2654994432, 1480589312, 3653238784, 2915041280, 155189248, 557842432, 2856321024, 1556086784, 1992294400, 1346371584, 3762290688, 2512388096, 1371537408, 3720347648, 79691776, 3409969152, 843055104, 1027604480, 1614807040, 2185232384, 3267362816, 3611295744, 1866465280, 3988783104, 2638217216, 1941962752, 3753902080, 1430257664, 3711959040, 4047503360, 4240441344, 3871342592, 2998927360, 2713714688, 4181721088, 3988783104, 465567744, 2134900736, 1337982976, 4148166656, 3275751424, 3619684352, 3535798272, 1111490560, 742391808, 2831155200, 1749024768, 3896508416, 473956352, 3426746368, 3695181824, 3124756480, 1514143744, 440401920, 843055104, 3393191936, 171966464],
    // point 65535
    [65536, 4294901760, 2421489664, 3271884800, 1085997056, 2344288256, 2221342720, 3125346304, 3844407296, 703922176, 739180544, 308740096, 4013359104, 1409875968, 1977548800, 2058420224, 687538176, 800260096, 566296576, 1879244800, 2432892928, 1828782080, 188940288, 1195573248, 1257439232, 2909863936, 3216179200, 2895183872, 356974592, 4202496000, 3425107968, 2186215424, 3769565184, 911015936, 2985623552, 2220687360, 3874422784, 3571777536, 1937309696, 1870725120, 1781858304, 1650524160, 4257939456, 522780672, 1910571008, 2343895040, 3855941632, 1033961472, 1882128384, 1057685504, 4237623296, 3541237760, 948895744, 3662610432, 2269970432, 185008128, 3100573696, 3389980672, 3424190464, 1492189184, 1427832832, 166133760, 1693384704, 1272905728],
];

#[test]
fn unscrambled_sobol_matches_scipy_in_all_64_dimensions() {
    let s = Sobol::new(64, None);
    for (row, &i) in SCIPY_POINTS.iter().enumerate() {
        for dim in 0..64 {
            assert_eq!(
                s.integer(i, dim),
                SCIPY_SOBOL[row][dim],
                "point {i} dim {dim}"
            );
        }
    }
    // Point 0 is the origin; the unscrambled coordinates are exact dyadics.
    assert!((0..64).all(|d| s.unit(0, d) == 0.0));
    assert_eq!(s.unit(1, 5), 0.5);
}

/// Counts of the first `2^m` points in each elementary interval of `dims` with the
/// resolutions `k` (sum of `k` = `m - t`): a (t, m, s)-net holds exactly `2^t` in each.
fn elementary_counts(s: &Sobol, m: u32, dims: &[usize], k: &[u32]) -> Vec<u64> {
    let total: u32 = k.iter().sum();
    let mut counts = vec![0u64; 1 << total];
    for i in 0..1u64 << m {
        let mut cell = 0usize;
        for (&d, &kd) in dims.iter().zip(k) {
            let x = if kd == 0 {
                0
            } else {
                s.integer(i, d) >> (32 - kd)
            };
            cell = (cell << kd) | x as usize;
        }
        counts[cell] += 1;
    }
    counts
}

#[test]
fn scrambled_sobol_first_points_are_a_net() {
    // Dimension 0 alone is a (0, m, 1)-net, and every pair of the first dimensions with
    // the Joe-Kuo numbers is a (t, m, 2)-net for small t; check t = 0 for dims 0 and 1
    // (the van der Corput and the x+1 polynomial give a (0, m, 2)-net), and the
    // one-dimensional projections of all 64 dimensions (each a (0, m, 1)-net).
    for seed in [1u64, 7, 12345] {
        let s = Sobol::new(64, Some(seed));
        for m in [4u32, 8, 12] {
            for d in 0..64 {
                let c = elementary_counts(&s, m, &[d], &[m]);
                assert!(c.iter().all(|&n| n == 1), "seed {seed} m {m} dim {d}");
            }
            for k0 in 0..=m {
                let c = elementary_counts(&s, m, &[0, 1], &[k0, m - k0]);
                assert!(c.iter().all(|&n| n == 1), "seed {seed} m {m} k0 {k0}");
            }
        }
        // Three dimensions (0, 1, 2) form a (1, m, 3)-net: 2 points in every interval of
        // volume 2^(1-m).
        let m = 10;
        for k0 in 0..=m - 1 {
            for k1 in 0..=m - 1 - k0 {
                let k2 = m - 1 - k0 - k1;
                let c = elementary_counts(&s, m, &[0, 1, 2], &[k0, k1, k2]);
                assert!(c.iter().all(|&n| n == 2), "seed {seed} k {k0} {k1} {k2}");
            }
        }
    }
}

#[test]
fn scrambling_changes_the_points_and_the_seed_changes_the_scramble() {
    let (a, b) = (Sobol::new(4, Some(1)), Sobol::new(4, Some(2)));
    let plain = Sobol::new(4, None);
    let differ = |x: &Sobol, y: &Sobol| {
        (0..64)
            .filter(|&i| x.integer(i, 2) != y.integer(i, 2))
            .count()
    };
    assert!(differ(&a, &b) > 60);
    assert!(differ(&a, &plain) > 60);
    // Scrambled points sit inside (0, 1), never on an edge.
    assert!((0..4096).all(|i| (0..4).all(|d| {
        let u = a.unit(i, d);
        u > 0.0 && u < 1.0
    })));
}

#[test]
fn halton_matches_scipy_after_the_origin() {
    // scipy.stats.qmc.Halton(d=4, scramble=False).random(6)[1:] (scipy 1.17.1): the
    // design skips scipy's first point, the origin.
    let want = [
        [0.5, 0.3333333333333333, 0.2, 0.14285714285714285],
        [0.25, 0.6666666666666666, 0.4, 0.2857142857142857],
        [
            0.75,
            0.1111111111111111,
            0.6000000000000001,
            0.42857142857142855,
        ],
        [0.125, 0.4444444444444444, 0.8, 0.5714285714285714],
        [0.625, 0.7777777777777777, 0.04, 0.7142857142857142],
    ];
    for (i, row) in want.iter().enumerate() {
        for (d, &w) in row.iter().enumerate() {
            assert!((halton(i as u64, d) - w).abs() < 1e-15, "point {i} dim {d}");
        }
    }
}

#[test]
fn lhs_has_one_point_per_stratum_on_every_axis() {
    for (n, seed) in [
        (1u64, 3u64),
        (2, 3),
        (7, 1),
        (100, 9),
        (1000, 42),
        (4096, 5),
    ] {
        for dim in 0..6 {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let u = lhs(i, dim, n, seed);
                assert!((0.0..1.0).contains(&u), "n {n} i {i} u {u}");
                let stratum = (u * n as f64).floor() as usize;
                assert!(!seen[stratum], "n {n} dim {dim}: stratum {stratum} twice");
                seen[stratum] = true;
            }
        }
    }
    // Two axes are not the same permutation, and the seed matters.
    let order = |dim: usize, seed: u64| -> Vec<u64> {
        (0..50)
            .map(|i| (lhs(i, dim, 50, seed) * 50.0) as u64)
            .collect()
    };
    assert_ne!(order(0, 1), order(1, 1));
    assert_ne!(order(0, 1), order(0, 2));
}

#[test]
fn values_stay_in_bounds_on_both_scales() {
    let bounds = vec![
        Bounds {
            min: 0.4e6,
            max: 0.9e6,
            scale: Scale::Linear,
        },
        Bounds {
            min: 0.05,
            max: 0.15,
            scale: Scale::Log,
        },
        Bounds {
            min: 1e-3,
            max: 1e3,
            scale: Scale::Log,
        },
    ];
    for kind in [
        DesignKind::Sobol,
        DesignKind::Halton,
        DesignKind::Lhs,
        DesignKind::Saltelli,
    ] {
        let d = Design::new(kind, 512, 11, bounds.clone());
        for i in 0..d.points() {
            for (j, b) in bounds.iter().enumerate() {
                let v = d.value(i, j);
                assert!(
                    v >= b.min && v <= b.max,
                    "{kind:?} point {i} param {j}: {v}"
                );
            }
        }
    }
    // The log scale is uniform in the logarithm: the median of 1e-3..1e3 is near 1.
    let d = Design::new(DesignKind::Sobol, 1024, 3, bounds.clone());
    let below_one = (0..1024).filter(|&i| d.value(i, 2) < 1.0).count();
    assert_eq!(
        below_one, 512,
        "a Sobol net splits the log range exactly in half"
    );
}

#[test]
fn saltelli_rows_follow_salib_layout() {
    // Blocks of d + 2 rows: A, AB_1..AB_d (A with column j from B), B.
    let unit = Bounds {
        min: 0.0,
        max: 1.0,
        scale: Scale::Linear,
    };
    let d = 3;
    let design = Design::new(DesignKind::Saltelli, 16, 5, vec![unit; d]);
    assert_eq!(design.points(), 16 * 5);
    let base = Sobol::new(2 * d, Some(5));
    for b in 0..16u64 {
        let a: Vec<f64> = (0..d).map(|j| base.unit(b, j)).collect();
        let bb: Vec<f64> = (0..d).map(|j| base.unit(b, d + j)).collect();
        let row = |r: u64| -> Vec<f64> { (0..d).map(|j| design.unit(b * 5 + r, j)).collect() };
        assert_eq!(row(0), a);
        assert_eq!(row(4), bb);
        for k in 0..d {
            let mut want = a.clone();
            want[k] = bb[k];
            assert_eq!(row(k as u64 + 1), want, "block {b} AB_{k}");
        }
    }
}

#[test]
fn a_point_depends_on_its_index_alone() {
    let unit = Bounds {
        min: 0.0,
        max: 1.0,
        scale: Scale::Linear,
    };
    for kind in [
        DesignKind::Sobol,
        DesignKind::Halton,
        DesignKind::Lhs,
        DesignKind::Saltelli,
    ] {
        let d = Design::new(kind, 300, 8, vec![unit; 4]);
        let forward: Vec<f64> = (0..d.points()).map(|i| d.unit(i, 3)).collect();
        let backward: Vec<f64> = (0..d.points()).rev().map(|i| d.unit(i, 3)).collect();
        let again = Design::new(kind, 300, 8, vec![unit; 4]);
        assert!(forward.iter().rev().eq(backward.iter()));
        assert!((0..d.points()).all(|i| again.unit(i, 3) == forward[i as usize]));
    }
}
