# Air-spring pressure P0 x skyhook damping ratio zeta_sky for the air_skyhook quarter car
# on an ISO 8608 class C road at 20 m/s, with linear_passive and air_passive baselines.
# 11 pressures x 10 ratios x 8 road replicates, 20 s each: 976 runs, 1.95e7 car-steps.
name: pressure_vs_zeta
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, control: per_step, seed: 1}
vehicle: {sprung_mass_kg: 800, unsprung_mass_kg: 50, spring_stiffness_n_per_m: 23390,
          tire_stiffness_n_per_m: 100000, damping_n_s_per_m: 1200}
air_spring: {p0_pa: {start: 0.4e6, stop: 0.9e6, steps: 11}, pa_pa: 0.1e6, v0_m3: 0.095,
             polytropic_n: 1.381, h0_m: 0.252}
skyhook: {zeta_sky: {start: 0.1, stop: 1.0, steps: 10}, c_min_n_s_per_m: 0, c_max_n_s_per_m: 10000}
models: [linear_passive, air_passive, air_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 8}
