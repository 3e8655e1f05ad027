# Which parameters matter for comfort and road holding of air_skyhook on a class C road at
# 20 m/s? A Saltelli design (N = 4096 base points, 7 parameters: 36,864 runs) for Sobol'
# indices:
#   sweep run sweeps/sensitivity.yaml --out out/sensitivity
#   sweep sensitivity out/sensitivity --metric rms_acc_wk_m_s2 --metric dlc --metric rms_travel_m
#   sweep plot out/sensitivity sensitivity --out sensitivity.png
# The committed result is docs/sensitivity/report.md.
name: sensitivity
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, control: per_step, seed: 1}
models: [air_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 1}
design:
  kind: saltelli
  samples: 4096
  seed: 2026
  parameters:
    vehicle.sprung_mass_kg: {min: 600, max: 1000}
    air_spring.p0_pa: {min: 0.5e6, max: 0.9e6}
    air_spring.v0_m3: {min: 0.05, max: 0.15, scale: log}
    air_spring.polytropic_n: {min: 1.0, max: 1.4}
    control.zeta_sky: {min: 0.1, max: 1.0}
    control.c_min_n_s_per_m: {min: 0, max: 1500}
    control.c_max_n_s_per_m: {min: 3000, max: 15000}
