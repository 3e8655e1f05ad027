//! The crate's tests in one binary, a module per topic: one link, each generic
//! instantiated once, and the topics' tests run side by side.

mod claims;
mod claims_where;
mod decimate;
mod labels;
