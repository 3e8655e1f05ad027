//! `QUARTER_SWEEP_BACKEND`'s words: what each asks for, and the errors' messages.

use quarter_sweep_model::{Backend, BackendError};

#[test]
fn auto_and_an_unset_value_ask_for_nothing() {
    for v in ["", "  ", "auto", "AUTO", " Auto "] {
        assert_eq!(Backend::parse_request(v), Ok(None), "{v:?}");
    }
}

#[test]
fn each_word_names_its_back_end_in_any_case() {
    for b in Backend::ALL {
        for v in [
            b.name().to_string(),
            b.name().to_uppercase(),
            format!(" {} ", b.name()),
        ] {
            match Backend::parse_request(&v) {
                Ok(got) => assert_eq!(got, Some(b), "{v:?}"),
                Err(BackendError::Unavailable { backend, runs }) => {
                    // Only a back end this CPU lacks, and the message says what it has.
                    assert_eq!(backend, b);
                    assert!(!b.available() && runs.contains(&"portable"), "{runs:?}");
                    let msg = BackendError::Unavailable { backend, runs }.to_string();
                    assert!(
                        msg.contains("does not run") && msg.contains("portable"),
                        "{msg}"
                    );
                }
                Err(e) => panic!("{v:?}: {e}"),
            }
        }
    }
    // The portable back end runs everywhere.
    assert_eq!(
        Backend::parse_request("portable"),
        Ok(Some(Backend::Portable))
    );
}

#[test]
fn another_word_is_an_error_listing_the_words() {
    for v in ["sse9", "avx-512", "avx512f", "fastest"] {
        let e = Backend::parse_request(v).expect_err(v);
        assert_eq!(
            e.to_string(),
            format!("QUARTER_SWEEP_BACKEND={v:?} is not a back end: use one of avx512, avx2, portable or auto")
        );
    }
}

#[test]
fn the_fastest_back_end_runs_here() {
    let fastest = Backend::fastest();
    assert!(fastest.available());
    // Nothing this CPU runs is listed before it in `ALL`, fastest first.
    let first = Backend::ALL.into_iter().find(|b| b.available());
    assert_eq!(first, Some(fastest));
}
