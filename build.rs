//! Nothing to build: this script exists so that `[build-dependencies]` in Cargo.toml can
//! give the host's `syn` the features the Python package's pyo3 macros switch on. Then
//! `cargo run --release` and `cargo test --release --workspace` share every compiled
//! crate instead of building the proc macros, and all that derives with them, twice.
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
}
