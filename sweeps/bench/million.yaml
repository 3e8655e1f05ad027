# 1,000,000 runs: a 1000 x 1000 grid of linear_passive cars, 0.1 s each on a sine road.
name: million
simulation: {dt_s: 0.001, duration_s: 0.1, warmup_s: 0.0}
vehicle: {damping_n_s_per_m: {start: 500, stop: 3000, steps: 1000}, spring_stiffness_n_per_m: {start: 15000, stop: 35000, steps: 1000}}
models: [linear_passive]
roads:
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
