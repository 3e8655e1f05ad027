# The seed's two-chamber air spring (air2, docs: README "Models"): orifice diameter x total
# volume V0 (bag plus reservoir; the bag is A_e(0) h0 = 0.0114 m^3), on ISO 8608 class C at
# 20 m/s (4 replicates) and a 2 cm, 1.5 Hz sine, passive and skyhook. The orifice sets how
# much of the reservoir the bag feels: closed (0) it is the bag alone, wide it is the
# lumped `air` spring; between, it damps. docs/orifice/report.md reads the result:
#   sweep run sweeps/orifice.yaml --out out/orifice
#   sweep plot out/orifice heatmap --metric rms_acc_m_s2 --x orifice_diameter_m --y v0_m3 \
#       --filter model=air2_passive --filter road=iso8608
#   sweep plot out/orifice stiffness
name: orifice
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, seed: 1}
air_spring:
  orifice_diameter_m: [0, 0.002, 0.004, 0.006, 0.008, 0.01, 0.015, 0.02, 0.03, 0.04]
  v0_m3: [0.03, 0.05, 0.075, 0.095, 0.12, 0.15]
models: [air2_passive, air2_skyhook]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 4}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
