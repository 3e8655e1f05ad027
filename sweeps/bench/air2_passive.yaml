# Performance workload (README, Performance): sweeps/bench/air_passive.yaml with the
# two-chamber spring, its orifice at the default 10 mm: 4096 air2_passive cars, a 64 x 64
# P0 x damping grid, dt = 1 ms, 10,000 steps on a sine road.
name: bench_air2_passive
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}
vehicle: {damping_n_s_per_m: {start: 800, stop: 3000, steps: 64}}
air_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 64}}
models: [air2_passive]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
