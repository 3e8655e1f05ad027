//! The crate's tests in one binary, a module per topic: one link, each generic
//! instantiated once, and the topics' tests run side by side.

mod comfort;
mod kernel_agreement;
mod linear_reference;
mod lqr;
mod parquet_roundtrip;
mod skyhook;
