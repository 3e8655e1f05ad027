# The spec of the checkpoint fuzz target's seed part: 16 runs, parts of 3 runs.
simulation: {dt_s: 0.001, duration_s: 0.5, warmup_s: 0.1}
skyhook: {zeta_sky: {start: 0.1, stop: 0.4, steps: 4}}
models: [linear_skyhook, air_skyhook]
roads:
  - step: {amplitude_m: 0.05}
  - iso8608: {class: C, speed_mps: 20}
