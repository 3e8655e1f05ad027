# Tiny sweep for CI: every model, every road kind, a few seconds of simulated time.
name: smoke
simulation: {dt_s: 0.001, duration_s: 3.0, warmup_s: 0.5, control: per_step, seed: 1}
air_spring: {p0_pa: [0.6e6, 0.8e6]}
skyhook: {zeta_sky: [0.3, 1.0]}
models: [linear_passive, linear_skyhook, air_passive, air_skyhook]
roads:
  - iso8608: {class: [C], speed_mps: 20, replicates: 2}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
  - step: {amplitude_m: 0.05}
  - bump: {height_m: 0.05, length_m: 1.0, speed_mps: 10}
record: [{model: air_skyhook, road: step}]
