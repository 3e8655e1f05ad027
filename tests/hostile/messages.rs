//! Defects 10, 13 and 14 (the spec's errors and warnings): what the user is told.

use super::*;

#[test]
fn defect_10_physical_ranges_and_the_stability_check_names_what_sets_the_fastest_mode() {
    let with_roads = |head: &str| format!("{head}roads:\n  - step: {{amplitude_m: 0.05}}\n");
    // (what, spec, substrings of the message)
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "tire stiffness 1e308",
            with_roads("vehicle:\n  tire_stiffness_n_per_m: 1e308\n"),
            vec![":2:", "vehicle.tire_stiffness_n_per_m", "[1, 1e9]"],
        ),
        (
            "sprung mass 5e-324",
            with_roads("vehicle:\n  sprung_mass_kg: 5e-324\n"),
            vec![":2:", "vehicle.sprung_mass_kg", "[0.1, 1e5]"],
        ),
        (
            "damping 1e308",
            with_roads("vehicle:\n  damping_n_s_per_m: 1e308\n"),
            vec![":2:", "vehicle.damping_n_s_per_m", "[0, 1e7]"],
        ),
        (
            "a stiff tire sets the fastest mode",
            with_roads("vehicle:\n  tire_stiffness_n_per_m: [1e5, 1e9]\n"),
            vec![
                ":2:",
                "vehicle.tire_stiffness_n_per_m",
                "largest value",
                "tire_stiffness_n_per_m <= ",
                "dt_s <= ",
            ],
        ),
        (
            "pressure in bar",
            with_roads("air_spring:\n  p0_pa: 4\n"),
            vec![":2:", "air_spring.p0_pa", "4 bar is 4e5"],
        ),
        (
            "a light wheel sets the fastest mode",
            with_roads("vehicle:\n  unsprung_mass_kg: 0.02\n"),
            vec![
                ":2:",
                "vehicle.unsprung_mass_kg",
                "smallest value",
                "unsprung_mass_kg >= ",
                "dt_s <= ",
            ],
        ),
        (
            "c_max sets the fastest mode",
            with_roads("models: [linear_skyhook]\ncontrol:\n  c_max_n_s_per_m: 1e7\n"),
            vec![
                ":3:",
                "control.c_max_n_s_per_m",
                "c_max_n_s_per_m <= 117700",
                "dt_s <= ",
            ],
        ),
    ];
    let s = Scratch::new();
    for (what, text, needles) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{what}: {e}");
        for n in needles {
            assert!(e.contains(n), "{what}: message lacks {n:?}: {e}");
        }
        // No number of hundreds of digits, whatever the input.
        assert!(
            e.split(|c: char| !c.is_ascii_digit()).all(|d| d.len() < 20),
            "{what}: {e}"
        );
    }
}

#[test]
fn defect_13_parser_jargon_never_reaches_the_user() {
    let s = Scratch::new();
    let nodes = format!("roads: [{}]\n", vec!["step: {}"; 100_000].join(", "));
    // (what, spec, substrings the message must hold)
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "a duplicate key",
            "roads: [step: {}]\nroads: [step: {}]\n".into(),
            vec![":2:", "`roads` is given twice"],
        ),
        (
            "two documents",
            "roads: [step: {}]\n---\nroads: [step: {}]\n".into(),
            vec![":3:", "more than one YAML document"],
        ),
        (
            "no roads",
            "name: x\n".into(),
            vec!["needs a `roads:` list"],
        ),
        (
            "a negative seed",
            "simulation: {seed: -1}\nroads: [step: {}]\n".into(),
            vec![":1:20", "at `seed`", "whole number"],
        ),
        (
            "a word for replicates",
            "roads: [iso8608: {replicates: x}]\n".into(),
            vec!["at `replicates`", "whole number"],
        ),
        (
            "a road without its mapping",
            "roads: [step: ~]\n".into(),
            vec!["at `step`", "null value"],
        ),
        (
            "a number for a road's mapping",
            "roads: [step: 5]\n".into(),
            vec!["at `step`", "mapping of keys"],
        ),
        (
            "a tagged number",
            "simulation: {dt_s: !!str 0.001}\nroads: [step: {}]\n".into(),
            vec!["at `dt_s`", "a number"],
        ),
        ("250001 nodes", nodes, vec!["too large", "grids"]),
    ];
    let jargon = [
        "DuplicateKeyPolicy",
        "from_str_multiple",
        "budget breached",
        "Nodes {",
        "invalid u64",
        "invalid u32",
        "missing field",
        "at `name`",
        "invalid floating point",
        "mapping start",
    ];
    for (what, text, needles) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{what}: {e}");
        for n in needles {
            assert!(e.contains(n), "{what}: message lacks {n:?}: {e}");
        }
        for j in jargon {
            assert!(!e.contains(j), "{what}: parser jargon {j:?} in {e}");
        }
    }
}

#[test]
fn defect_13_an_io_error_says_the_os_text_once() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    std::fs::write(s.path().join("file"), "").unwrap();
    let missing = s.path().join("missing.yaml");
    let cases = [
        sweep(["check", &missing.display().to_string()]),
        run_sweep(&spec, &s.path().join("file/x"), &["--quiet"]),
        sweep(["report", &s.path().join("nowhere").display().to_string()]),
    ];
    for o in cases {
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert_eq!(e.matches("(os error").count(), 1, "{e}");
    }
}

#[test]
fn defect_14_check_warns_of_a_record_filter_that_matches_no_run_and_escapes_names() {
    let s = Scratch::new();
    let spec = s.spec(
        "rec.yaml",
        format!("{TINY}record: [{{model: air_skyhook, road: step}}, {{road: sine}}]\n"),
    );
    let o = sweep(["check", &spec.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("record filter 1 ({model: air_skyhook, road: step}) matches no run"),
        "{out}"
    );
    assert!(!out.contains("record filter 2"), "{out}");
    // A spec file whose name holds an escape code: printed escaped.
    let evil = s.spec("evil\u{1b}[2J.yaml", TINY.replace("name: tiny\n", ""));
    let o = sweep(["check", &evil.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.contains('\u{1b}') && out.contains("\\u{1b}"), "{out}");
}

#[test]
fn defect_14_null_values_and_unknown_tags_are_errors() {
    let s = Scratch::new();
    let cases = [
        (
            "simulation: {dt_s: ~}\nroads: [step: {}]\n",
            ":1:",
            "null value",
        ),
        (
            "simulation:\n  dt_s: null\nroads: [step: {}]\n",
            ":2:",
            "null value",
        ),
        (
            "air_spring:\n  p0_pa:\nroads: [step: {}]\n",
            ":2:",
            "null value",
        ),
        (
            "simulation: {dt_s: !foo 0.001}\nroads: [step: {}]\n",
            ":1:",
            "!foo",
        ),
    ];
    for (text, at, want) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{text}: {e}");
        assert!(e.contains(at) && e.contains(want), "{text}: {e}");
    }
}

#[test]
fn defect_13_a_speed_that_looks_like_km_h_is_warned_of() {
    let s = Scratch::new();
    let spec = s.spec(
        "fast.yaml",
        "models: [linear_passive]\nroads:\n  - iso8608: {class: C, speed_mps: [20, 90]}\n  - bump: {speed_mps: 72}\n",
    );
    let o = sweep(["check", &spec.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains(":3:") && out.contains("speed_mps = 90 is in m/s (324 km/h)"),
        "{out}"
    );
    assert!(
        out.contains(":4:") && out.contains("speed_mps = 72 is in m/s"),
        "{out}"
    );
    assert!(!out.contains("speed_mps = 20 "), "{out}");
    let o = run_sweep(&spec, &s.path().join("out"), &["--quiet"]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("speed_mps = 90 is in m/s"),
        "{}",
        stderr(&o)
    );
}
