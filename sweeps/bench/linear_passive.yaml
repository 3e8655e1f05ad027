# Performance workload (README, Performance): 4096 linear_passive cars (P0 and zeta_sky do
# not apply to it, so the grid is 64 damping x 64 spring stiffness values), dt = 1 ms,
# 10,000 steps on a sine road.
name: bench_linear_passive
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}
vehicle: {damping_n_s_per_m: {start: 800, stop: 3000, steps: 64},
          spring_stiffness_n_per_m: {start: 15000, stop: 35000, steps: 64}}
models: [linear_passive]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
