//! The LQR design: the Newton-Kleinman Riccati solver against closed forms and against an
//! independent solver (the stable invariant subspace of the Hamiltonian, by faer's
//! eigendecomposition), its residual, and the closed loop it gives.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use quarter_sweep_model::laws::{Air, Linear, LqrDesign};
use quarter_sweep_model::linalg::{care, lyapunov, Care, Matrix, RiccatiError};
use quarter_sweep_model::{CarParams, Param};

/// The stabilising CARE solution from the Hamiltonian `[[A', -b b^T / r], [-Q', -A'^T]]`
/// (cross weight folded in): `X = U2 U1^-1` over the eigenvectors of its stable
/// eigenvalues (Laub 1979). No Lyapunov equation, no iteration.
fn hamiltonian_solution<const N: usize>(p: &Care<N>) -> Matrix<N> {
    let a = |i: usize, j: usize| p.a[i][j] - p.b[i] * p.n[j] / p.r;
    let q = |i: usize, j: usize| p.q[i][j] - p.n[i] * p.n[j] / p.r;
    let h = Mat::<f64>::from_fn(2 * N, 2 * N, |i, j| match (i < N, j < N) {
        (true, true) => a(i, j),
        (true, false) => -p.b[i] * p.b[j - N] / p.r,
        (false, true) => -q(i - N, j),
        (false, false) => -a(j - N, i - N),
    });
    // Balanced first (D H D^-1, Parlett and Reinsch 1969): the states' scales differ by
    // orders of magnitude, which costs the eigenvectors digits.
    let d = balance(&h);
    let hb = Mat::<f64>::from_fn(2 * N, 2 * N, |i, j| d[i] * h[(i, j)] / d[j]);
    let evd = hb.eigen().expect("Hamiltonian eigendecomposition");
    let stable: Vec<usize> = (0..2 * N).filter(|&i| evd.S()[i].re < 0.0).collect();
    assert_eq!(stable.len(), N, "a Hamiltonian has N stable eigenvalues");
    // An eigenvector of H is D^-1 times one of D H D^-1.
    let u = evd.U();
    let u1 = Mat::<c64>::from_fn(N, N, |i, j| u[(i, stable[j])] / d[i]);
    let u2 = Mat::<c64>::from_fn(N, N, |i, j| u[(N + i, stable[j])] / d[N + i]);
    // X U1 = U2, i.e. U1^T X^T = U2^T; X is real and symmetric.
    let xt = u1
        .transpose()
        .to_owned()
        .partial_piv_lu()
        .solve(u2.transpose().to_owned());
    std::array::from_fn(|i| std::array::from_fn(|j| xt[(j, i)].re))
}

/// Diagonal `d` with the rows and columns of `D H D^-1` of similar norms (powers of 2, so
/// the scaling is exact).
fn balance(h: &Mat<f64>) -> Vec<f64> {
    let n = h.nrows();
    let mut d = vec![1.0f64; n];
    loop {
        let mut done = true;
        for i in 0..n {
            let col: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| (d[j] * h[(j, i)] / d[i]).abs())
                .sum();
            let row: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| (d[i] * h[(i, j)] / d[j]).abs())
                .sum();
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let mut f = 1.0;
            let (mut c, mut r) = (col, row);
            while c < r / 2.0 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c > r * 2.0 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if (c + r) < 0.95 * (col + row) {
                d[i] /= f;
                done = false;
            }
        }
        if done {
            return d;
        }
    }
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// Designs that differ in every input: the seed car, the seed air spring's `k_air(0)`, a
/// heavy and a light car, a soft and a stiff tire, an input weight, no tire weight.
fn designs() -> Vec<(String, LqrDesign)> {
    let seed = CarParams::default();
    let mut out = vec![
        ("linear seed".to_string(), LqrDesign::of::<Linear>(&seed)),
        ("air seed".to_string(), LqrDesign::of::<Air>(&seed)),
    ];
    let variants = [
        (Param::SprungMass, 1800.0),
        (Param::SprungMass, 250.0),
        (Param::UnsprungMass, 120.0),
        (Param::TireStiffness, 350_000.0),
        (Param::LqrR, 1e-7),
        (Param::LqrQTire, 0.0),
        (Param::LqrQTravel, 1e7),
        (Param::LqrQAcc, 1e-3),
    ];
    for (p, v) in variants {
        out.push((
            format!("{} = {v}", p.key()),
            LqrDesign::of::<Linear>(&seed.with(p, v)),
        ));
    }
    out
}

#[test]
fn newton_kleinman_matches_the_hamiltonian_subspace_to_1e_9() {
    for (name, d) in designs() {
        let p = d.care();
        let nk = d.solve().unwrap_or_else(|e| panic!("{name}: {e}"));
        let x_ref = hamiltonian_solution(&p);
        let x_diff = max_rel_diff(nk.x.as_flattened(), x_ref.as_flattened());
        let k_ref = p.gain(&x_ref);
        let k_diff = max_rel_diff(&nk.k, &k_ref);
        assert!(
            x_diff < 1e-9 && k_diff < 1e-9,
            "{name}: X {x_diff:e}, K {k_diff:e}; residuals {:e} {:e}",
            p.residual(&nk.x),
            p.residual(&x_ref)
        );
        assert!(nk.iterations < 30, "{name}: {} iterations", nk.iterations);
    }
}

#[test]
fn the_riccati_residual_is_at_rounding_level() {
    for (name, d) in designs() {
        let s = d.solve().unwrap();
        let res = d.care().residual(&s.x);
        assert!(res < 1e-10, "{name}: residual {res:e}");
        // The residual measure can fail: a perturbed solution is caught.
        let mut x = s.x;
        x[0][0] *= 1.0 + 1e-6;
        assert!(d.care().residual(&x) > 1e-9, "{name}");
    }
}

/// The closed loop of the active law is stable, and X is positive definite.
#[test]
fn the_optimal_closed_loop_is_stable() {
    for (name, d) in designs() {
        let s = d.solve().unwrap();
        let (a, b) = (d.state_matrix(), d.input_vector());
        let closed = Mat::<f64>::from_fn(4, 4, |i, j| a[i][j] - b[i] * s.k[j]);
        let worst = closed
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(worst < 0.0, "{name}: eigenvalue with real part {worst}");
        let xm = Mat::<f64>::from_fn(4, 4, |i, j| s.x[i][j]);
        let min_eig = xm
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(min_eig > 0.0, "{name}: X has eigenvalue {min_eig}");
    }
}

/// One state: `2 a X - (X b + n)^2 / r + q = 0` is a quadratic with a closed-form root
/// (the larger one is the stabilising solution).
#[test]
fn a_scalar_riccati_equation_has_its_closed_form_root() {
    for (a, b, q, n, r) in [
        (1.0, 1.0, 1.0, 0.0, 1.0),
        (-2.0, 0.5, 3.0, 0.4, 0.7),
        (0.3, 2.0, 0.01, -0.05, 4.0),
    ] {
        let p = Care {
            a: [[a]],
            b: [b],
            q: [[q]],
            n: [n],
            r,
        };
        // b^2 X^2 + 2 (n b - a r) X + n^2 - q r = 0.
        let (qa, qb, qc) = (b * b, 2.0 * (n * b - a * r), n * n - q * r);
        let x = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        // Stabilising start: a - b k0 < 0.
        let k0 = (a + 1.0) / b;
        let s = care(&p, [k0]).unwrap();
        assert!(
            (s.x[0][0] - x).abs() < 1e-12 * x.abs(),
            "{:?}: {} vs {x}",
            (a, b, q, n, r),
            s.x[0][0]
        );
    }
}

#[test]
fn lyapunov_solves_its_equation() {
    let f = [[-1.0, 2.0, 0.0], [-3.0, -0.5, 1.0], [0.0, -1.0, -2.0]];
    let g = [[1.0, 0.2, 0.0], [0.2, 2.0, 0.1], [0.0, 0.1, 0.5]];
    let p = lyapunov(&f, &g);
    for i in 0..3 {
        for j in 0..3 {
            let fp: f64 = (0..3).map(|l| f[i][l] * p[l][j]).sum();
            let pf: f64 = (0..3).map(|l| p[i][l] * f[j][l]).sum();
            assert!((fp + pf + g[i][j]).abs() < 1e-14, "({i}, {j})");
        }
    }
}

#[test]
fn a_bad_start_or_weight_is_an_error_not_a_wrong_gain() {
    let d = LqrDesign::of::<Linear>(&CarParams::default());
    let mut p = d.care();
    p.r = 0.0;
    assert_eq!(
        care(&p, [0.0; 4]),
        Err(RiccatiError::InputWeight { r: 0.0 })
    );
    // No weight on the travel and none on the input: the body's drift is free, there is
    // no stabilising solution (the registry requires lqr_q_travel > 0).
    let mut p = d.care();
    p.q[0][0] = p.n[0] * p.n[0] / p.r;
    assert!(care(&p, [0.0, 1000.0, 0.0, -1000.0]).is_err());
}

/// The gain scales as expected: a heavier tire weight raises the wheel's feedback.
#[test]
fn weighting_the_tire_raises_the_wheel_gain() {
    let car = CarParams::default();
    let k = |q_tire: f64| {
        LqrDesign::of::<Linear>(&car.with(Param::LqrQTire, q_tire))
            .gain()
            .unwrap()
    };
    let (soft, firm) = (k(1e3), k(1e6));
    assert!(firm[3].abs() > soft[3].abs(), "{soft:?} vs {firm:?}");
}

/// The cost of the active law `u = -k x` under a white-noise road velocity of unit
/// intensity (it drives `x_u - z`): `tr(M P)` with `P` the closed loop's stationary
/// covariance and `M = Q - n k - k^T n^T + r k^T k`.
fn white_noise_cost(p: &Care<4>, k: [f64; 4]) -> f64 {
    let closed: Matrix<4> =
        std::array::from_fn(|i| std::array::from_fn(|j| p.a[i][j] - p.b[i] * k[j]));
    let mut g = [[0.0; 4]; 4];
    g[2][2] = 1.0;
    let cov = lyapunov(&closed, &g);
    let mut cost = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            let m = p.q[i][j] - p.n[i] * k[j] - k[i] * p.n[j] + p.r * k[i] * k[j];
            cost += m * cov[j][i];
        }
    }
    cost
}

/// The optimal cost under white noise of intensity W on x_u - z is `W X[2][2]` (the
/// Riccati solution's quadratic form on the noise, an identity independent of the solver),
/// and any other gain costs more.
#[test]
fn the_gain_is_optimal_under_a_white_noise_road_velocity() {
    for (name, d) in designs() {
        let p = d.care();
        let s = d.solve().unwrap();
        let best = white_noise_cost(&p, s.k);
        assert!(
            (best - s.x[2][2]).abs() < 1e-9 * best,
            "{name}: {best} vs X33 {}",
            s.x[2][2]
        );
        for j in 0..4 {
            for f in [0.98, 1.02] {
                let mut k = s.k;
                k[j] *= f;
                let other = white_noise_cost(&p, k);
                assert!(other > best, "{name}: K[{j}] x {f}: {other} vs {best}");
            }
        }
    }
}
