//! Defects 08 and 14 (estimates): memory and size are bounded and `sweep check` says them.

use super::*;

/// Peak resident memory (VmHWM) of a `sweep run` stopped at the `published` test hook,
/// i.e. after simulating, sealing and merging everything, in bytes.
fn peak_rss_at_publish(spec: &Path, out: &Path, threads: &str) -> f64 {
    let child = paused_run(spec, out, &["--threads", threads], "published");
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    kill(child);
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    kb * 1024.0
}

/// The figure after `memory: about ` in `sweep check`'s output, in bytes.
fn check_memory_estimate(spec: &Path, threads: &str) -> f64 {
    let o = sweep(["check", &spec.display().to_string(), "--threads", threads]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let figure = out
        .lines()
        .find_map(|l| l.strip_prefix("memory: about "))
        .unwrap_or_else(|| panic!("no memory estimate in\n{out}"));
    bytes_figure(figure)
}

/// `sweep check`'s memory estimate for `spec` is 0.8x to 2x the `peak` a run measured.
fn assert_check_estimates(spec: &Path, threads: &str, peak: f64) {
    let estimate = check_memory_estimate(spec, threads);
    assert!(
        estimate >= peak * 0.8 && estimate <= peak * 2.0,
        "sweep check says {:.0} MB, the run peaked at {:.0} MB",
        estimate / 1e6,
        peak / 1e6
    );
}

/// A figure such as `12.3 MB` or `660 kB` at the start of `text`, in bytes.
fn bytes_figure(text: &str) -> f64 {
    let mut words = text.split(' ');
    let value: f64 = words.next().unwrap().parse().unwrap();
    value
        * match words.next().unwrap().trim_end_matches([',', ';']) {
            "kB" => 1e3,
            "MB" => 1e6,
            "GB" => 1e9,
            u => panic!("unit {u}"),
        }
}

#[test]
fn defect_08_recorded_time_series_are_bounded_in_memory_and_check_says_the_peak() {
    // 24 recorded runs of 400,001 step points each (9.6e6 points): held for the whole
    // wave, as before, that is 1.08 GB of samples (112 bytes a point) and more while they
    // are converted; bounded, at most 4,194,304 points (336 MB as Arrow columns) plus one
    // batch of at most 1,048,576 points per worker.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    let spec = s.spec(
        "record.yaml",
        "simulation: {dt_s: 0.001, duration_s: 400.0, warmup_s: 1.0}\n\
         control: {zeta_sky: {start: 0.1, stop: 0.5, steps: 12}}\n\
         models: [linear_skyhook, air_skyhook]\n\
         roads:\n  - iso8608: {class: C, speed_mps: 20}\n\
         record:\n  - {model: linear_skyhook}\n  - {model: air_skyhook}\n",
    );
    let peak = peak_rss_at_publish(&spec, &s.path().join("out"), "2");
    // The README's bound: 336 MB + 2 x 117 MB + the rest.
    assert!(peak < 700e6, "peak memory {:.0} MB", peak / 1e6);
    assert_check_estimates(&spec, "2", peak);
    // All 24 runs' series are published, in run order.
    let (batches, _) = read_parquet(&crate::util::timeseries_of(&s.path().join("out")));
    let ids = concat(&batches);
    let ids = ids
        .column_by_name("run_id")
        .unwrap()
        .as_primitive::<arrow_array::types::UInt64Type>();
    // (A run that leaves its stroke stops its series there.)
    assert!(ids.values().windows(2).all(|w| w[0] <= w[1]));
    let mut distinct = ids.values().to_vec();
    distinct.dedup();
    assert_eq!(distinct, (0..24).collect::<Vec<u64>>());
}

#[test]
fn defect_08_a_long_recorded_run_streams_its_series_to_disk() {
    // One recorded run of 2,000,000 steps. Held whole, as before, that is 224 MB of
    // samples and then 160 MB of Arrow columns (the build before streaming peaked at
    // 403 MB on this spec, 2026-12-18); streamed, the run holds one piece of 65,536
    // points (7.3 MB) at a time and its spool file takes the rest.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    let spec = s.spec(
        "long.yaml",
        "simulation: {dt_s: 0.001, duration_s: 2000.0, warmup_s: 1.0}\n\
         models: [linear_passive]\n\
         roads:\n  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}\n\
         record:\n  - {model: linear_passive}\n",
    );
    let out = s.path().join("out");
    let peak = peak_rss_at_publish(&spec, &out, "2");
    assert!(peak < 150e6, "peak memory {:.0} MB", peak / 1e6);
    assert_check_estimates(&spec, "2", peak);
    // (peak_rss_at_publish stops the run after publishing: its checkpoint is left.)
    std::fs::remove_dir_all(checkpoint_of(&out)).unwrap();
    let series_of = |out: &Path| {
        let path = crate::util::timeseries_of(out);
        let meta = parquet::file::reader::FileReader::metadata(
            &parquet::file::serialized_reader::SerializedFileReader::new(
                std::fs::File::open(&path).unwrap(),
            )
            .unwrap(),
        )
        .clone();
        let sizes: Vec<i64> = meta.row_groups().iter().map(|g| g.num_rows()).collect();
        (concat(&read_parquet(&path).0), sizes)
    };
    let (series, sizes) = series_of(&out);
    // Every point once, in time order: a piece lost, repeated or misplaced breaks t = i dt.
    assert_eq!(series.num_rows(), 2_000_001);
    let t = series
        .column_by_name("t_s")
        .unwrap()
        .as_primitive::<Float64Type>();
    for (i, t) in t.values().iter().enumerate() {
        assert!((t - i as f64 * 1e-3).abs() < 1e-9, "point {i}: t = {t}");
    }
    assert!(sizes.iter().all(|&n| n <= 65_536), "row groups {sizes:?}");
    // The series agrees with the metrics, which the kernel computes apart from it: the
    // RMS of a_s after the 1 s warm-up.
    let a = series
        .column_by_name("a_s_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    let tail = &a.values()[1000..];
    let rms = (tail.iter().map(|x| x * x).sum::<f64>() / tail.len() as f64).sqrt();
    let (rows, _) = read_parquet(&out.join("results.parquet"));
    let want = concat(&rows)
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>()
        .value(0);
    assert!((rms - want).abs() < 1e-5 * want, "rms {rms} against {want}");

    // Killed while it spools (the third piece just written), a plain re-run starts
    // afresh, removes the spool file left behind and writes the same series.
    let again = s.path().join("again");
    let child = paused_run(&spec, &again, &["--threads", "2"], "spooled:3");
    let ckpt = checkpoint_of(&again);
    let spooled: Vec<String> = std::fs::read_dir(&ckpt)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("series-"))
        .collect();
    assert_eq!(spooled, ["series-0.partial"]);
    kill(child);
    run_ok(&spec, &again, &[]);
    assert!(!ckpt.exists(), "checkpoint left behind");
    assert_eq!(series_of(&again).0, series);
}

#[test]
fn defect_08_check_s_memory_estimate_is_within_2x_of_the_peak() {
    // Many road realisations of long runs (profiles dominate) and many short runs (rows
    // dominate): the estimate must follow both.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    for (name, text) in [
        (
            "roads.yaml",
            "simulation: {dt_s: 0.001, duration_s: 100.0, warmup_s: 1.0}\n\
             models: [linear_passive]\n\
             roads:\n  - iso8608: {class: C, speed_mps: 20, replicates: 70}\n",
        ),
        (
            "rows.yaml",
            "simulation: {dt_s: 0.001, duration_s: 0.05, warmup_s: 0.0}\n\
             vehicle: {sprung_mass_kg: {start: 200, stop: 500, steps: 200}, \
             damping_n_s_per_m: {start: 500, stop: 3000, steps: 200}}\n\
             models: [linear_passive]\n\
             roads:\n  - step: {amplitude_m: 0.05}\n",
        ),
    ] {
        let spec = s.spec(name, text);
        let peak = peak_rss_at_publish(&spec, &s.path().join(format!("out-{name}")), "1");
        let estimate = check_memory_estimate(&spec, "1");
        assert!(
            estimate >= peak * 0.8 && estimate <= peak * 2.0,
            "{name}: sweep check says {:.0} MB, the run peaked at {:.0} MB",
            estimate / 1e6,
            peak / 1e6
        );
    }
}

#[test]
fn defect_14_check_estimates_the_results_size_and_the_time_within_2x() {
    // Today's check printed only a kernel-rate time (5x low on 1e7 short runs: the rows,
    // Parquet and the merge were not counted) and no size at all.
    let s = Scratch::new();
    let spec = s.spec(
        "grid.yaml",
        "simulation: {dt_s: 0.001, duration_s: 0.2, warmup_s: 0.0}\n\
         vehicle: {sprung_mass_kg: {start: 200, stop: 500, steps: 300}, \
         damping_n_s_per_m: {start: 500, stop: 3000, steps: 300}}\n\
         models: [linear_passive, linear_skyhook]\n\
         roads:\n  - step: {amplitude_m: 0.05}\n\
         record:\n  - {model: linear_skyhook}\n",
    );
    let o = sweep(["check", &spec.display().to_string(), "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let line = |prefix: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} in\n{text}"))
            .to_string()
    };
    let output = line("output: results about ");
    let results_estimate = bytes_figure(&output);
    let ts_estimate = bytes_figure(output.split("time series about ").nth(1).unwrap());
    let peak_disk = bytes_figure(output.split("; ").nth(1).unwrap());
    let seconds_estimate: f64 = {
        let t = line("estimated time: about ");
        let mut w = t.split(' ');
        let v: f64 = w.next().unwrap().parse().unwrap();
        v * if w.next() == Some("min") { 60.0 } else { 1.0 }
    };

    let out = s.path().join("out");
    let started = Instant::now();
    run_ok(&spec, &out, &["--threads", "1"]);
    let seconds = started.elapsed().as_secs_f64();
    let results = std::fs::metadata(out.join("results.parquet"))
        .unwrap()
        .len() as f64;
    let ts = std::fs::metadata(crate::util::timeseries_of(&out))
        .unwrap()
        .len() as f64;
    for (what, estimate, actual) in [
        ("results", results_estimate, results),
        ("time series", ts_estimate, ts),
    ] {
        assert!(
            estimate >= actual / 2.0 && estimate <= actual * 2.0,
            "{what}: check says {estimate:.0} bytes, the file has {actual:.0}\n{text}"
        );
    }
    // The merge holds the sealed parts and the merged files at once.
    assert!(
        peak_disk >= 1.5 * (results_estimate + ts_estimate),
        "{text}"
    );
    // Wall time on a shared test machine: 3x either way (the README records the 2x
    // figures measured on an idle one).
    assert!(
        seconds_estimate >= seconds / 3.0 && seconds_estimate <= seconds * 3.0,
        "check estimated {seconds_estimate} s, the run took {seconds:.1} s\n{text}"
    );
}

#[test]
fn defect_14_error_messages_never_send_escape_codes_to_the_terminal() {
    // Before: `Error: .../evil<ESC>[2J.yaml: cannot read the spec ...` cleared the screen.
    let s = Scratch::new();
    let missing = s.path().join("evil\u{1b}[2J.yaml");
    let o = sweep(["check", &missing.display().to_string()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(!e.contains('\u{1b}') && e.contains("\\u{1b}[2J"), "{e}");
    // A bad spec whose message quotes its line: the escape is shown, the line break kept.
    let bad = s.spec("bad.yaml", "models: [linear_passive]\nroads: [\u{1b}[2J]\n");
    let o = sweep(["check", &bad.display().to_string()]);
    assert!(!o.status.success());
    assert!(!stderr(&o).contains('\u{1b}'), "{}", stderr(&o));
}
