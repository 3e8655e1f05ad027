//! What the kernel hands out: samples of one lane or of a chunk, the observers that
//! receive them, and each lane's outcome.
//!
//! A chunk is [`LANES`] cars stepped together. The kernel calls a [`ChunkObserver`] at
//! every step point with a [`WideSample`] in registers; [`PerLane`] adapts per-lane
//! [`Observer`]s (such as a [`Recorder`]) to it.

use crate::simd::Wide;
pub use crate::simd::{Lanes, LANES};

/// One step point of a chunk as plain arrays (see [`WideSample::to_arrays`]).
#[derive(Clone, Copy, Debug)]
pub struct ChunkSample {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: Lanes,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: Lanes,
    /// Unsprung-mass displacement, m.
    pub x_u_m: Lanes,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: Lanes,
    /// Sprung-mass acceleration, m/s^2.
    pub a_s_m_s2: Lanes,
    /// Road height, m (shared).
    pub z_m: f64,
    /// Dynamic tire force, N.
    pub tire_force_n: Lanes,
    /// Contact force of the road on the tire `W - F_t`, N.
    pub contact_force_n: Lanes,
    /// Static tire load `W`, N.
    pub static_load_n: Lanes,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: Lanes,
    /// Skyhook valve state.
    pub valve_on: [bool; LANES],
    /// Lanes still healthy (a dead lane's values are meaningless).
    pub alive: [bool; LANES],
}

/// One step point of a chunk in the kernel's registers, handed to a [`ChunkObserver`].
#[derive(Clone, Copy, Debug)]
pub struct WideSample<W: Wide> {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: W::V,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: W::V,
    /// Unsprung-mass displacement, m.
    pub x_u_m: W::V,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: W::V,
    /// Sprung-mass acceleration, m/s^2.
    pub a_s_m_s2: W::V,
    /// Road height, m (shared).
    pub z_m: f64,
    /// Dynamic tire force, N.
    pub tire_force_n: W::V,
    /// Contact force of the road on the tire `W - F_t`, N (zero while airborne).
    pub contact_force_n: W::V,
    /// Static tire load `W = (m_s + m_u) g`, N.
    pub static_load_n: W::V,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: W::V,
    /// Skyhook valve state.
    pub valve_on: W::M,
    /// Lanes still healthy (a dead lane's values are meaningless).
    pub alive: W::M,
    /// Whether every lane is alive (the common case, to skip per-lane checks).
    pub all_alive: bool,
}

impl<W: Wide> WideSample<W> {
    /// The sample as plain arrays.
    #[inline(always)]
    pub fn to_arrays(&self, w: W) -> ChunkSample {
        ChunkSample {
            step: self.step,
            t_s: self.t_s,
            x_s_m: w.store(self.x_s_m),
            v_s_m_s: w.store(self.v_s_m_s),
            x_u_m: w.store(self.x_u_m),
            v_u_m_s: w.store(self.v_u_m_s),
            a_s_m_s2: w.store(self.a_s_m_s2),
            z_m: self.z_m,
            tire_force_n: w.store(self.tire_force_n),
            contact_force_n: w.store(self.contact_force_n),
            static_load_n: w.store(self.static_load_n),
            travel_m: w.store(self.travel_m),
            valve_on: w.bools(self.valve_on),
            alive: w.bools(self.alive),
        }
    }
}

/// Receives every step point of a chunk, `k = 0..=n_steps`, in order.
///
/// What changes at every step (sums, filter states) can live in [`Self::Regs`], which the
/// kernel keeps beside its own state for the whole time loop, where the compiler can hold
/// it in registers: [`Self::load`] gives it at the start, [`Self::store`] takes it back at
/// the end. Observers without such state use `()`.
pub trait ChunkObserver {
    /// The per-step state kept in the kernel's time loop.
    type Regs<W: Wide>: Copy;
    /// The state at the start of the time loop.
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W>;
    /// Called once per step point, inside the kernel's time loop: keep it
    /// `#[inline(always)]` and branch-free per lane for speed.
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>);
    /// Takes the state back at the end of the time loop.
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>);
}

impl<A: ChunkObserver, B: ChunkObserver> ChunkObserver for (A, B) {
    type Regs<W: Wide> = (A::Regs<W>, B::Regs<W>);
    #[inline(always)]
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W> {
        (self.0.load(w), self.1.load(w))
    }
    #[inline(always)]
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>) {
        self.0.observe_chunk(w, &mut regs.0, sample);
        self.1.observe_chunk(w, &mut regs.1, sample);
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>) {
        self.0.store(w, regs.0);
        self.1.store(w, regs.1);
    }
}

impl<O: ChunkObserver> ChunkObserver for Option<O> {
    type Regs<W: Wide> = Option<O::Regs<W>>;
    #[inline(always)]
    fn load<W: Wide>(&mut self, w: W) -> Self::Regs<W> {
        self.as_mut().map(|o| o.load(w))
    }
    #[inline(always)]
    fn observe_chunk<W: Wide>(&mut self, w: W, regs: &mut Self::Regs<W>, sample: &WideSample<W>) {
        if let (Some(o), Some(r)) = (self.as_mut(), regs.as_mut()) {
            o.observe_chunk(w, r, sample);
        }
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, w: W, regs: Self::Regs<W>) {
        if let (Some(o), Some(r)) = (self.as_mut(), regs) {
            o.store(w, r);
        }
    }
}

/// Adapts one per-lane [`crate::Observer`] per lane to a chunk (alive lanes only).
#[derive(Clone, Debug, Default)]
pub struct PerLane<O>(pub Vec<O>);

impl<O: crate::Observer> ChunkObserver for PerLane<O> {
    type Regs<W: Wide> = ();
    #[inline(always)]
    fn load<W: Wide>(&mut self, _w: W) {}
    #[inline]
    fn observe_chunk<W: Wide>(&mut self, w: W, _regs: &mut (), s: &WideSample<W>) {
        let s = s.to_arrays(w);
        for (i, o) in self.0.iter_mut().enumerate() {
            if s.alive[i] {
                o.observe(&s.lane(i));
            }
        }
    }
    #[inline(always)]
    fn store<W: Wide>(&mut self, _w: W, _regs: ()) {}
}

impl ChunkSample {
    /// The sample of lane `i`.
    #[inline]
    pub fn lane(&self, i: usize) -> crate::Sample {
        crate::Sample {
            step: self.step,
            t_s: self.t_s,
            x_s_m: self.x_s_m[i],
            v_s_m_s: self.v_s_m_s[i],
            x_u_m: self.x_u_m[i],
            v_u_m_s: self.v_u_m_s[i],
            a_s_m_s2: self.a_s_m_s2[i],
            z_m: self.z_m,
            tire_force_n: self.tire_force_n[i],
            contact_force_n: self.contact_force_n[i],
            static_load_n: self.static_load_n[i],
            travel_m: self.travel_m[i],
            valve_on: self.valve_on[i],
        }
    }
}

/// One step point of one car, handed to an [`Observer`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Sample {
    /// Step index k (t = k dt).
    pub step: usize,
    /// Time, s.
    pub t_s: f64,
    /// Sprung-mass displacement, m.
    pub x_s_m: f64,
    /// Sprung-mass velocity, m/s.
    pub v_s_m_s: f64,
    /// Unsprung-mass displacement, m.
    pub x_u_m: f64,
    /// Unsprung-mass velocity, m/s.
    pub v_u_m_s: f64,
    /// Sprung-mass acceleration (the right-hand side at this state), m/s^2.
    pub a_s_m_s2: f64,
    /// Road height, m.
    pub z_m: f64,
    /// Dynamic tire force `min(k_u (x_u - z), W)` (unilateral) or `k_u (x_u - z)`, N.
    pub tire_force_n: f64,
    /// Contact force of the road on the tire `W - F_t`, N (zero while airborne).
    pub contact_force_n: f64,
    /// Static tire load `W = (m_s + m_u) g`, N.
    pub static_load_n: f64,
    /// Suspension travel `x_s - x_u`, m.
    pub travel_m: f64,
    /// Whether the skyhook valve is on (always false for a passive damper).
    pub valve_on: bool,
}

/// Receives every step point of one lane, `k = 0..=n_steps`, in order.
pub trait Observer {
    /// Called once per step point.
    fn observe(&mut self, sample: &Sample);
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    #[inline(always)]
    fn observe(&mut self, sample: &Sample) {
        self.0.observe(sample);
        self.1.observe(sample);
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    #[inline(always)]
    fn observe(&mut self, sample: &Sample) {
        (**self).observe(sample);
    }
}

impl<O: Observer> Observer for Option<O> {
    #[inline(always)]
    fn observe(&mut self, sample: &Sample) {
        if let Some(o) = self {
            o.observe(sample);
        }
    }
}

/// Stores every sample of a lane: the time series of a recorded run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder {
    /// A recorder with room for `n_steps + 1` samples, so it never reallocates in the loop.
    pub fn with_steps(n_steps: usize) -> Self {
        Self {
            samples: Vec::with_capacity(n_steps + 1),
        }
    }
}

impl Observer for Recorder {
    #[inline]
    fn observe(&mut self, sample: &Sample) {
        self.samples.push(*sample);
    }
}

/// Health of a lane at the end of its run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneStatus {
    /// Ran to the end inside the model's validity.
    Ok,
    /// The air spring's deformation left its valid stroke (`k_air <= 0`) or `V <= 0`.
    StrokeExceeded,
    /// The state became non-finite.
    Diverged,
    /// A spring's own state left its physical range: for `air2`, the bag's air mass left
    /// `(0, M)` (a chamber emptied, or the mass went non-finite), the orifice's flow
    /// unstable.
    FlowUnstable,
}

/// Runs per status, indexed by [`LaneStatus::index`].
pub type StatusCounts = [u64; LaneStatus::COUNT];

impl LaneStatus {
    /// Every status, in the order of the `status` dictionary and of [`StatusCounts`].
    pub const ALL: [Self; 4] = [
        Self::Ok,
        Self::StrokeExceeded,
        Self::Diverged,
        Self::FlowUnstable,
    ];
    /// Number of statuses.
    pub const COUNT: usize = Self::ALL.len();

    /// `ok`, `stroke_exceeded`, `diverged` or `flow_unstable`, as in the `status` column.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::StrokeExceeded => "stroke_exceeded",
            Self::Diverged => "diverged",
            Self::FlowUnstable => "flow_unstable",
        }
    }

    /// Its position in [`LaneStatus::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the metrics of the lane are meaningful.
    pub fn is_ok(self) -> bool {
        self == Self::Ok
    }
}

/// The outcome of one lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneOutcome {
    /// Health.
    pub status: LaneStatus,
    /// Last step point that was observed (`n_steps` when the lane ran to the end).
    pub last_step: usize,
}
