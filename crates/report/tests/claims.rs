//! The claims file's schema, and each verdict kind on a tiny results table with known
//! values.

use quarter_sweep_report::{evaluate, Claims, Column, Table};
use std::collections::BTreeMap;
use std::path::Path;

type Row = (
    &'static str,
    &'static str,
    &'static str,
    Option<f64>,
    Option<f64>,
);

/// Two models on a step and a sine road, with two ok runs (replicates 0 and 1) of
/// linear_passive and a flagged (0) and an ok (1) run of air_passive on the step.
fn table() -> Table {
    let rows: [Row; 6] = [
        // model, road, status, rms_acc_m_s2, delay_time_s
        ("linear_passive", "step", "ok", Some(1.0), Some(0.2)),
        ("linear_passive", "step", "ok", Some(3.0), Some(0.2)),
        ("air_passive", "step", "stroke_exceeded", None, None),
        ("air_passive", "step", "ok", Some(1.5), Some(0.3)),
        ("linear_passive", "sine", "ok", Some(4.0), None),
        ("air_passive", "sine", "ok", Some(5.0), None),
    ];
    let s = |f: fn(&Row) -> &'static str| {
        Column::Str(rows.iter().map(|r| Some(f(r).to_string())).collect())
    };
    let mut columns = BTreeMap::new();
    columns.insert("model".to_string(), s(|r| r.0));
    columns.insert("road".to_string(), s(|r| r.1));
    columns.insert("status".to_string(), s(|r| r.2));
    columns.insert("road_class".to_string(), Column::Str(vec![None; 6]));
    // Pairs for the reductions: a run against the baseline's run of the same replicate.
    let replicate = [Some(0.0), Some(1.0), Some(0.0), Some(1.0), None, None];
    columns.insert("replicate".to_string(), Column::Num(replicate.to_vec()));
    columns.insert(
        "rms_acc_m_s2".to_string(),
        Column::Num(rows.iter().map(|r| r.3).collect()),
    );
    columns.insert(
        "delay_time_s".to_string(),
        Column::Num(rows.iter().map(|r| r.4).collect()),
    );
    Table {
        names: [
            "model",
            "road",
            "road_class",
            "replicate",
            "status",
            "rms_acc_m_s2",
            "delay_time_s",
        ]
        .map(String::from)
        .to_vec(),
        columns,
        rows: 6,
    }
}

fn parse(text: &str) -> Result<Claims, String> {
    Claims::parse(Path::new("claims.yaml"), text).map_err(|e| e.to_string())
}

const HEAD: &str = "claims:\n  - claim: c\n    quote: q\n    section: \"7\"\n";

#[test]
fn every_verdict_kind_on_known_values() {
    let claims = parse(
        "claims:
  - {claim: delay lp, quote: q, section: '7', kind: value, metric: delay_time_s, road: step,
     model: linear_passive, seed_value: 20.5, seed_unit: s, to_seed_unit: 100, tolerance_pct: 5}
  - {claim: delay ap, quote: q, section: '7', kind: value, metric: delay_time_s, road: step,
     model: air_passive, seed_value: 20.0, seed_unit: s, tolerance_pct: 5,
     reading: {factor: 0.01, assumes: 10 ms units}, reason: units}
  - {claim: red ok, quote: q, section: '8', kind: reduction, metric: rms_acc_m_s2, road: step,
     model: air_passive, baseline: linear_passive, seed_value: 49.0, tolerance_points: 2}
  - {claim: red off, quote: q, section: '8', kind: reduction, metric: rms_acc_m_s2, road: sine,
     model: air_passive, baseline: linear_passive, seed_value: 10.0, tolerance_points: 2}
  - {claim: lower step, quote: q, section: '7', kind: lower, metric: rms_acc_m_s2, road: step,
     pairs: [[air_passive, linear_passive]]}
  - {claim: lower all, quote: q, section: '7', kind: lower, metric: rms_acc_m_s2,
     road: [step, sine], pairs: [[air_passive, linear_passive]], reason: not on the sine}
  - {claim: best step, quote: q, section: '7', kind: best, metric: rms_acc_m_s2, road: step,
     models: [air_passive]}
  - {claim: best sine, quote: q, section: '7', kind: best, metric: rms_acc_m_s2, road: sine,
     models: [air_passive]}
  - {claim: nothing, quote: q, section: '7', kind: value, metric: rms_acc_m_s2, road: bump,
     model: air_passive, seed_value: 1, seed_unit: m/s^2, tolerance_pct: 5}
",
    )
    .unwrap();
    let v = evaluate(&claims, &table()).unwrap();
    let verdicts: Vec<&str> = v.iter().map(|v| v.verdict).collect();
    assert_eq!(
        verdicts,
        [
            "reproduced",    // 0.2 s x 100 = 20 vs 20.5: -2.4 %
            "differs",       // 0.3 s (the flagged run left out) vs 20 s
            "reproduced",    // replicate 1: 3.0 against 1.5, 50 % vs 49 %
            "differs",       // 4.0 vs 5.0: -25 % vs 10 %
            "holds",         // 1.5 < 2.0
            "does not hold", // sine: 5.0 >= 4.0
            "holds",
            "does not hold",
            "no data", // no bump runs
        ]
    );
    assert_eq!(v[0].ours, "20.00 s");
    // The spread across the runs averaged: linear_passive's two equal delays; rms_acc
    // 1.0 and 3.0 against air_passive's single ok run (sd sqrt(2) = 1.4); a reduction of
    // one pair has none.
    assert_eq!(v[0].spread, "0 s");
    assert_eq!(v[4].spread, "- vs 1.4");
    assert_eq!(v[2].spread, "");
    // The other reading: 20 x 0.01 = 0.2 s, ours 0.3 s is +50 % from it; the reason leads.
    assert!(
        v[1].reason.starts_with(
            "units; x100: with 10 ms units the seed's value is 0.2000 and ours is +50.0 %"
        ),
        "{}",
        v[1].reason
    );
    assert_eq!(v[2].ours, "50.0 %");
    assert!(v[3].reason.contains("-35.0 points"), "{}", v[3].reason);
    assert!(
        v[5].reason.contains("not on the sine")
            && v[5]
                .reason
                .contains("sine: air_passive 5.000 >= linear_passive 4.000"),
        "{}",
        v[5].reason
    );
    assert_eq!(v[7].reason, "linear_passive is lowest");
    assert!(v[6].reason.is_empty());
}

#[test]
fn the_schema_refuses_unknown_missing_and_misplaced_keys() {
    let cases = [
        ("    kind: value\n", "metric"),
        (
            "    kind: vaule\n    metric: m\n    road: step\n",
            "kind \"vaule\"",
        ),
        (
            "    kind: lower\n    metric: m\n    road: step\n",
            "needs `pairs`",
        ),
        (
            "    kind: best\n    metric: m\n    road: step\n    models: [a]\n    seed_value: 3\n",
            "`seed_value` is not a key of a best claim",
        ),
        (
            "    kind: best\n    metric: m\n    road: step\n    modles: [a]\n",
            "modles",
        ),
        (
            "    kind: reduction\n    metric: m\n    road: step\n    model: a\n    baseline: b\n    seed_value: 1\n    tolerance_points: -1\n",
            "finite number >= 0",
        ),
    ];
    for (rest, want) in cases {
        let text = format!("{HEAD}{rest}");
        let err = parse(&text).expect_err(want);
        assert!(
            err.contains("claims.yaml:") && err.contains(want),
            "{want:?} not in {err}"
        );
    }
    // The line and column of an unknown key.
    let err = parse(&format!(
        "{HEAD}    kind: best\n    metric: m\n    road: step\n    modles: [a]\n"
    ))
    .unwrap_err();
    assert!(err.contains("claims.yaml: 8:"), "{err}");
    // The committed file parses.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/paper/claims.yaml");
    let claims = Claims::load(&file).unwrap();
    assert!(claims.claims.len() >= 30);
}

#[test]
fn each_verdict_counts_the_runs_it_read() {
    // linear_passive's two ok step runs, air_passive's ok and flagged ones: 3/4 on the
    // step for a reduction of air_passive against linear_passive; 2/2 for a value of
    // linear_passive; nothing on the bump.
    let claims = parse(
        "claims:
  - {claim: r, quote: q, section: '8', kind: reduction, metric: rms_acc_m_s2, road: step,
     model: air_passive, baseline: linear_passive, seed_value: 49.0, tolerance_points: 2}
  - {claim: v, quote: q, section: '7', kind: value, metric: delay_time_s, road: step,
     model: linear_passive, seed_value: 0.2, seed_unit: s, tolerance_pct: 5}
  - {claim: b, quote: q, section: '7', kind: best, metric: rms_acc_m_s2, road: bump,
     models: [air_passive]}
",
    )
    .unwrap();
    let v = evaluate(&claims, &table()).unwrap();
    let runs: Vec<&str> = v.iter().map(|v| v.runs.as_str()).collect();
    assert_eq!(runs, ["3/4", "2/2", "0/0"]);
}
