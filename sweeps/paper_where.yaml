# Where would the seed's random-road and sine claims hold? The seed's four models on its
# class C road at 20 m/s (4 replicates) and its 1.5 Hz sine, over the air spring's V0, P0
# and n and the skyhook's c_min and zeta_sky (the linear car keeps the seed's k_s, c_s):
#   sweep run sweeps/paper_where.yaml --out out/paper_where
#   sweep report out/paper_where --claims docs/paper/claims.yaml
# The claims table then judges each claim at the seed's point (claims.yaml `seed_point`)
# and a "Where the claims hold" section scans every configuration.
name: paper_where
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, control: per_step, seed: 1}
air_spring: {v0_m3: [0.03, 0.045, 0.065, 0.095, 0.14, 0.2, 0.3],
             p0_pa: [0.4e6, 0.55e6, 0.7e6, 0.85e6], polytropic_n: [1.0, 1.381]}
control: {zeta_sky: [0.2, 0.4, 0.8], c_min_n_s_per_m: [0, 500], c_max_n_s_per_m: 10000}
models: [linear_passive, linear_skyhook, air_passive, air_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 4}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
