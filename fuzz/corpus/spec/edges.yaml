# Edge values the parser must reject with an error, never a panic.
name: edges
simulation: {dt_s: 1e-6, duration_s: 1e-3, warmup_s: 0, control: per_stage, seed: 18446744073709551615}
vehicle: {sprung_mass_kg: {start: 1e-300, stop: 1e300, steps: 3}, damping_n_s_per_m: [0, .inf, .nan]}
air_spring: {p0_pa: {start: 0.9e6, stop: 0.4e6, steps: 1}, polytropic_n: [1, 1.67]}
skyhook: {zeta_sky: {start: 0, stop: 0, steps: 0}}
models: [air_skyhook, air_skyhook]
roads:
  - iso8608: {class: [A, H], speed_mps: [0, 1e9], replicates: 4294967296, cutoff_hz: -1}
  - bump: {height_m: -0.05, length_m: 0, speed_mps: 10, t0_s: -1}
  - step: {}
record: [{model: nope, road: step, replicate: -1}]
