# Performance workload (README, Performance): 4096 linear_skyhook cars, a 64 x 64 spring
# stiffness x zeta_sky grid (P0 does not apply to a linear spring), dt = 1 ms, 10,000 steps
# on a sine road.
name: bench_linear_skyhook
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}
vehicle: {spring_stiffness_n_per_m: {start: 15000, stop: 35000, steps: 64}}
skyhook: {zeta_sky: {start: 0.1, stop: 1.0, steps: 64}}
models: [linear_skyhook]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
