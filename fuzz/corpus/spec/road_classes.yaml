# ISO 8608 classes A-E x speeds for the four seed models. Rough roads at speed push the
# air spring out of its valid stroke: those runs are flagged in the status column.
name: road_classes
simulation: {dt_s: 0.001, duration_s: 20.0, warmup_s: 2.0, seed: 1}
models: [linear_passive, linear_skyhook, air_passive, air_skyhook]
roads:
  - iso8608: {class: [A, B, C, D, E], speed_mps: [10, 20, 30], replicates: 4}
