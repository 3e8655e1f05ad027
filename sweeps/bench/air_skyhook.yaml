# Performance workload (README, Performance): 4096 air_skyhook cars, a 64 x 64 P0 x zeta_sky
# grid, dt = 1 ms, 10,000 steps on a sine road.
name: bench_air_skyhook
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 1.0}
air_spring: {p0_pa: {start: 0.5e6, stop: 0.9e6, steps: 64}}
skyhook: {zeta_sky: {start: 0.1, stop: 1.0, steps: 64}}
models: [air_skyhook]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
