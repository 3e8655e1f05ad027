//! The output schema's column names, in one place: the writer (`quarter-sweep-analysis`)
//! builds the tables from them and the reader (`quarter-sweep-report`) looks them up by
//! them. Swept parameters are named by their spec keys (the parameter registry).

/// Run identifier (u64).
pub const RUN_ID: &str = "run_id";
/// Model name `SPRING_DAMPER`.
pub const MODEL: &str = "model";
/// Spring name.
pub const SPRING: &str = "spring";
/// Damper name.
pub const DAMPER: &str = "damper";
/// Road kind.
pub const ROAD: &str = "road";
/// ISO 8608 class letter.
pub const ROAD_CLASS: &str = "road_class";
/// Vehicle speed, m/s.
pub const SPEED_MPS: &str = "speed_mps";
/// Random-road replicate.
pub const REPLICATE: &str = "replicate";
/// Index of a run's design point (designs other than the grid, and `sweep evaluate`).
pub const SAMPLE_ID: &str = "sample_id";
/// Run health.
pub const STATUS: &str = "status";
/// The `status` of a healthy run.
pub const STATUS_OK: &str = "ok";
/// RMS sprung-mass acceleration, m/s^2.
pub const RMS_ACC_M_S2: &str = "rms_acc_m_s2";
/// RMS sprung-mass displacement, m.
pub const RMS_DISP_M: &str = "rms_disp_m";
/// RMS dynamic tire force, N.
pub const RMS_TIRE_FORCE_N: &str = "rms_tire_force_n";
/// Peak |a_s|, m/s^2.
pub const PEAK_ACC_M_S2: &str = "peak_acc_m_s2";
/// RMS suspension travel, m.
pub const RMS_TRAVEL_M: &str = "rms_travel_m";
/// Max |suspension travel|, m.
pub const MAX_TRAVEL_M: &str = "max_travel_m";
/// Step: time to 50 %, s.
pub const DELAY_TIME_S: &str = "delay_time_s";
/// Step: first crossing of 100 %, s.
pub const RISE_TIME_S: &str = "rise_time_s";
/// Step: 10 % to 90 %, s.
pub const RISE_TIME_10_90_S: &str = "rise_time_10_90_s";
/// Step: time of the maximum, s.
pub const PEAK_TIME_S: &str = "peak_time_s";
/// Step: overshoot, %.
pub const OVERSHOOT_PCT: &str = "overshoot_pct";
/// Step: 2 % settling time, s.
pub const SETTLING_TIME_S: &str = "settling_time_s";
/// ISO 2631-1 Wk-weighted RMS acceleration, m/s^2.
pub const RMS_ACC_WK_M_S2: &str = "rms_acc_wk_m_s2";
/// Vibration dose value, m/s^1.75.
pub const VDV_M_S1_75: &str = "vdv_m_s1_75";
/// ISO 2631-1 Annex C comfort label.
pub const COMFORT_CLASS: &str = "comfort_class";
/// Dynamic load coefficient.
pub const DLC: &str = "dlc";
/// Smallest contact force, N.
pub const MIN_CONTACT_FORCE_N: &str = "min_contact_force_n";
/// Share of the window without contact.
pub const AIRBORNE_FRACTION: &str = "airborne_fraction";
/// Contact-to-air transitions (u32).
pub const LIFT_OFFS: &str = "lift_offs";

/// The f64 metric columns after `status`, in schema order.
pub const METRICS: [&str; 14] = [
    RMS_ACC_M_S2,
    RMS_DISP_M,
    RMS_TIRE_FORCE_N,
    PEAK_ACC_M_S2,
    RMS_TRAVEL_M,
    MAX_TRAVEL_M,
    DELAY_TIME_S,
    RISE_TIME_S,
    RISE_TIME_10_90_S,
    PEAK_TIME_S,
    OVERSHOOT_PCT,
    SETTLING_TIME_S,
    RMS_ACC_WK_M_S2,
    VDV_M_S1_75,
];

/// The f64 road-holding columns after `comfort_class` (`lift_offs`, u32, follows).
pub const ROAD_HOLDING: [&str; 3] = [DLC, MIN_CONTACT_FORCE_N, AIRBORNE_FRACTION];

/// Time series: time, s.
pub const T_S: &str = "t_s";
/// Time series: sprung-mass displacement, m.
pub const X_S_M: &str = "x_s_m";
/// Time series: unsprung-mass displacement, m.
pub const X_U_M: &str = "x_u_m";
/// Time series: sprung-mass velocity, m/s.
pub const V_S_M_S: &str = "v_s_m_s";
/// Time series: unsprung-mass velocity, m/s.
pub const V_U_M_S: &str = "v_u_m_s";
/// Time series: sprung-mass acceleration, m/s^2.
pub const A_S_M_S2: &str = "a_s_m_s2";
/// Time series: road height, m.
pub const Z_M: &str = "z_m";
/// Time series: dynamic tire force, N.
pub const TIRE_FORCE_N: &str = "tire_force_n";
/// Time series: skyhook valve state (bool).
pub const VALVE_ON: &str = "valve_on";
/// Time series: contact force `W - F_t`, N.
pub const CONTACT_FORCE_N: &str = "contact_force_n";

/// The time series' f64 columns between `run_id` and `valve_on`, in schema order.
pub const SERIES: [&str; 8] = [
    T_S,
    X_S_M,
    X_U_M,
    V_S_M_S,
    V_U_M_S,
    A_S_M_S2,
    Z_M,
    TIRE_FORCE_N,
];
