//! The same spec gives bit-identical results whatever the thread count or batch size.

use crate::end_to_end::SMALL;
use crate::util::{concat, read_parquet, run_ok, Scratch};

#[test]
fn threads_and_batch_sizes_give_identical_results() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let reference_dir = s.path().join("t1");
    run_ok(&spec, &reference_dir, &["--threads", "1"]);
    let reference = concat(&read_parquet(&reference_dir.join("results.parquet")).0);
    let series = concat(&read_parquet(&reference_dir.join("timeseries.parquet")).0);
    for (threads, batch) in [("2", "64"), ("8", "64"), ("2", "1"), ("8", "5")] {
        let dir = s.path().join(format!("t{threads}-b{batch}"));
        run_ok(&spec, &dir, &["--threads", threads, "--batch-size", batch]);
        let got = concat(&read_parquet(&dir.join("results.parquet")).0);
        assert_eq!(got, reference, "threads {threads}, batch size {batch}");
        let got_series = concat(&read_parquet(&dir.join("timeseries.parquet")).0);
        assert_eq!(
            got_series, series,
            "time series, threads {threads}, batch size {batch}"
        );
    }
}
