//! ISO 2631-1 comfort: the Wk frequency weighting, the vibration dose value and the
//! comfort reaction labels.
//!
//! Wk (ISO 2631-1 Annex A, vertical whole-body vibration) is the product of four analog
//! sections, `s = 2 pi i f`, `w_j = 2 pi f_j`:
//!
//! - high-pass `s^2 / (s^2 + w1 s / Q1 + w1^2)`, f1 = 0.4 Hz, Q1 = 1/sqrt(2);
//! - low-pass `w2^2 / (s^2 + w2 s / Q1 + w2^2)`, f2 = 100 Hz;
//! - acceleration-velocity transition `(s + w3) (w4^2 / w3) / (s^2 + w4 s / Q4 + w4^2)`,
//!   f3 = f4 = 12.5 Hz, Q4 = 0.63;
//! - upward step `(s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)`, f5 = 2.37 Hz,
//!   Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91: gain `(f5/f6)^2 = 0.5` below the step and 1
//!   above it, which gives the standard's Table 3 (0.482 at 1 Hz, 1.054 at 6.3 Hz).
//!
//! The metric accumulators run it as four biquads (bilinear transform, prewarped at each
//! section's natural frequency) on the sprung-mass acceleration at every step point from
//! t = 0, and average the weighted signal `a_w` over the metric window:
//! `rms_acc_wk_m_s2 = sqrt(mean(a_w^2))` and `vdv_m_s1_75 = (sum(a_w^4) dt)^(1/4)`. A
//! section whose natural frequency is at or above 0.45 of the sampling rate cannot be
//! represented and is replaced by its DC gain; at the default dt = 1 ms all four are
//! kept and the digital weighting is within 0.3 % of the analog one up to 31.5 Hz.
//!
//! ```
//! use quarter_sweep_analysis::{comfort_class, wk_magnitude, WkFilter};
//!
//! // ISO 2631-1 Table 3: Wk = 0.482 at 1 Hz.
//! assert!((wk_magnitude(1.0) - 0.482).abs() < 0.002);
//! let filter = WkFilter::new(1e-3);
//! assert!((filter.magnitude(1.0) / wk_magnitude(1.0) - 1.0).abs() < 1e-3);
//! assert_eq!(comfort_class(0.2), "not uncomfortable");
//! ```

use std::f64::consts::{PI, SQRT_2};

/// One analog second-order section `(n2 s^2 + n1 s + n0) / (d2 s^2 + d1 s + d0)` and its
/// natural frequency (where the bilinear transform is prewarped).
#[derive(Clone, Copy, Debug)]
struct Analog {
    num: [f64; 3],
    den: [f64; 3],
    f_hz: f64,
}

impl Analog {
    fn response(&self, f_hz: f64) -> (f64, f64) {
        // Evaluate at s = i w: (c2 (i w)^2 + c1 i w + c0) = (c0 - c2 w^2) + i c1 w.
        let w = 2.0 * PI * f_hz;
        let eval = |c: &[f64; 3]| (c[0] - c[2] * w * w, c[1] * w);
        div(eval(&self.num), eval(&self.den))
    }
}

fn div((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    let m = c * c + d * d;
    ((a * c + b * d) / m, (b * c - a * d) / m)
}

fn mul((a, b): (f64, f64), (c, d): (f64, f64)) -> (f64, f64) {
    (a * c - b * d, a * d + b * c)
}

fn sections() -> [Analog; 4] {
    let w = |f: f64| 2.0 * PI * f;
    let q1 = 1.0 / SQRT_2;
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q4, q5, q6) = (0.63, 0.91, 0.91);
    [
        Analog {
            num: [0.0, 0.0, 1.0],
            den: [w1 * w1, w1 / q1, 1.0],
            f_hz: 0.4,
        },
        Analog {
            num: [w2 * w2, 0.0, 0.0],
            den: [w2 * w2, w2 / q1, 1.0],
            f_hz: 100.0,
        },
        Analog {
            num: [w4 * w4, w4 * w4 / w3, 0.0],
            den: [w4 * w4, w4 / q4, 1.0],
            f_hz: 12.5,
        },
        Analog {
            num: [w5 * w5, w5 / q5, 1.0],
            den: [w6 * w6, w6 / q6, 1.0],
            f_hz: 3.35,
        },
    ]
}

/// |Wk(f)| of the analog weighting (ISO 2631-1 Annex A).
pub fn wk_magnitude(f_hz: f64) -> f64 {
    let (re, im) = sections()
        .iter()
        .fold((1.0, 0.0), |acc, s| mul(acc, s.response(f_hz)));
    re.hypot(im)
}

/// A digital biquad `y = b0 x + b1 x[-1] + b2 x[-2] - a1 y[-1] - a2 y[-2]`, run in
/// transposed direct form II with fused multiply-adds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Biquad {
    /// Feed-forward coefficients.
    pub b: [f64; 3],
    /// Feedback coefficients `a1`, `a2` (`a0 = 1`).
    pub a: [f64; 2],
}

impl Biquad {
    const IDENTITY: Self = Self {
        b: [1.0, 0.0, 0.0],
        a: [0.0, 0.0],
    };

    fn bilinear(s: &Analog, dt_s: f64) -> Self {
        let fs = 1.0 / dt_s;
        if s.f_hz >= 0.45 * fs {
            // Above what the sampling rate can hold: its DC gain. At dt <= 0.1 s (the spec's
            // limit) only the low-pass (dt >= 4.5 ms) and the transition (dt >= 36 ms) can
            // be dropped; both have DC gain 1.
            let dc = s.num[0] / s.den[0];
            return Self {
                b: [dc, 0.0, 0.0],
                a: [0.0, 0.0],
            };
        }
        let w = 2.0 * PI * s.f_hz;
        let k = w / (w * dt_s / 2.0).tan();
        let (n, d) = (s.num, s.den);
        let k2 = k * k;
        let norm = d[2] * k2 + d[1] * k + d[0];
        Self {
            b: [
                (n[2] * k2 + n[1] * k + n[0]) / norm,
                2.0 * (n[0] - n[2] * k2) / norm,
                (n[2] * k2 - n[1] * k + n[0]) / norm,
            ],
            a: [
                2.0 * (d[0] - d[2] * k2) / norm,
                (d[2] * k2 - d[1] * k + d[0]) / norm,
            ],
        }
    }

    /// `H(e^{i w dt})`.
    fn response(&self, f_hz: f64, dt_s: f64) -> (f64, f64) {
        let th = 2.0 * PI * f_hz * dt_s;
        // z^-1 = e^{-i th}
        let (c1, s1) = (th.cos(), -th.sin());
        let (c2, s2) = ((2.0 * th).cos(), -(2.0 * th).sin());
        let num = (
            self.b[0] + self.b[1] * c1 + self.b[2] * c2,
            self.b[1] * s1 + self.b[2] * s2,
        );
        let den = (
            1.0 + self.a[0] * c1 + self.a[1] * c2,
            self.a[0] * s1 + self.a[1] * s2,
        );
        div(num, den)
    }

    /// One step on state `(s1, s2)`; returns `y`. The lane-wise version in the metric
    /// accumulators performs exactly these operations.
    #[inline(always)]
    pub fn step(&self, x: f64, state: &mut [f64; 2]) -> f64 {
        let y = self.b[0].mul_add(x, state[0]);
        state[0] = self.b[1].mul_add(x, (-self.a[0]).mul_add(y, state[1]));
        state[1] = self.b[2].mul_add(x, -self.a[1] * y);
        y
    }
}

/// The Wk weighting as four digital biquads for a sampling interval `dt_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WkFilter {
    /// High-pass, low-pass, transition and upward-step sections, in that order.
    pub sections: [Biquad; 4],
    dt_s: f64,
}

impl WkFilter {
    /// The filter for steps of `dt_s` seconds.
    pub fn new(dt_s: f64) -> Self {
        let analog = sections();
        Self {
            sections: std::array::from_fn(|i| Biquad::bilinear(&analog[i], dt_s)),
            dt_s,
        }
    }

    /// A filter that passes its input unchanged (for tests of the accumulators).
    pub fn identity(dt_s: f64) -> Self {
        Self {
            sections: [Biquad::IDENTITY; 4],
            dt_s,
        }
    }

    /// |H(f)| of the digital filter.
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        let (re, im) = self
            .sections
            .iter()
            .fold((1.0, 0.0), |acc, s| mul(acc, s.response(f_hz, self.dt_s)));
        re.hypot(im)
    }

    /// One step of the cascade on `state` (two values per section); returns `a_w`.
    #[inline(always)]
    pub fn step(&self, x: f64, state: &mut [[f64; 2]; 4]) -> f64 {
        let mut y = x;
        for (s, st) in self.sections.iter().zip(state.iter_mut()) {
            y = s.step(y, st);
        }
        y
    }
}

/// ISO 2631-1 Annex C reactions to the weighted RMS acceleration `a_w`, m/s^2. The
/// standard's bands overlap (e.g. 0.5-1 and 0.8-1.6 m/s^2); each label here covers up to
/// the upper end of its band: < 0.315 not uncomfortable, < 0.63 a little uncomfortable,
/// < 1.0 fairly uncomfortable, < 1.6 uncomfortable, < 2.5 very uncomfortable, else
/// extremely uncomfortable.
pub fn comfort_class(a_w_m_s2: f64) -> &'static str {
    const BANDS: [(f64, &str); 5] = [
        (0.315, "not uncomfortable"),
        (0.63, "a little uncomfortable"),
        (1.0, "fairly uncomfortable"),
        (1.6, "uncomfortable"),
        (2.5, "very uncomfortable"),
    ];
    BANDS
        .iter()
        .find(|(upper, _)| a_w_m_s2 < *upper)
        .map_or("extremely uncomfortable", |(_, label)| label)
}

/// All labels of [`comfort_class`], mildest first.
pub const COMFORT_CLASSES: [&str; 6] = [
    "not uncomfortable",
    "a little uncomfortable",
    "fairly uncomfortable",
    "uncomfortable",
    "very uncomfortable",
    "extremely uncomfortable",
];
