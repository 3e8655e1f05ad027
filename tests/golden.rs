//! Every spec in `sweeps/` against digests of the output it gave before the model
//! architecture was rebuilt (commit 101aaa4, the 2026-12-14 landing): the refactor must
//! not change a bit.
//!
//! Since the unilateral tire became the default (issue 12), the `sine` and `iso8608`
//! lines are checked on each spec run with `tire: {contact: bilateral}`, the seed's
//! tire, which must still give the 101aaa4 bits. With the warm-up set to 0, so that the
//! window is the whole run, every such row of the spec as written whose wheel kept a
//! margin of contact at every sample (`min_contact_force_n > 0.1 W`: the RK4 stages
//! between samples must not touch zero either) must equal its bilateral twin in every
//! column (for a large spec with neither `step` nor `bump` roads, the rows of one shard of
//! eight: see [`GROUNDED_SHARD_ABOVE_RUNS`]). The `step` and `bump` lines are the spec as
//! written (their window ignores the warm-up): they changed once, when that window became `[0, duration_s]` (issue 12). A spec that
//! sets `tire:` itself (written since) is pinned as written.
//!
//! `tests/golden/digests.txt` holds one line per (spec, file, road kind, column): an
//! FNV-1a digest of every value's bits (nulls included) in row order, over the rows of
//! that road kind. Keying by road kind lets a later change that rightly alters only some
//! roads (say, the step and bump metric windows) keep the others checked bit for bit:
//! such a change updates exactly its lines, with the reason in its commit. Columns added
//! later are not in the file and are not checked here.
//!
//! `QUARTER_SWEEP_BLESS=1 cargo test --test integration golden` rewrites the file from
//! the current binary.

use crate::util::{concat, read_parquet, run_ok, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt32Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// `(file, road, column) -> digest rows type`.
type Digests = BTreeMap<(String, String, String), String>;

/// FNV-1a over 64-bit words.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn bytes(&mut self, s: &[u8]) {
        self.word(s.len() as u64);
        for &b in s {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
}

/// A value's bits as a hash input; a null is a marker no value can produce.
fn hash_value(h: &mut Fnv, col: &dyn Array, row: usize) {
    if col.is_null(row) {
        h.word(0x6e75_6c6c_6e75_6c6c);
        h.word(0x6e75_6c6c_6e75_6c6c);
        return;
    }
    h.word(1);
    match col.data_type() {
        DataType::Float64 => h.word(col.as_primitive::<Float64Type>().value(row).to_bits()),
        DataType::UInt64 => h.word(col.as_primitive::<UInt64Type>().value(row)),
        DataType::UInt32 => h.word(u64::from(col.as_primitive::<UInt32Type>().value(row))),
        DataType::Boolean => h.word(u64::from(col.as_boolean().value(row))),
        DataType::Utf8 => h.bytes(col.as_string::<i32>().value(row).as_bytes()),
        DataType::Dictionary(..) => {
            let d = col.as_dictionary::<Int32Type>();
            let values = d.values().as_string::<i32>();
            h.bytes(values.value(d.keys().value(row) as usize).as_bytes());
        }
        other => panic!("golden digest: unsupported column type {other}"),
    }
}

/// The road kind of each row of a results table.
fn road_of_rows(t: &RecordBatch) -> Vec<String> {
    let road = t.column_by_name("road").expect("road column");
    let d = road.as_dictionary::<Int32Type>();
    let values = d.values().as_string::<i32>();
    (0..t.num_rows())
        .map(|r| values.value(d.keys().value(r) as usize).to_string())
        .collect()
}

/// `(file, road, column) -> digest` for one table; `road_of(row)` partitions the rows.
fn digests(file: &str, t: &RecordBatch, road_of: impl Fn(usize) -> String, out: &mut Digests) {
    let schema = t.schema();
    let roads: Vec<String> = (0..t.num_rows()).map(&road_of).collect();
    for (field, col) in schema.fields().iter().zip(t.columns()) {
        let mut per_road: BTreeMap<String, (Fnv, u64)> = BTreeMap::new();
        for (row, road) in roads.iter().enumerate() {
            let e = per_road.entry(road.clone()).or_insert((Fnv::new(), 0));
            hash_value(&mut e.0, col.as_ref(), row);
            e.1 += 1;
        }
        for (road, (h, n)) in per_road {
            out.insert(
                (file.to_string(), road, field.name().clone()),
                format!("{:016x} {n} {}", h.0, field.data_type()),
            );
        }
    }
}

/// The specs under `sweeps/`, relative to the repository root, sorted.
fn specs(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![root.join("sweeps")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "yaml") {
                out.push(p.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// The output files of a run directory (of the whole sweep or of shard `shard`): the
/// results table and, if any, the time series, wherever the layout of the day puts them.
fn outputs(dir: &Path, shard: Option<(u64, u64)>) -> (PathBuf, Option<PathBuf>) {
    let layout = quarter_sweep_io::Layout::new(dir, shard);
    let results = layout.results();
    let series = [layout.timeseries(), dir.join("timeseries.parquet")]
        .into_iter()
        .find(|p| p.exists());
    (results, series)
}

/// Whether a spec chooses its tire itself (then it is pinned as written).
fn sets_tire(text: &str) -> bool {
    text.lines().any(|l| l.starts_with("tire:"))
}

/// A spec's text with the seed's two-way tire.
fn bilateral(text: &str) -> String {
    assert!(!sets_tire(text));
    format!("{text}\ntire: {{contact: bilateral}}\n")
}

/// A spec's text with `warmup_s: 0` (every spec in sweeps/ writes `warmup_s: NUMBER`).
fn no_warmup(text: &str) -> String {
    let at = text
        .find("warmup_s: ")
        .expect("a spec in sweeps/ writes warmup_s")
        + 10;
    let end = at
        + text[at..]
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .expect("a number");
    assert_eq!(text.matches("warmup_s: ").count(), 1);
    format!("{}0.0{}", &text[..at], &text[end..])
}

/// The digests of one run directory (of the whole sweep, or of shard `(k, n)`); returns
/// them and the results table.
fn run_digests(spec: &Path, dir: &Path, shard: Option<(u64, u64)>) -> (Digests, RecordBatch) {
    let arg = shard.map(|(k, n)| format!("{k}/{n}"));
    match &arg {
        Some(arg) => run_ok(spec, dir, &["--shard", arg]),
        None => run_ok(spec, dir, &[]),
    }
    let (results, series) = outputs(dir, shard);
    let t = concat(&read_parquet(&results).0);
    let roads = road_of_rows(&t);
    let mut d = BTreeMap::new();
    digests("results", &t, |r| roads[r].clone(), &mut d);
    if let Some(series) = series {
        let ids = t.column_by_name("run_id").unwrap();
        let ids = ids.as_primitive::<UInt64Type>();
        let road_of_run: HashMap<u64, String> = (0..t.num_rows())
            .map(|r| (ids.value(r), roads[r].clone()))
            .collect();
        let ts = concat(&read_parquet(&series).0);
        let ts_ids = ts.column_by_name("run_id").unwrap();
        let ts_ids = ts_ids.as_primitive::<UInt64Type>();
        digests(
            "timeseries",
            &ts,
            |r| road_of_run[&ts_ids.value(r)].clone(),
            &mut d,
        );
    }
    (d, t)
}

/// Rows of stationary roads whose wheel stayed on the road with a margin must equal the
/// bilateral run's rows in every column; returns how many were compared.
fn grounded_rows_equal(spec: &str, uni: &RecordBatch, bi: &RecordBatch) -> usize {
    assert_eq!(uni.num_rows(), bi.num_rows(), "{spec}");
    let roads = road_of_rows(uni);
    let f64s = |name: &str| {
        uni.column_by_name(name)
            .unwrap_or_else(|| panic!("{name}"))
            .as_primitive::<Float64Type>()
            .clone()
    };
    let (min_contact, rms_tire, dlc) = (
        f64s("min_contact_force_n"),
        f64s("rms_tire_force_n"),
        f64s("dlc"),
    );
    let mut compared = 0;
    for row in 0..uni.num_rows() {
        let stationary = roads[row] == "sine" || roads[row] == "iso8608";
        if !stationary || min_contact.is_null(row) {
            continue;
        }
        // W = rms_tire_force_n / dlc.
        let static_load_n = rms_tire.value(row) / dlc.value(row);
        if min_contact.value(row) <= 0.1 * static_load_n {
            continue;
        }
        for (field, col) in uni.schema().fields().iter().zip(uni.columns()) {
            let other = bi.column_by_name(field.name()).expect("same columns");
            let (mut a, mut b) = (Fnv::new(), Fnv::new());
            hash_value(&mut a, col.as_ref(), row);
            hash_value(&mut b, other.as_ref(), row);
            assert_eq!(
                a.0,
                b.0,
                "{spec} row {row} column {}: unilateral and bilateral differ though the wheel never left the road",
                field.name()
            );
        }
        compared += 1;
    }
    compared
}

/// A spec without `step` or `bump` roads and with more runs than this compares its
/// grounded rows on shard [`GROUNDED_SHARD`] of the whole-run twins (its digests still come
/// from every run): sensitivity.yaml (4608 of its 36,864 runs) and bench/million.yaml,
/// whose two twins were half this test's time.
const GROUNDED_SHARD_ABOVE_RUNS: usize = 10_000;

/// Shard 1 of 8 (`--shard 1/8`).
const GROUNDED_SHARD: (u64, u64) = (1, 8);

#[test]
fn every_spec_in_sweeps_gives_the_bits_it_gave_before_the_refactor() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let golden_path = root.join("tests/golden/digests.txt");
    let scratch = Scratch::new();
    let mut got: Digests = BTreeMap::new();
    let mut per_spec: Vec<(String, Digests)> = Vec::new();
    let mut grounded = 0;
    for spec in specs(root) {
        let name = spec.display().to_string();
        let dir = scratch.path().join(name.replace('/', "_"));
        let text = std::fs::read_to_string(root.join(&spec)).unwrap();
        let stem = name.replace('/', "_");
        let variant = |what: &str, text: String, shard: Option<(u64, u64)>| {
            let spec = scratch.spec(&format!("{stem}.{what}.yaml"), text);
            run_digests(&spec, &dir.with_extension(what), shard)
        };
        let (written, seed_tire) = if sets_tire(&text) {
            // A spec written after the unilateral tire (rough_roads.yaml): as written.
            let written = variant("whole", no_warmup(&text), None).0;
            (written, variant("as-written", text.clone(), None).0)
        } else {
            let (seed_tire, as_written) = variant("bilateral", bilateral(&text), None);
            // The whole-run twins serve the step and bump digests and the grounded rows; a
            // large spec without step or bump roads compares one shard of its runs.
            let roads = road_of_rows(&as_written);
            let stationary = roads.iter().all(|r| r == "sine" || r == "iso8608");
            let shard =
                (stationary && roads.len() > GROUNDED_SHARD_ABOVE_RUNS).then_some(GROUNDED_SHARD);
            let (written, uni) = variant("whole", no_warmup(&text), shard);
            let (_, bi) = variant("whole-bilateral", bilateral(&no_warmup(&text)), shard);
            grounded += grounded_rows_equal(&name, &uni, &bi);
            (written, seed_tire)
        };
        let mut d = BTreeMap::new();
        for (k, v) in written {
            if k.1 == "step" || k.1 == "bump" {
                d.insert(k, v);
            }
        }
        for (k, v) in seed_tire {
            if k.1 == "sine" || k.1 == "iso8608" {
                d.insert(k, v);
            }
        }
        for (k, v) in &d {
            got.insert(
                (name.clone(), k.0.clone(), format!("{} {}", k.1, k.2)),
                v.clone(),
            );
        }
        per_spec.push((name, d));
    }
    assert!(grounded > 100, "only {grounded} grounded rows compared");
    let render = |m: &Digests| {
        let mut s = String::from(
            "# spec file road column: digest rows type (tests/golden.rs; do not edit by hand)\n",
        );
        for ((spec, file, road_col), v) in m {
            s.push_str(&format!("{spec} {file} {road_col}: {v}\n"));
        }
        s
    };
    if std::env::var_os("QUARTER_SWEEP_BLESS").is_some() {
        std::fs::create_dir_all(golden_path.parent().unwrap()).unwrap();
        std::fs::write(&golden_path, render(&got)).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&golden_path).expect("tests/golden/digests.txt");
    let mut checked = 0;
    let mut wrong = Vec::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (key, want) = line.split_once(": ").expect("golden line");
        let mut parts = key.splitn(3, ' ');
        let (spec, file, road_col) = (
            parts.next().unwrap(),
            parts.next().unwrap(),
            parts.next().unwrap(),
        );
        match got.get(&(spec.to_string(), file.to_string(), road_col.to_string())) {
            Some(v) if v == want => checked += 1,
            Some(v) => wrong.push(format!("{key}: want {want}, got {v}")),
            None => wrong.push(format!("{key}: missing from the output")),
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} golden digests differ:\n{}",
        wrong.len(),
        checked + wrong.len(),
        wrong.join("\n")
    );
    // Every spec in sweeps/ is covered.
    for (name, d) in &per_spec {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{name} "))),
            "{name} has no golden digests (bless them: QUARTER_SWEEP_BLESS=1)"
        );
        assert!(!d.is_empty());
    }
    assert!(checked > 100, "only {checked} digests checked");
}
