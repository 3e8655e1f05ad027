//! The `sweep` command-line tool.
fn main() {}
