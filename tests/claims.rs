//! The committed seed reproduction, docs/paper/report.md, is what
//! `sweep run sweeps/paper.yaml && sweep report DIR --claims docs/paper/claims.yaml`
//! writes now: every table line (the claims table included) is regenerated and compared.

use crate::util::{report_of, run_ok, sweep, Scratch};
use std::path::{Path, PathBuf};

fn table_lines(text: &str) -> Vec<&str> {
    text.lines().filter(|l| l.starts_with('|')).collect()
}

/// What `sweep run sweeps/NAME.yaml` and `sweep report --claims docs/paper/claims.yaml`
/// write now, beside the committed docs/NAME/report.md.
struct ClaimsReport {
    /// Holds the output directory for the test's life.
    _scratch: Scratch,
    /// The results directory.
    out: PathBuf,
    /// The report written now.
    got: String,
    /// The committed report.
    committed: String,
}

fn claims_report(name: &str) -> ClaimsReport {
    let scratch = Scratch::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = scratch.path().join(name);
    run_ok(&root.join(format!("sweeps/{name}.yaml")), &out, &[]);
    let o = sweep([
        "report".as_ref(),
        out.as_os_str(),
        "--claims".as_ref(),
        root.join("docs/paper/claims.yaml").as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = std::fs::read_to_string(report_of(&out).join("report.md")).unwrap();
    let committed = std::fs::read_to_string(root.join(format!("docs/{name}/report.md"))).unwrap();
    ClaimsReport {
        _scratch: scratch,
        out,
        got,
        committed,
    }
}

#[test]
fn the_committed_paper_report_is_what_the_claims_report_writes() {
    let ClaimsReport { got, committed, .. } = claims_report("paper");
    assert!(got.contains("## Claims"), "no claims section");
    let (got, want) = (table_lines(&got), table_lines(&committed));
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(
            g, w,
            "table line {i} differs: regenerate docs/paper (README, Plots)"
        );
    }
    assert_eq!(got.len(), want.len(), "table lines");
    // Every claim of the file has its row; the seed's numbers are in the file only.
    assert!(want.iter().filter(|l| l.contains("| differs |")).count() >= 20);
    assert!(want.iter().any(|l| l.contains("| holds |")));
}

#[test]
fn a_bad_claims_file_is_an_error_with_its_line() {
    let s = Scratch::new();
    let out = s.path().join("smoke");
    run_ok(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml"),
        &out,
        &[],
    );
    let claims = s.spec(
        "claims.yaml",
        "claims:\n  - {claim: c, quote: q, section: '7', kind: best, metric: rms_acc_m_s2, road: step, model: x}\n",
    );
    let o = sweep([
        "report".as_ref(),
        out.as_os_str(),
        "--claims".as_ref(),
        claims.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("claims.yaml: 2:") && err.contains("`model` is not a key of a best claim"),
        "{err}"
    );
    assert!(
        !report_of(&out).join("report.md").exists(),
        "a report was written"
    );
    // A metric that is not a column is named.
    let claims = s.spec(
        "metric.yaml",
        "claims:\n  - {claim: c, quote: q, section: '7', kind: best, metric: rms_ac, road: step, models: [x]}\n",
    );
    let o = sweep([
        "report".as_ref(),
        out.as_os_str(),
        "--claims".as_ref(),
        claims.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("rms_ac") && err.contains("rms_acc_m_s2"),
        "{err}"
    );
}

/// docs/paper_where/report.md is the "Where the claims hold" section that
/// `sweep run sweeps/paper_where.yaml && sweep report DIR --claims docs/paper/claims.yaml`
/// writes now, line for line; each reduction at the seed's point is the claims table's.
#[test]
fn the_committed_where_report_is_what_the_study_gives() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ClaimsReport {
        _scratch,
        out,
        got,
        committed,
    } = claims_report("paper_where");
    let section = |text: &str| -> Vec<String> {
        let start = text.find("## Where the claims hold").expect("the section");
        text[start..]
            .lines()
            .skip(1)
            .take_while(|l| !l.starts_with("## "))
            .filter(|l| {
                l.starts_with("- **")
                    || l.trim_start().starts_with("Reproduced only")
                    || l.trim_start().starts_with("Holds only")
                    || l.contains(" and the seed's other values.")
            })
            .map(String::from)
            .collect()
    };
    let (g, w) = (section(&got), section(&committed));
    assert_eq!(g, w, "regenerate docs/paper_where (its header says how)");
    let reductions = |l: &&String| l.starts_with("- **") && l.contains("ours at the seed's point");
    let orderings = |l: &&String| l.starts_with("- **") && l.contains("; the seed: ");
    assert_eq!(g.iter().filter(reductions).count(), 10, "10 reductions");
    // The two random-road orderings' 2 pairs each, and the comfort ordering's 2 pairs on
    // the 2 roads swept here (sine and class C).
    assert_eq!(g.iter().filter(orderings).count(), 8, "8 ordering pairs");
    // At the seed's point an ordering on one road holds or not as the claims table says
    // (its reason lists the pairs that fail: "a 0.5865 >= b 0.4711").
    for line in g.iter().filter(orderings) {
        let title = line.trim_start_matches("- **").split("**").next().unwrap();
        let (claim, pair) = title.rsplit_once(": ").unwrap();
        if pair.contains(" on ") {
            continue; // a claim over four roads: the table's verdict is over all of them
        }
        let (a, b) = pair.split_once(" < ").unwrap();
        let row = got
            .lines()
            .find(|l| l.starts_with(&format!("| {claim} |")))
            .unwrap_or_else(|| panic!("no claims row for {claim}"));
        let reason = row.rsplit('|').nth(1).unwrap();
        let fails = reason
            .split(", ")
            .any(|r| r.trim().starts_with(&format!("{a} ")) && r.contains(&format!(">= {b} ")));
        assert_eq!(
            line.contains("at the seed's point it does not hold"),
            fails,
            "{line}\n{row}"
        );
    }
    // At the seed's point the section and the claims table agree.
    for line in g.iter().filter(reductions) {
        let claim = line.trim_start_matches("- **").split("**").next().unwrap();
        let at_seed = line.split("ours at the seed's point ").nth(1).unwrap();
        let at_seed = at_seed.split(')').next().unwrap();
        let row = got
            .lines()
            .find(|l| l.starts_with(&format!("| {claim} |")))
            .unwrap_or_else(|| panic!("no claims row for {claim}"));
        assert!(
            row.contains(&format!("| {at_seed} |")),
            "{claim}: {at_seed} vs {row}"
        );
    }
    // Its figures ring the seed's point.
    for f in ["where_21.png", "where_24.png", "where_30_iso8608_c0.png"] {
        assert!(report_of(&out).join("figures").join(f).exists(), "{f}");
        assert!(
            root.join("docs/paper_where/figures").join(f).exists(),
            "{f}"
        );
    }
}
