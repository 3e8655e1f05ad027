# Control laws compared: every damper law on the seed car, linear and air spring, on ISO
# 8608 class C at 20 m/s (8 replicates), a 5 cm bump at 10 m/s and a 2 cm, 1.5 Hz sine,
# each law's gains on a small grid. The valve's clip is c_min 300 N s/m (the wheel hop
# stays damped while a valve is off) and c_max 2500 or 5000 N s/m. Compare comfort
# (rms_acc_m_s2, rms_acc_wk_m_s2) against road holding (dlc) per law:
#   sweep plot out/control_laws pareto --x rms_acc_m_s2 --y dlc --by damper --filter road=iso8608
name: control_laws
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, seed: 1}
control:
  zeta_sky: [0.2, 0.4, 0.8]
  zeta_gnd: [0.4, 0.8, 1.5]
  hybrid_alpha: [0.25, 0.5, 0.75]
  sh_add_crossover_hz: [1.0, 2.0, 4.0]
  lqr_q_travel: [1.0e2, 1.0e3, 1.0e4]
  lqr_q_tire: [0, 1.0e4, 1.0e5]
  c_min_n_s_per_m: 300
  c_max_n_s_per_m: [2500, 5000]
# The two seed springs with every damper law (`models: all` would add air2's eight).
models: [linear_passive, linear_skyhook, linear_skyhook_onoff, linear_groundhook, linear_hybrid, linear_add, linear_sh_add, linear_lqr, air_passive, air_skyhook, air_skyhook_onoff, air_groundhook, air_hybrid, air_add, air_sh_add, air_lqr]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 8}
  - bump: {height_m: 0.05, length_m: 1.0, speed_mps: 10}
  - sine: {amplitude_m: 0.02, frequency_hz: 1.5}
