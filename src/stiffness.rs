//! The cars of `sweep plot DIR stiffness`: one per orifice diameter of a sweep's `air2`
//! runs, rebuilt from the spec in the results' footer.

use anyhow::Context;
use quarter_sweep_report::Results;

/// One car per distinct orifice diameter among the `air2` runs of the sweep in `dir`
/// (the first run with it that passes the `--filter PARAM=VALUE`s), from the spec in the
/// results' footer: the air-spring values a results table holds only where they are swept.
pub(crate) fn air2_cars(
    results: &Results,
    dir: &std::path::Path,
    filters: &[String],
) -> anyhow::Result<Vec<quarter_sweep_model::CarParams>> {
    use quarter_sweep_model::{Param, SpringKind};
    let wanted = filters
        .iter()
        .map(|f| {
            let (k, v) = f
                .split_once('=')
                .with_context(|| format!("--filter {f}: expected PARAMETER=VALUE"))?;
            let p = Param::from_key(k).with_context(|| {
                format!("--filter {f}: `sweep plot stiffness` filters on parameters (v0_m3, p0_pa, ...), not on {k}")
            })?;
            let v: f64 = v
                .parse()
                .with_context(|| format!("--filter {f}: {v} is not a number"))?;
            Ok((p, v))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let text = results
        .spec
        .as_deref()
        .with_context(|| format!("{}: the results' footer holds no spec", dir.display()))?;
    let spec = quarter_sweep::Spec::parse("the results' spec", text.as_bytes())?;
    let plan = quarter_sweep::Plan::new(spec);
    let mut cars: Vec<quarter_sweep_model::CarParams> = Vec::new();
    for group in plan
        .groups
        .iter()
        .filter(|g| g.model.spring == SpringKind::Air2)
    {
        for i in 0..group.runs {
            let car = plan.car(group, i);
            if wanted.iter().any(|&(p, v)| car[p] != v) {
                continue;
            }
            if !cars
                .iter()
                .any(|c| c[Param::OrificeDiameter] == car[Param::OrificeDiameter])
            {
                cars.push(car);
            }
        }
    }
    if cars.is_empty() {
        anyhow::bail!(
            "{}: no air2 runs in this sweep{}: `sweep plot stiffness` draws the air2 spring",
            dir.display(),
            if filters.is_empty() {
                String::new()
            } else {
                format!(" with {}", filters.join(", "))
            }
        );
    }
    cars.sort_by(|a, b| a[Param::OrificeDiameter].total_cmp(&b[Param::OrificeDiameter]));
    Ok(cars)
}
