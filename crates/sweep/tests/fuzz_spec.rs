//! Fuzzing the spec parser and validator: arbitrary bytes, mutated corpus specs and
//! generated structured specs must give `Ok` or a `SpecError`, never a panic; a valid
//! spec must also expand into a plan and its errors must render.
//!
//! `cargo test` runs a short, seeded session (a few seconds). The long session:
//!
//! ```sh
//! FUZZ_SECONDS=600 cargo test --release -p quarter-sweep --test fuzz_spec -- --ignored --nocapture
//! ```
//!
//! Inputs that panic are written to `target/fuzz-crashes/` and reported; each one found
//! gets a file in `fuzz/regressions/`, which `regressions_do_not_panic` replays.

use quarter_sweep::{Plan, Spec};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join(name)
}

fn files(d: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "yaml"))
                .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
                .collect()
        })
        .unwrap_or_default();
    out.sort();
    out
}

/// Parses, and for a valid spec expands the plan; `Ok(valid)`, or `Err` with the panic
/// message.
fn exercise(bytes: &[u8]) -> Result<bool, String> {
    catch_unwind(AssertUnwindSafe(|| match Spec::parse("fuzz.yaml", bytes) {
        Ok(spec) => {
            let plan = Plan::new(spec);
            let _ = plan.total_runs();
            let n = plan.total_runs().min(3);
            for k in 0..n.max(1) {
                let _ = plan.shard_runs(k.min(n.saturating_sub(1)), n.max(1));
            }
            true
        }
        Err(e) => {
            let _ = e.to_string();
            false
        }
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })
}

/// Tokens that YAML and the spec grammar care about.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ":",
    ": ",
    ", ",
    "- ",
    "\n",
    "\n  ",
    "\n    - ",
    "#",
    "&a ",
    "*a",
    "!!str ",
    "!!float ",
    "~",
    "null",
    "''",
    "\"\"",
    "'",
    "\"",
    "\\",
    "---\n",
    "...\n",
    "? ",
    "|\n  ",
    ">-\n  ",
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    ".nan",
    ".inf",
    "-.inf",
    "18446744073709551616",
    "4294967296",
    "0x10",
    "0o7",
    "1_000",
    "true",
    "yes",
    "steps",
    "start",
    "stop",
    "step",
    "bump",
    "sine",
    "iso8608",
    "class",
    "A",
    "H",
    "Z",
    "models",
    "roads",
    "record",
    "simulation",
    "vehicle",
    "air_spring",
    "skyhook",
    "p0_pa",
    "zeta_sky",
    "dt_s",
    "duration_s",
    "warmup_s",
    "replicates",
    "speed_mps",
    "amplitude_m",
    "height_m",
    "length_m",
    "frequency_hz",
    "cutoff_hz",
    "cutoff_cycles_per_m",
    "gd_n0_m3",
    "control",
    "per_stage",
    "seed",
    "name",
    "air_skyhook",
    "linear_passive",
    "polytropic_n",
    "v0_m3",
    "h0_m",
    "pa_pa",
    "c_min_n_s_per_m",
    "c_max_n_s_per_m",
    "sprung_mass_kg",
    "t0_s",
    "replicate",
    "model",
    "road",
    "\u{feff}",
    "é",
    "\t",
    "\r\n",
    "\0",
];

fn mutate(rng: &mut Xoshiro256PlusPlus, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..rng.random_range(1..=8) {
        let len = v.len();
        match rng.random_range(0..6) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                v[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                let j = (i + rng.random_range(1..=16)).min(len);
                v.drain(i..j);
            }
            2 if len > 0 => {
                let i = rng.random_range(0..len);
                let j = (i + rng.random_range(1..=32)).min(len);
                let chunk = v[i..j].to_vec();
                let at = rng.random_range(0..=len);
                v.splice(at..at, chunk);
            }
            3 => {
                let t = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                let at = rng.random_range(0..=len);
                v.splice(at..at, t.iter().copied());
            }
            4 if len > 0 => {
                // Replace a number-ish run with another token.
                let i = rng.random_range(0..len);
                let j = (i..len)
                    .find(|&k| !v[k].is_ascii_alphanumeric() && v[k] != b'.')
                    .unwrap_or(len);
                let t = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                v.splice(i..j, t.iter().copied());
            }
            _ => {
                let at = rng.random_range(0..=len);
                v.insert(at, rng.random_range(0..=255u8));
            }
        }
    }
    v
}

/// A random value of the spec's shapes: scalar, list or grid, with edge numbers.
fn value(rng: &mut Xoshiro256PlusPlus) -> String {
    let num = |rng: &mut Xoshiro256PlusPlus| -> String {
        match rng.random_range(0..8) {
            0 => "0".into(),
            1 => "-1".into(),
            2 => ".nan".into(),
            3 => "1e308".into(),
            4 => format!("{}", rng.random_range(-1000..1000)),
            5 => format!(
                "{:e}",
                rng.random::<f64>() * 10f64.powi(rng.random_range(-12..12))
            ),
            6 => "\"x\"".into(),
            _ => format!("{}", rng.random::<f64>()),
        }
    };
    match rng.random_range(0..4) {
        0 => num(rng),
        1 => {
            let n = rng.random_range(0..5);
            let items: Vec<String> = (0..n).map(|_| num(rng)).collect();
            format!("[{}]", items.join(", "))
        }
        2 => format!(
            "{{start: {}, stop: {}, steps: {}}}",
            num(rng),
            num(rng),
            ["0", "1", "3", "100000", "-2", "1.5"][rng.random_range(0..6)]
        ),
        _ => "{}".into(),
    }
}

fn structured(rng: &mut Xoshiro256PlusPlus) -> Vec<u8> {
    const SECTIONS: [(&str, &[&str]); 4] = [
        (
            "simulation",
            &["dt_s", "duration_s", "warmup_s", "seed", "control"],
        ),
        (
            "vehicle",
            &[
                "sprung_mass_kg",
                "unsprung_mass_kg",
                "spring_stiffness_n_per_m",
                "tire_stiffness_n_per_m",
                "damping_n_s_per_m",
            ],
        ),
        (
            "air_spring",
            &["p0_pa", "pa_pa", "v0_m3", "polytropic_n", "h0_m"],
        ),
        (
            "skyhook",
            &["zeta_sky", "c_min_n_s_per_m", "c_max_n_s_per_m"],
        ),
    ];
    const ROADS: [(&str, &[&str]); 4] = [
        ("step", &["amplitude_m", "t0_s"]),
        ("bump", &["height_m", "length_m", "speed_mps", "t0_s"]),
        ("sine", &["amplitude_m", "frequency_hz"]),
        (
            "iso8608",
            &[
                "class",
                "gd_n0_m3",
                "speed_mps",
                "replicates",
                "cutoff_hz",
                "cutoff_cycles_per_m",
            ],
        ),
    ];
    let mut s = String::from("name: fuzz\n");
    for (section, keys) in SECTIONS {
        if rng.random_bool(0.6) {
            let mut kv: Vec<String> = Vec::new();
            for k in keys {
                if rng.random_bool(0.5) {
                    kv.push(format!("{k}: {}", value(rng)));
                }
            }
            s.push_str(&format!("{section}: {{{}}}\n", kv.join(", ")));
        }
    }
    if rng.random_bool(0.7) {
        let models = [
            "linear_passive",
            "linear_skyhook",
            "air_passive",
            "air_skyhook",
            "bogus",
        ];
        let n = rng.random_range(0..4);
        let m: Vec<&str> = (0..n)
            .map(|_| models[rng.random_range(0..models.len())])
            .collect();
        s.push_str(&format!("models: [{}]\n", m.join(", ")));
    }
    s.push_str("roads:\n");
    for _ in 0..rng.random_range(0..4) {
        let (kind, keys) = ROADS[rng.random_range(0..ROADS.len())];
        let mut kv: Vec<String> = Vec::new();
        for k in keys {
            if !rng.random_bool(0.5) {
                continue;
            }
            kv.push(if *k == "class" {
                format!(
                    "class: {}",
                    ["C", "[A, C]", "Q", "3"][rng.random_range(0..4)]
                )
            } else {
                format!("{k}: {}", value(rng))
            });
        }
        s.push_str(&format!("  - {kind}: {{{}}}\n", kv.join(", ")));
    }
    if rng.random_bool(0.3) {
        s.push_str("record: [{model: air_skyhook, road: step, replicate: 0}]\n");
    }
    s.into_bytes()
}

/// Runs the fuzzer for `budget`; returns (inputs tried, valid ones, crashes).
fn fuzz(seed: u64, budget: Duration) -> (u64, u64, Vec<(Vec<u8>, String)>) {
    let mut corpus: Vec<Vec<u8>> = files(&dir("corpus")).into_iter().map(|(_, b)| b).collect();
    corpus.extend(files(&dir("regressions")).into_iter().map(|(_, b)| b));
    assert!(!corpus.is_empty(), "fuzz/corpus is empty");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let start = Instant::now();
    let mut tried = 0u64;
    let mut valid = 0u64;
    let mut crashes = Vec::new();
    while start.elapsed() < budget {
        let input = match rng.random_range(0..10) {
            0 => (0..rng.random_range(0..256))
                .map(|_| rng.random::<u8>())
                .collect(),
            1..=3 => structured(&mut rng),
            _ => {
                let seed = &corpus[rng.random_range(0..corpus.len())];
                mutate(&mut rng, seed)
            }
        };
        tried += 1;
        match exercise(&input) {
            Ok(v) => valid += u64::from(v),
            Err(msg) => {
                crashes.push((input, msg));
                if crashes.len() >= 20 {
                    break;
                }
            }
        }
    }
    (tried, valid, crashes)
}

fn report(tried: u64, valid: u64, crashes: &[(Vec<u8>, String)]) {
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-crashes");
    if !crashes.is_empty() {
        std::fs::create_dir_all(&out).unwrap();
        for (i, (input, _)) in crashes.iter().enumerate() {
            std::fs::write(out.join(format!("crash-{i}.yaml")), input).unwrap();
        }
    }
    let msgs: Vec<&str> = crashes.iter().map(|c| c.1.as_str()).collect();
    assert!(
        crashes.is_empty(),
        "{} of {tried} inputs panicked (saved in {}): {msgs:?}",
        crashes.len(),
        out.display()
    );
    eprintln!("{tried} inputs ({valid} valid specs expanded into plans), no panic");
    assert!(valid > 0, "the fuzzer never produced a valid spec");
}

#[test]
fn corpus_and_regressions_do_not_panic() {
    let mut n = 0;
    for d in ["corpus", "regressions"] {
        for (name, bytes) in files(&dir(d)) {
            exercise(&bytes).unwrap_or_else(|m| panic!("{name}: {m}"));
            n += 1;
        }
    }
    assert!(n >= 5);
}

#[test]
fn a_short_fuzz_session_finds_no_panic() {
    let secs: u64 = std::env::var("FUZZ_SHORT_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let (tried, valid, crashes) = fuzz(0x5eed, Duration::from_secs(secs));
    report(tried, valid, &crashes);
}

#[test]
#[ignore = "long: FUZZ_SECONDS=600 cargo test --release -p quarter-sweep --test fuzz_spec -- --ignored"]
fn a_long_fuzz_session_finds_no_panic() {
    let secs: u64 = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(1);
    eprintln!("seed {seed}");
    let (tried, valid, crashes) = fuzz(seed, Duration::from_secs(secs));
    report(tried, valid, &crashes);
}
