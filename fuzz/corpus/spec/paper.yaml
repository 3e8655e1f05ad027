# The seed paper's study (Section 7): the four models with the seed's parameters on a
# step, a bump, a sine and a random class C road at 20 m/s. Time series are recorded for
# the deterministic roads and the first random-road replicate (seed Figures 3a, 4a, 5a-c).
name: paper
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, control: per_step, seed: 1}
vehicle: {sprung_mass_kg: 800, unsprung_mass_kg: 50, spring_stiffness_n_per_m: 23390,
          tire_stiffness_n_per_m: 100000, damping_n_s_per_m: 1200}
air_spring: {p0_pa: 0.7e6, pa_pa: 0.1e6, v0_m3: 0.095, polytropic_n: 1.381, h0_m: 0.252}
skyhook: {zeta_sky: 0.4, c_min_n_s_per_m: 0, c_max_n_s_per_m: 10000}
models: [linear_passive, linear_skyhook, air_passive, air_skyhook]
roads:
  - step: {amplitude_m: 0.05}
  - bump: {height_m: 0.05, length_m: 1.0, speed_mps: 10, t0_s: 1.0}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
  - iso8608: {class: C, speed_mps: 20, replicates: 8}
record:
  - {road: step}
  - {road: bump}
  - {road: sine}
  - {road: iso8608, replicate: 0}
