# Performance workload (README, Performance): 4096 air_passive cars, a 64 x 64 P0 x damping
# grid (zeta_sky does not apply to a passive damper), dt = 1 ms, 10,000 steps on a sine road.
name: bench_air_passive
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}
vehicle: {damping_n_s_per_m: {start: 800, stop: 3000, steps: 64}}
air_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 64}}
models: [air_passive]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
