//! The crate's tests in one binary, a module per topic: one link, each generic
//! instantiated once, and the topics' tests run side by side.

mod air2;
mod control_laws;
mod entry_points;
mod lanes;
mod tire_contact;
