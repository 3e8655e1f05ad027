//! End-to-end tests of the `sweep` binary, grouped by topic.

mod util;

mod bad_input;
mod claims;
mod designs;
mod determinism;
mod end_to_end;
mod golden;
mod hostile;
mod plots;
mod resume;
