//! Expansion of a checked spec into groups of runs and batches.
//!
//! # Expansion order (documented contract; `run_id` follows it)
//!
//! 1. road realisations in spec order: each `roads` entry in turn, and inside an entry
//!    its keys in the order of the spec reference with the last fastest, then (for
//!    `iso8608`) class, speed, cut-off and replicate;
//! 2. models in the order of the spec's `models` list;
//! 3. the design's points (`sample_id`, for designs other than the grid), then
//! 4. the car-parameter axes that apply to the model, in the registry's order
//!    ([`quarter_sweep_model::Param::ALL`]: `vehicle`, then `air_spring`, then `control`,
//!    as the README's spec table lists them), the last axis fastest (sampled parameters
//!    are not axes: the design sets them).
//!
//! `run_id` is the position in that order, from 0, so it is stable for a spec. A *group*
//! is one model on one road realisation; batches are slices of a group, so each batch
//! generates its road once and shares it between its cars. Runs are decoded from their
//! index on demand: the plan's memory does not grow with the number of runs.

use crate::spec::{RoadCase, Spec};
use quarter_sweep_model::{CarParams, ModelKind};

/// Step points of recorded runs held in memory per batch, at most: 1,048,576 points,
/// 117 MB of samples while the batch is simulated. A run holds at most
/// [`RECORD_PIECE_POINTS`] of them (a longer one streams the rest to disk), so a batch
/// of long recorded runs has 16 cars.
pub const RECORD_BATCH_POINTS: u64 = 1 << 20;

/// Step points of a recorded run held in memory, at most (65,536, 7.3 MB of samples): a
/// longer run streams its time series to disk in pieces of this many points, one row
/// group of the time-series file each.
pub const RECORD_PIECE_POINTS: u64 = 1 << 16;

/// One model on one road realisation.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The model.
    pub model: ModelKind,
    /// Index into [`Spec::road_cases`].
    pub case: usize,
    /// Indices into [`Spec::axes`] of the axes that multiply this model.
    pub axes: Vec<usize>,
    /// `run_id` of the first run.
    pub first_run_id: u64,
    /// Number of runs.
    pub runs: u64,
    /// Whether a `record` filter matches this group.
    pub record: bool,
}

/// A slice of a group simulated together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Batch {
    /// Index into [`Plan::groups`].
    pub group: usize,
    /// First run within the group.
    pub start: u64,
    /// Number of runs.
    pub len: u64,
}

/// Where a swept output column takes its value from.
#[derive(Clone, Debug, PartialEq)]
enum ColumnSource {
    Axis(usize),
    Road(&'static str),
}

/// The expanded sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The spec.
    pub spec: Spec,
    /// Groups in run order.
    pub groups: Vec<Group>,
    /// Names of the swept-parameter columns.
    pub param_columns: Vec<String>,
    sources: Vec<ColumnSource>,
}

impl Plan {
    /// Expands a spec.
    pub fn new(spec: Spec) -> Self {
        let mut groups = Vec::new();
        let mut next = 0u64;
        for (case_idx, case) in spec.road_cases.iter().enumerate() {
            for &model in &spec.models {
                let axes: Vec<usize> = (0..spec.axes.len())
                    .filter(|&i| spec.axes[i].multiplies(model))
                    .collect();
                let runs: u64 = axes
                    .iter()
                    .map(|&i| spec.axes[i].values.len() as u64)
                    .product::<u64>()
                    * spec.design_points();
                let record = spec.record.iter().any(|f| f.matches(model, case));
                groups.push(Group {
                    model,
                    case: case_idx,
                    axes,
                    first_run_id: next,
                    runs,
                    record,
                });
                next += runs;
            }
        }
        let mut param_columns = Vec::new();
        let mut sources = Vec::new();
        for (i, axis) in spec.axes.iter().enumerate() {
            let used = spec.models.iter().any(|m| axis.applies_to(*m));
            if used && axis.values.len() > 1 {
                param_columns.push(axis.key().to_string());
                sources.push(ColumnSource::Axis(i));
            }
        }
        let mut road_keys: Vec<&'static str> = Vec::new();
        for case in &spec.road_cases {
            for (k, _) in &case.params {
                if !road_keys.contains(k) {
                    road_keys.push(k);
                }
            }
        }
        for key in road_keys {
            let mut distinct: Vec<f64> = Vec::new();
            for case in &spec.road_cases {
                for (k, v) in &case.params {
                    if *k == key && !distinct.contains(v) {
                        distinct.push(*v);
                    }
                }
            }
            if distinct.len() > 1 && !param_columns.iter().any(|c| c == key) {
                param_columns.push(key.to_string());
                sources.push(ColumnSource::Road(key));
            }
        }
        Plan {
            spec,
            groups,
            param_columns,
            sources,
        }
    }

    /// Total runs.
    pub fn total_runs(&self) -> u64 {
        self.groups.iter().map(|g| g.runs).sum()
    }

    /// Total car-steps (runs x steps).
    pub fn total_car_steps(&self) -> u128 {
        u128::from(self.total_runs()) * self.spec.simulation.n_steps as u128
    }

    /// The road realisation of a group.
    pub fn case(&self, group: &Group) -> &RoadCase {
        &self.spec.road_cases[group.case]
    }

    /// Splits every group into batches of at most `batch_size` runs (and, for recorded
    /// runs, at most [`RECORD_BATCH_POINTS`] step points), in run order.
    pub fn batches(&self, batch_size: u64) -> Vec<Batch> {
        self.batches_in(0..self.total_runs(), batch_size)
    }

    /// The batches of the runs whose `run_id` is in `runs`, in run order.
    pub fn batches_in(&self, runs: std::ops::Range<u64>, batch_size: u64) -> Vec<Batch> {
        let mut out = Vec::new();
        let points_per_run = self.spec.simulation.n_steps as u64 + 1;
        for (g, group) in self.groups.iter().enumerate() {
            // A recorded batch holds its runs' samples (112 bytes a point), a piece at
            // most of each.
            let size = if group.record {
                batch_size.min(RECORD_BATCH_POINTS / points_per_run.min(RECORD_PIECE_POINTS))
            } else {
                batch_size
            }
            .max(1);
            let lo = runs.start.max(group.first_run_id) - group.first_run_id;
            let hi = runs.end.min(group.first_run_id + group.runs);
            let hi = hi.saturating_sub(group.first_run_id);
            let mut start = lo;
            while start < hi {
                let len = size.min(hi - start);
                out.push(Batch {
                    group: g,
                    start,
                    len,
                });
                start += len;
            }
        }
        out
    }

    /// Relative cost of one run step of a group (the spring law's measured cost).
    fn step_cost(group: &Group) -> u128 {
        u128::from(group.model.step_cost())
    }

    /// The `run_id`s of shard `k` of `n` (0-based `k`): consecutive runs whose estimated
    /// cost is as close as possible to `1/n` of the whole; the `n` ranges partition the
    /// plan and depend only on the spec and `n`.
    pub fn shard_runs(&self, k: u64, n: u64) -> std::ops::Range<u64> {
        assert!(n >= 1 && k < n, "shard {k} of {n}");
        let total: u128 = self
            .groups
            .iter()
            .map(|g| u128::from(g.runs) * Self::step_cost(g))
            .sum();
        // First run whose cost before it reaches `target`.
        let boundary = |target: u128| -> u64 {
            let mut before = 0u128;
            for g in &self.groups {
                let c = Self::step_cost(g);
                let group_cost = u128::from(g.runs) * c;
                if before + group_cost >= target {
                    let inside = (target - before).div_ceil(c);
                    return g.first_run_id + inside as u64;
                }
                before += group_cost;
            }
            self.total_runs()
        };
        let at = |i: u64| {
            if i == n {
                self.total_runs()
            } else {
                boundary(total * u128::from(i) / u128::from(n))
            }
        };
        at(k)..at(k + 1)
    }

    /// The design point of run `index` within `group`: `None` for the grid.
    pub fn sample_id(&self, group: &Group, index: u64) -> Option<u64> {
        let points = self.spec.design_points();
        self.spec
            .design
            .as_ref()
            .map(|_| index / (group.runs / points))
    }

    /// The car of run `index` within `group` (the design point slowest, then
    /// mixed-radix decoding of the axes, last axis fastest).
    pub fn car(&self, group: &Group, index: u64) -> CarParams {
        let mut car = crate::spec::first_car(&self.spec.axes);
        let per_point = group.runs / self.spec.design_points();
        let mut rest = index % per_point;
        if let Some(d) = &self.spec.design {
            let sample = index / per_point;
            for (j, p) in d.params.iter().enumerate() {
                car[*p] = d.design.value(sample, j);
            }
        }
        for &a in group.axes.iter().rev() {
            let axis = &self.spec.axes[a];
            let n = axis.values.len() as u64;
            car[axis.param] = axis.values[(rest % n) as usize];
            rest /= n;
        }
        car
    }

    /// Values of the swept columns for a run of `group` with parameters `car`.
    pub fn param_values(&self, group: &Group, car: &CarParams) -> Vec<Option<f64>> {
        let case = self.case(group);
        self.sources
            .iter()
            .map(|s| match s {
                ColumnSource::Axis(i) => {
                    let axis = &self.spec.axes[*i];
                    axis.applies_to(group.model).then(|| car[axis.param])
                }
                ColumnSource::Road(key) => {
                    case.params.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
                }
            })
            .collect()
    }
}
