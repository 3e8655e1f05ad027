//! A catalogue of malformed specs: each exits non-zero with a message naming the key
//! and, where known, the line, and leaves no Parquet file behind.

use crate::util::{parquet_files, sweep, Scratch};

const OK_ROADS: &str = "roads:\n  - step: {amplitude_m: 0.05}\n";

/// (name, spec bytes, substrings the message must contain).
fn catalogue() -> Vec<(&'static str, Vec<u8>, Vec<&'static str>)> {
    let with_roads = |head: &str| format!("{head}{OK_ROADS}").into_bytes();
    vec![
        ("unknown top-level key", with_roads("vehicel: {sprung_mass_kg: 800}\n"), vec![":1:", "vehicel"]),
        ("unknown nested key", with_roads("vehicle:\n  sprung_mass: 800\n"), vec![":2:", "sprung_mass"]),
        ("wrong type", with_roads("vehicle:\n  sprung_mass_kg: heavy\n"), vec![":2:", "sprung_mass_kg", "heavy"]),
        ("non-finite number", with_roads("air_spring:\n  p0_pa: .nan\n"), vec![":2:", "p0_pa"]),
        ("infinite number in a list", with_roads("air_spring:\n  p0_pa: [0.6e6, .inf]\n"), vec![":2:", "p0_pa"]),
        ("negative mass", with_roads("vehicle:\n  sprung_mass_kg: -800\n"), vec![":2:", "vehicle.sprung_mass_kg", "-800", "[0.1, 1e5]"]),
        ("zero tire stiffness", with_roads("vehicle:\n  tire_stiffness_n_per_m: 0\n"), vec![":2:", "tire_stiffness_n_per_m"]),
        ("non-positive volume", with_roads("air_spring:\n  v0_m3: -1\n"), vec![":2:", "v0_m3"]),
        ("p0 not above pa", with_roads("air_spring:\n  p0_pa: 0.1e6\n  pa_pa: 0.1e6\n"), vec![":2:", "p0_pa", "pa_pa"]),
        ("v0 below bag volume", with_roads("air_spring:\n  v0_m3: 0.01\n"), vec![":2:", "v0_m3", "A_e(0) h0"]),
        ("warmup not below duration", with_roads("simulation:\n  duration_s: 2.0\n  warmup_s: 2.0\n"), vec![":3:", "warmup_s", "duration_s"]),
        ("a sine run shorter than the default warm-up", b"simulation:\n  duration_s: 1.5\nroads:\n  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}\n".to_vec(), vec![":2:", "simulation.duration_s", "1.5", "warmup_s = 2 by default"]),
        ("warmup not below duration on a bump", b"simulation: {duration_s: 1.5, warmup_s: 1.5}\nroads:\n  - bump: {height_m: 0.05}\n".to_vec(), vec![":1:", "simulation.warmup_s", "less than duration_s = 1.5"]),
        ("dt beyond RK4 stability", with_roads("simulation:\n  dt_s: 0.05\n"), vec![":2:", "dt_s", "RK4", "dt_s <="]),
        ("c_max beyond RK4 stability", with_roads("models: [linear_skyhook, air_lqr]\ncontrol:\n  damper_time_constant_s: 0.01\n  c_max_n_s_per_m: [5000, 2.0e5]\n"), vec![":4:", "control.c_max_n_s_per_m", "200000", "c_max_n_s_per_m <= ", "dt_s <= "]),
        ("zero LQR travel weight", with_roads("models: [linear_lqr]\ncontrol:\n  lqr_q_travel: 0\n"), vec![":3:", "control.lqr_q_travel", "> 0", "drift"]),
        ("zero-step grid", with_roads("skyhook:\n  zeta_sky: {start: 0.1, stop: 1.0, steps: 0}\n"), vec![":2:", "zeta_sky", "steps"]),
        ("empty list", with_roads("skyhook:\n  zeta_sky: []\n"), vec![":2:", "zeta_sky", "non-empty"]),
        ("unknown grid key", with_roads("skyhook:\n  zeta_sky: {start: 0.1, stop: 1.0, step: 3}\n"), vec![":2:", "zeta_sky", "step"]),
        ("unknown model", with_roads("models: [linear_passive, air_bag]\n"), vec![":1:", "models", "air_bag"]),
        ("unknown road class", b"roads:\n  - iso8608: {class: [C, Q]}\n".to_vec(), vec![":2:", "class", "Q"]),
        ("unknown road kind", b"roads:\n  - gravel: {depth_m: 1}\n".to_vec(), vec![":2:", "gravel"]),
        ("grid beyond the cap", with_roads("vehicle:\n  sprung_mass_kg: {start: 100, stop: 1000, steps: 100000}\n  unsprung_mass_kg: {start: 10, stop: 100, steps: 10000}\n"), vec!["4000000000", "100000000", "vehicle.sprung_mass_kg (100000)"]),
        ("empty roads", b"roads: []\n".to_vec(), vec![":1:", "roads"]),
        ("empty file", b"".to_vec(), vec!["empty"]),
        ("only comments", b"# nothing here\n\n".to_vec(), vec!["empty"]),
        ("not UTF-8", b"roads:\n  - step: {amplitude_m: \xff\xfe}\n".to_vec(), vec![":2:", "UTF-8"]),
        ("truncated YAML", b"roads:\n  - iso8608: {class: [C, D\n".to_vec(), vec![":2:", "class"]),
        ("class and gd_n0_m3 together", b"roads:\n  - iso8608: {class: C, gd_n0_m3: 1e-4}\n".to_vec(), vec![":2:", "gd_n0_m3", "not both"]),
        ("bad control", with_roads("simulation: {control: sometimes}\n"), vec![":1:", "control", "per_step"]),
        ("unknown contact law", with_roads("tire: {contact: sticky}\n"), vec![":1:", "tire.contact", "sticky", "unilateral", "bilateral"]),
        ("contact as a number", with_roads("tire:\n  contact: 1\n"), vec![":2:", "tire.contact", "unilateral"]),
        ("contact word twice", with_roads("tire:\n  contact: [bilateral, bilateral]\n"), vec![":2:", "tire.contact", "once"]),
        ("words and numbers mixed", with_roads("tire:\n  contact: [unilateral, 1]\n"), vec![":2:", "contact", "not both"]),
        ("a word for a number", with_roads("air_spring:\n  p0_pa: [high, low]\n"), vec![":2:", "air_spring.p0_pa", "high", "[1000, 1e8]"]),
        ("unknown tire key", with_roads("tire:\n  grip: 1.0\n"), vec![":2:", "tire.grip", "contact"]),
        ("air2 orifice too wide for dt", with_roads("models: [air2_passive]\nair_spring:\n  orifice_diameter_m: [0.01, 0.3]\n"), vec![":3:", "air_spring.orifice_diameter_m", "0.3", "orifice", "dt_s <= 0.0000553", "orifice_diameter_m <= 0.0705"]),
        ("negative orifice diameter", with_roads("models: [air2_skyhook]\nair_spring:\n  orifice_diameter_m: -0.01\n"), vec![":3:", "air_spring.orifice_diameter_m", "[0, 1]"]),
        ("discharge coefficient above 1", with_roads("models: [air2_passive]\nair_spring:\n  discharge_coefficient: 1.2\n"), vec![":3:", "air_spring.discharge_coefficient", "ideal flow"]),
        ("a window key on a bump", b"roads:\n  - bump: {height_m: 0.05, warmup_s: 1.0}\n".to_vec(), vec![":2:", "warmup_s"]),
        ("a window key on a step", b"roads:\n  - step:\n      amplitude_m: 0.05\n      window_s: [0, 1]\n".to_vec(), vec![":4:", "window_s"]),
    ]
}

#[test]
fn every_malformed_spec_is_refused_clearly_and_writes_nothing() {
    let cases = catalogue();
    assert!(cases.len() >= 12);
    for (name, bytes, needles) in cases {
        let s = Scratch::new();
        let spec = s.spec("bad.yaml", &bytes);
        let out = s.path().join("out");
        for cmd in ["run", "check"] {
            let mut args = vec![cmd.to_string(), spec.display().to_string()];
            if cmd == "run" {
                args.extend(["--out".to_string(), out.display().to_string()]);
            }
            let o = sweep(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{name}: {cmd} exited 0");
            assert_eq!(
                o.status.code(),
                Some(1),
                "{name}: {cmd}: exit code (a panic gives 101): {err}"
            );
            assert!(err.starts_with("Error: "), "{name}: {err}");
            assert!(
                err.contains("bad.yaml"),
                "{name}: message names the file: {err}"
            );
            for n in &needles {
                assert!(err.contains(n), "{name}: message lacks {n:?}: {err}");
            }
            assert_eq!(
                err.trim_end().lines().count(),
                1,
                "{name}: one paragraph: {err}"
            );
            assert!(
                !err.contains("panicked") && !err.contains("backtrace"),
                "{name}: {err}"
            );
        }
        assert!(parquet_files(&out).is_empty(), "{name}: left Parquet files");
        assert!(!out.exists(), "{name}: created the output directory");
    }
}

#[test]
fn missing_file_is_a_clear_error() {
    let o = sweep(["check", "/nonexistent/spec.yaml"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("/nonexistent/spec.yaml") && err.contains("cannot read"),
        "{err}"
    );
}

/// A wide orifice at a small step is taken, with a warning when its flow mode is within a
/// factor 2 of RK4's limit (0.2 m at 1e-4 s: rate 2.0e4 1/s, rate x dt 2.0 of 2.5).
#[test]
fn check_warns_of_an_orifice_near_the_rk4_limit() {
    let s = Scratch::new();
    let spec = s.spec(
        "wide.yaml",
        format!("simulation: {{dt_s: 1.0e-4, duration_s: 1.0, warmup_s: 0.1}}\nmodels: [air2_passive]\nair_spring:\n  orifice_diameter_m: [0.01, 0.2]\n{OK_ROADS}"),
    );
    let o = sweep(&["check".to_string(), spec.display().to_string()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("air2 orifice (linearised at rest):"),
        "{text}"
    );
    assert!(
        text.contains("(orifice_diameter_m = 0.2 m): rate x dt_s = 2.0"),
        "{text}"
    );
    assert!(
        text.contains("warning: air2: the orifice's flow mode is within a factor 2"),
        "{text}"
    );
    // At 0.05 m the mode is 16 times slower: no warning.
    let calm = s.spec(
        "calm.yaml",
        format!("simulation: {{dt_s: 1.0e-4, duration_s: 1.0, warmup_s: 0.1}}\nmodels: [air2_passive]\nair_spring:\n  orifice_diameter_m: 0.05\n{OK_ROADS}"),
    );
    let o = sweep(&["check".to_string(), calm.display().to_string()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(!text.contains("within a factor 2"), "{text}");
}
