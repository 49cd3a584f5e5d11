# Fire-rescue building model of Yang, Li, Pedrycz (2023), environment III (electronic devices operating).
# Environment III: operating electronic devices (small boxes of PCB and metal housing) and their
# interference: more timing jitter and occasional multipath spikes.

# Ten glass floors 0.20 m apart, 2.00 m square, glass walls, stainless-steel corner columns and base
# frame; one air anchor at 2.85 m (the TDOA reference) and three ground anchors at 0.50 m on the
# assumed 4 m square (tdoa-wls-crlb-autopositioning.md §0.1); fibre-synchronised TDOA, 25 ps TDC.
# The four static tags stand on the four test points of the paper's Table 4, 20 blinks each.
# Calibration of the noise to Table 4: docs/simulation.md §Calibration.
name: fire-rescue-env3
description: "fire-rescue building model, environment III (electronic devices operating)"
duration: 10
seed: 1
site:
  volume: {min: [-0.5, -0.5, 0.0], max: [4.5, 4.5, 3.0]}
  floors: {count: 10, spacing: 0.20, base: 0.0}
  floor_slabs: {min: [1.0, 1.0], max: [3.0, 3.0], thickness: 0.002, material: glass}
  obstacles:
    - {name: roof,        min: [1.00, 1.00, 1.996], max: [3.00, 3.00, 2.00], material: glass}
    - {name: wall-south,  min: [1.00, 1.00, 0.00], max: [3.00, 1.004, 2.00], material: glass}
    - {name: wall-north,  min: [1.00, 2.996, 0.00], max: [3.00, 3.00, 2.00], material: glass}
    - {name: wall-west,   min: [1.00, 1.00, 0.00], max: [1.004, 3.00, 2.00], material: glass}
    - {name: wall-east,   min: [2.996, 1.00, 0.00], max: [3.00, 3.00, 2.00], material: glass}
    - {name: column-sw,   min: [0.98, 0.98, 0.00], max: [1.02, 1.02, 2.00], material: steel}
    - {name: column-se,   min: [2.98, 0.98, 0.00], max: [3.02, 1.02, 2.00], material: steel}
    - {name: column-ne,   min: [2.98, 2.98, 0.00], max: [3.02, 3.02, 2.00], material: steel}
    - {name: column-nw,   min: [0.98, 2.98, 0.00], max: [1.02, 3.02, 2.00], material: steel}
    - {name: block1, min: [1.190, 1.090, 0.60], max: [1.310, 1.210, 0.66], material: electronics}
    - {name: block2, min: [2.140, 1.540, 0.80], max: [2.260, 1.660, 0.86], material: electronics}
    - {name: block3, min: [1.540, 2.440, 1.00], max: [1.660, 2.560, 1.06], material: electronics}
    - {name: block4, min: [2.640, 2.240, 1.20], max: [2.760, 2.360, 1.26], material: electronics}
    - {name: block5, min: [1.140, 1.940, 1.40], max: [1.260, 2.060, 1.46], material: electronics}
    - {name: block6, min: [2.240, 1.140, 1.60], max: [2.360, 1.260, 1.66], material: electronics}
    - {name: block7, min: [1.640, 1.340, 1.60], max: [1.760, 1.460, 1.66], material: electronics}
    - {name: block8, min: [2.340, 2.540, 1.80], max: [2.460, 2.660, 1.86], material: electronics}
    - {name: base-frame,  min: [0.98, 0.98, -0.05], max: [3.02, 3.02, -0.01], material: steel}
materials:
  # Glass floors (2 mm, fitted to Table 4) and cabinet panes (4 mm), n = 2.5: the refracted ray's delay
  # t·(sqrt(n² − sin²θ) − cos θ) per pane, ≈ 2·t at the oblique incidences of these paths.
  glass: {refraction: true}
  # Thin stainless-steel columns and frame: the first path diffracts around them (a 4 cm column adds a
  # knife-edge detour below 1 mm), so the persistent excess is small, unlike the blocks of env IV.
  electronics: {excess_per_m: 0.0, excess_median: 0.02, excess_log_sigma: 0.5, excess_jitter: 0.01, attenuation_db: 8.0}
  steel: {excess_median: 0.001, excess_log_sigma: 0.5, excess_jitter: 0.002, attenuation_db: 6.0}
# The radios stand on the assumed square; anchors.csv gets the auto-positioned coordinates, off by
# the mean errors of the paper's Table 3 (auto − true): the common bias of every Table 4 row.
anchors:
  - {id: "1", position: [0.0, 0.0, 2.85], survey_error: [0, 0, -0.049], antenna_delay_error: 0.0}
  - {id: "2", position: [0.0, 4.0, 0.50], survey_error: [0, 0.086, 0], antenna_delay_error: 0.0}
  - {id: "3", position: [4.0, 4.0, 0.50], survey_error: [0.093, 0.086, 0], antenna_delay_error: 0.0}
  - {id: "4", position: [4.0, 0.0, 0.50], survey_error: [0.093, 0, 0], antenna_delay_error: 0.0}
sync: {kind: fibre, tdc_resolution: 25.0e-12, jitter: 0.0}
# The test points are floor marks (floor heights, multiples of the 0.20 m spacing); each tag radiates
# from its antenna 8 cm above the mark (fitted to Table 4, docs/simulation.md).
tags:
  - {id: P1, trajectory: {kind: static, points: [[1.50, 1.40, 0.80]]}, antenna_offset: [0, 0, 0.08]}
  - {id: P2, trajectory: {kind: static, points: [[2.60, 2.80, 1.20]]}, antenna_offset: [0, 0, 0.08]}
  - {id: P3, trajectory: {kind: static, points: [[1.90, 2.10, 1.60]]}, antenna_offset: [0, 0, 0.08]}
  - {id: P4, trajectory: {kind: static, points: [[1.30, 1.70, 1.80]]}, antenna_offset: [0, 0, 0.08]}
scheme: {kind: tdoa, rate: 2.0, aloha: true, frame_duration: 150.0e-6, blink_jitter: 0.1}
noise:
  arrival_jitter: 80.0e-12
  range: {multipath_probability: 0.03, multipath_scale: 0.05}
