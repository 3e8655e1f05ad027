//! The `air2` spring's dynamic stiffness `|K(f)|` and loss angle against frequency, one
//! line per orifice diameter (the linearisation about rest of
//! [`quarter_sweep_model::laws::Air2Linear`]: a Zener element, soft and lossless at low
//! frequency where the pressures equalise, the bag alone at high frequency).

use super::common::DrawResult;
use super::common::*;
use super::Figure;
use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use quarter_sweep_model::laws::Air2Spring;
use quarter_sweep_model::{CarParams, Param};

/// Frequencies drawn: 0.1 to 100 Hz, log-spaced.
const F_MIN_HZ: f64 = 0.1;
const F_MAX_HZ: f64 = 100.0;
const POINTS: usize = 241;

/// One curve: `(log10 f, |K| kN/m, loss angle deg)`.
pub(super) type Curve = (String, Vec<(f64, f64, f64)>);

/// `|K(f)|` (kN/m) and the loss angle `atan(Im K / Re K)` (degrees) of each car's `air2`
/// spring, labelled by its orifice diameter.
fn stiffness_curves(cars: &[CarParams]) -> Vec<Curve> {
    cars.iter()
        .map(|car| {
            let lin = Air2Spring::of(car).linearised();
            let pts = (0..POINTS)
                .map(|i| {
                    let lg = F_MIN_HZ.log10()
                        + (F_MAX_HZ / F_MIN_HZ).log10() * i as f64 / (POINTS - 1) as f64;
                    let w = 2.0 * std::f64::consts::PI * 10f64.powf(lg);
                    let (re, im) = lin.dynamic_stiffness_n_per_m(w);
                    (lg, re.hypot(im) / 1e3, im.atan2(re).to_degrees())
                })
                .collect();
            let d = car[Param::OrificeDiameter];
            let v0 = format!("V0 {} m^3", tick(&car[Param::V0]));
            let name = if d == 0.0 {
                format!("closed (bag alone), {v0}")
            } else {
                format!("orifice {} mm, {v0}", tick(&(d * 1e3)))
            };
            (name, pts)
        })
        .collect()
}

/// The figure of `cars` (see the module doc).
pub(super) fn build(cars: &[CarParams], title: &str) -> Result<Figure, ReportError> {
    if cars.is_empty() {
        return Err(ReportError::NoData {
            what: "air2 springs (the stiffness figure draws the air2 models' orifices)".into(),
        });
    }
    Ok(Figure::Stiffness {
        title: title.to_string(),
        curves: stiffness_curves(cars),
    })
}

/// Draws the two panels: `|K|` above, the loss angle below.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
) -> DrawResult<()> {
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 / 2);
    let hz = |v: &f64| tick(&10f64.powf(*v));
    let x_range = F_MIN_HZ.log10()..F_MAX_HZ.log10();
    for (area, caption, y_desc, pick) in [
        (&top, title, "|K| (kN/m)", 1usize),
        (&bottom, "loss angle", "loss angle (deg)", 2),
    ] {
        let value = |p: &(f64, f64, f64)| if pick == 1 { p.1 } else { p.2 };
        let (y0, y1) = bounds(curves.iter().flat_map(|c| c.1.iter().map(value)));
        let (w, _) = area.dim_in_pixel();
        let (caption, size) = fit_title(caption, w);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", size))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range.clone(), y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("frequency (Hz, log scale)")
            .y_desc(y_desc)
            .x_labels(7)
            .x_label_formatter(&hz)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let lines: Lines = curves
            .iter()
            .map(|(name, pts)| (name.clone(), pts.iter().map(|p| (p.0, value(p))).collect()))
            .collect();
        draw_lines(&mut chart, &lines, false, 2)?;
    }
    Ok(())
}
