# The seed's quantitative and ordering claims, checked by `sweep report DIR --claims FILE`.
# Data only: the report code knows no seed numbers. Keys: claim, quote, section, kind
# (value | reduction | lower | best), metric, road (a road label or a list), and per kind:
#   value:     model, seed_value, seed_unit, to_seed_unit (ours x this is in the seed's
#              unit), tolerance_pct (relative), reading {factor, assumes} (another reading
#              of the seed's number: seed_value x factor in our unit)
#   reduction: model, baseline, seed_value (%), tolerance_points: 100 (baseline - model) / baseline
#   lower:     pairs [[a, b], ...]: a's metric below b's on every road
#   best:      models: the lowest metric on every road is one of them
# and an optional reason, shown where ours differs.
# Regenerate docs/paper/report.md:
#   sweep run sweeps/paper.yaml --out out/paper && sweep report out/paper --claims docs/paper/claims.yaml
# seed_point: the seed's values of the parameters sweeps/paper_where.yaml sweeps; there the
# claims table judges each claim at this point and "Where the claims hold" scans the rest.
seed_point: {v0_m3: 0.095, p0_pa: 700000, polytropic_n: 1.381, zeta_sky: 0.4, c_min_n_s_per_m: 0}
claims:
  - claim: t_d linear_passive
    quote: "The delay time (t_d) for the passive spring was 20.0 s, 21.3 s for the passive skyhook, 28.7 s for the air spring, and 28.9 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: delay_time_s
    road: step
    model: linear_passive
    seed_value: 20.0
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_d linear_skyhook
    quote: "The delay time (t_d) for the passive spring was 20.0 s, 21.3 s for the passive skyhook, 28.7 s for the air spring, and 28.9 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: delay_time_s
    road: step
    model: linear_skyhook
    seed_value: 21.3
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_d air_passive
    quote: "The delay time (t_d) for the passive spring was 20.0 s, 21.3 s for the passive skyhook, 28.7 s for the air spring, and 28.9 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: delay_time_s
    road: step
    model: air_passive
    seed_value: 28.7
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_d air_skyhook
    quote: "The delay time (t_d) for the passive spring was 20.0 s, 21.3 s for the passive skyhook, 28.7 s for the air spring, and 28.9 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: delay_time_s
    road: step
    model: air_skyhook
    seed_value: 28.9
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_r linear_passive
    quote: "For the rise time (t_r), the passive spring system recorded 31.8 s, the skyhook system 31.0 s, the air spring 39.5 s, and the air spring with skyhook 39.4 s"
    section: "7"
    kind: value
    metric: rise_time_s
    road: step
    model: linear_passive
    seed_value: 31.8
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_r linear_skyhook
    quote: "For the rise time (t_r), the passive spring system recorded 31.8 s, the skyhook system 31.0 s, the air spring 39.5 s, and the air spring with skyhook 39.4 s"
    section: "7"
    kind: value
    metric: rise_time_s
    road: step
    model: linear_skyhook
    seed_value: 31.0
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_r air_passive
    quote: "For the rise time (t_r), the passive spring system recorded 31.8 s, the skyhook system 31.0 s, the air spring 39.5 s, and the air spring with skyhook 39.4 s"
    section: "7"
    kind: value
    metric: rise_time_s
    road: step
    model: air_passive
    seed_value: 39.5
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_r air_skyhook
    quote: "For the rise time (t_r), the passive spring system recorded 31.8 s, the skyhook system 31.0 s, the air spring 39.5 s, and the air spring with skyhook 39.4 s"
    section: "7"
    kind: value
    metric: rise_time_s
    road: step
    model: air_skyhook
    seed_value: 39.4
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_p linear_passive
    quote: "The peak time (t_p) was 61.5 s for the passive spring, 61.7 s for the skyhook system, 66.5 s for the air spring, and 67.2 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: peak_time_s
    road: step
    model: linear_passive
    seed_value: 61.5
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_p linear_skyhook
    quote: "The peak time (t_p) was 61.5 s for the passive spring, 61.7 s for the skyhook system, 66.5 s for the air spring, and 67.2 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: peak_time_s
    road: step
    model: linear_skyhook
    seed_value: 61.7
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_p air_passive
    quote: "The peak time (t_p) was 61.5 s for the passive spring, 61.7 s for the skyhook system, 66.5 s for the air spring, and 67.2 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: peak_time_s
    road: step
    model: air_passive
    seed_value: 66.5
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: t_p air_skyhook
    quote: "The peak time (t_p) was 61.5 s for the passive spring, 61.7 s for the skyhook system, 66.5 s for the air spring, and 67.2 s for the air spring with skyhook"
    section: "7"
    kind: value
    metric: peak_time_s
    road: step
    model: air_skyhook
    seed_value: 67.2
    seed_unit: s
    tolerance_pct: 5
    reading: {factor: 0.01, assumes: "the seed's times in 10 ms units"}
    reason: "the seed writes seconds, but the 0.78 Hz body mode peaks in well under one"
  - claim: overshoot linear_passive
    quote: "the overshoot (X_over) was 49.9% for the passive spring, 49.1% for the skyhook system, 40.0% for the air spring, and 39.1% for the air spring with skyhook"
    section: "7"
    kind: value
    metric: overshoot_pct
    road: step
    model: linear_passive
    seed_value: 49.9
    seed_unit: "%"
    tolerance_pct: 5
    reason: "the seed's parameters give a body mode damped at about 10 % whose x_s step response (with the damper's zero) overshoots by about 76 % for the passive car (the analysis crate's doc test): 49.9 % does not follow from them"
  - claim: overshoot linear_skyhook
    quote: "the overshoot (X_over) was 49.9% for the passive spring, 49.1% for the skyhook system, 40.0% for the air spring, and 39.1% for the air spring with skyhook"
    section: "7"
    kind: value
    metric: overshoot_pct
    road: step
    model: linear_skyhook
    seed_value: 49.1
    seed_unit: "%"
    tolerance_pct: 5
    reason: "not from the seed's stated parameters either (see linear_passive)"
  - claim: overshoot air_passive
    quote: "the overshoot (X_over) was 49.9% for the passive spring, 49.1% for the skyhook system, 40.0% for the air spring, and 39.1% for the air spring with skyhook"
    section: "7"
    kind: value
    metric: overshoot_pct
    road: step
    model: air_passive
    seed_value: 40.0
    seed_unit: "%"
    tolerance_pct: 5
    reason: "not from the seed's stated parameters either (see linear_passive)"
  - claim: overshoot air_skyhook
    quote: "the overshoot (X_over) was 49.9% for the passive spring, 49.1% for the skyhook system, 40.0% for the air spring, and 39.1% for the air spring with skyhook"
    section: "7"
    kind: value
    metric: overshoot_pct
    road: step
    model: air_skyhook
    seed_value: 39.1
    seed_unit: "%"
    tolerance_pct: 5
    reason: "not from the seed's stated parameters either (see linear_passive)"
  - claim: random road, peak_acc reduction linear_skyhook
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: peak_acc_m_s2
    road: iso8608 C
    model: linear_skyhook
    baseline: linear_passive
    seed_value: 8.0
    tolerance_points: 2
    reason: '"maximum acceleration" read as our peak |a_s| over the window'
  - claim: random road, peak_acc reduction air_passive
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: peak_acc_m_s2
    road: iso8608 C
    model: air_passive
    baseline: linear_passive
    seed_value: 14.3
    tolerance_points: 2
    reason: '"maximum acceleration" read as our peak |a_s| over the window'
  - claim: random road, peak_acc reduction air_skyhook
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: peak_acc_m_s2
    road: iso8608 C
    model: air_skyhook
    baseline: linear_passive
    seed_value: 21.9
    tolerance_points: 2
    reason: '"maximum acceleration" read as our peak |a_s| over the window'
  - claim: random road, rms_acc reduction linear_skyhook
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: rms_acc_m_s2
    road: iso8608 C
    model: linear_skyhook
    baseline: linear_passive
    seed_value: 8.0
    tolerance_points: 2
    reason: '"maximum acceleration" read as RMS acceleration, eq. 14 of the seed'
  - claim: random road, rms_acc reduction air_passive
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: rms_acc_m_s2
    road: iso8608 C
    model: air_passive
    baseline: linear_passive
    seed_value: 14.3
    tolerance_points: 2
    reason: '"maximum acceleration" read as RMS acceleration, eq. 14 of the seed'
  - claim: random road, rms_acc reduction air_skyhook
    quote: "For random road excitations, passive suspension with skyhook, pneumatic spring, and pneumatic spring with skyhook reduced maximum suspended mass acceleration by 8.0%, 14.3%, and 21.9%, respectively, compared to the passive system"
    section: "8"
    kind: reduction
    metric: rms_acc_m_s2
    road: iso8608 C
    model: air_skyhook
    baseline: linear_passive
    seed_value: 21.9
    tolerance_points: 2
    reason: '"maximum acceleration" read as RMS acceleration, eq. 14 of the seed'
  - claim: sine, rms_disp of air_passive vs linear_skyhook
    quote: "For sinusoidal excitation, the air spring system had 9.2% lower RMS displacement and 12.4% lower RMS acceleration compared to the skyhook model"
    section: "7"
    kind: reduction
    metric: rms_disp_m
    road: sine
    model: air_passive
    baseline: linear_skyhook
    seed_value: 9.2
    tolerance_points: 2
    reason: '"the air spring system" read as air_passive, "the skyhook model" as linear_skyhook'
  - claim: sine, rms_acc of air_passive vs linear_skyhook
    quote: "For sinusoidal excitation, the air spring system had 9.2% lower RMS displacement and 12.4% lower RMS acceleration compared to the skyhook model"
    section: "7"
    kind: reduction
    metric: rms_acc_m_s2
    road: sine
    model: air_passive
    baseline: linear_skyhook
    seed_value: 12.4
    tolerance_points: 2
    reason: '"the air spring system" read as air_passive, "the skyhook model" as linear_skyhook'
  - claim: sine, rms_disp of air_skyhook vs linear_skyhook
    quote: "For sinusoidal excitation, the air spring system had 9.2% lower RMS displacement and 12.4% lower RMS acceleration compared to the skyhook model"
    section: "7"
    kind: reduction
    metric: rms_disp_m
    road: sine
    model: air_skyhook
    baseline: linear_skyhook
    seed_value: 9.2
    tolerance_points: 2
    reason: '"the air spring system" read as air_skyhook, "the skyhook model" as linear_skyhook'
  - claim: sine, rms_acc of air_skyhook vs linear_skyhook
    quote: "For sinusoidal excitation, the air spring system had 9.2% lower RMS displacement and 12.4% lower RMS acceleration compared to the skyhook model"
    section: "7"
    kind: reduction
    metric: rms_acc_m_s2
    road: sine
    model: air_skyhook
    baseline: linear_skyhook
    seed_value: 12.4
    tolerance_points: 2
    reason: '"the air spring system" read as air_skyhook, "the skyhook model" as linear_skyhook'
  - claim: bump, air springs reduce displacement
    quote: "For bump excitation, air spring systems significantly reduced sprung mass displacement"
    section: "7"
    kind: lower
    metric: rms_disp_m
    road: bump
    pairs: [[air_passive, linear_passive], [air_skyhook, linear_skyhook]]
  - claim: bump, skyhook best in rms_acc_m_s2
    quote: "while skyhook systems excelled in acceleration and tire force"
    section: "7"
    kind: best
    metric: rms_acc_m_s2
    road: bump
    models: [linear_skyhook, air_skyhook]
  - claim: bump, skyhook best in peak_acc_m_s2
    quote: "while skyhook systems excelled in acceleration and tire force"
    section: "7"
    kind: best
    metric: peak_acc_m_s2
    road: bump
    models: [linear_skyhook, air_skyhook]
  - claim: bump, skyhook best in rms_tire_force_n
    quote: "while skyhook systems excelled in acceleration and tire force"
    section: "7"
    kind: best
    metric: rms_tire_force_n
    road: bump
    models: [linear_skyhook, air_skyhook]
  - claim: random road, air springs beat linear_skyhook in rms_acc_m_s2
    quote: "for random road profiles, the pneumatic spring showed the best performance in acceleration and tire force, with both air spring alone and air spring with skyhook outperforming the passive skyhook system"
    section: "7"
    kind: lower
    metric: rms_acc_m_s2
    road: iso8608 C
    pairs: [[air_passive, linear_skyhook], [air_skyhook, linear_skyhook]]
  - claim: random road, air springs beat linear_skyhook in rms_tire_force_n
    quote: "for random road profiles, the pneumatic spring showed the best performance in acceleration and tire force, with both air spring alone and air spring with skyhook outperforming the passive skyhook system"
    section: "7"
    kind: lower
    metric: rms_tire_force_n
    road: iso8608 C
    pairs: [[air_passive, linear_skyhook], [air_skyhook, linear_skyhook]]
  - claim: air spring more comfortable on every road
    quote: "In all cases, the air spring system offered greater comfort, safety, and drivability"
    section: "7"
    kind: lower
    metric: rms_acc_wk_m_s2
    road: [step, bump, sine, iso8608 C]
    pairs: [[air_passive, linear_passive], [air_skyhook, linear_skyhook]]
    reason: comfort read as the ISO 2631-1 weighted RMS acceleration
