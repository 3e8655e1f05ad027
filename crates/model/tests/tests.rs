//! The crate's tests in one binary, a module per topic: one link, each generic
//! instantiated once, and the topics' tests run side by side.

mod air2;
mod air_spring;
mod backend;
mod fastmath;
mod lqr;
mod registry;
mod road_psd;
