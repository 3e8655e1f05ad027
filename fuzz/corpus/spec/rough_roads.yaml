# Where the seed's two-way tire misleads: ISO 8608 classes C-F at 10-40 m/s, each run
# with the unilateral tire (it only pushes; the wheel can leave the road) and with the
# bilateral one (the seed's spring that can pull the wheel down). Compare dlc,
# min_contact_force_n, airborne_fraction and rms_acc_m_s2 between the two `contact`
# values. Rough roads push the air spring out of its stroke: those runs are flagged
# stroke_exceeded (`sweep check` warns which).
name: rough_roads
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, seed: 1}
models: [linear_passive, linear_skyhook, air_passive]
tire: {contact: [unilateral, bilateral]}
roads:
  - iso8608: {class: [C, D, E, F], speed_mps: [10, 20, 30, 40], replicates: 4}
