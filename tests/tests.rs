//! End-to-end tests of the `sweep` binary.
