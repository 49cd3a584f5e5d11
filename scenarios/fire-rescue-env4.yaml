# Fire-rescue building model of Yang, Li, Pedrycz (2023), environment IV (stationary impenetrable objects).
# Environment IV: stationary impenetrable (metal) blocks on several floors.

# Ten glass floors 0.20 m apart, 2.00 m square, glass walls, stainless-steel corner columns and base
# frame; one air anchor at 2.85 m (the TDOA reference) and three ground anchors at 0.50 m on the
# assumed 4 m square (tdoa-wls-crlb-autopositioning.md §0.1); fibre-synchronised TDOA, 25 ps TDC.
# The four static tags stand on the four test points of the paper's Table 4, 20 blinks each.
# Calibration of the noise to Table 4: docs/simulation.md §Calibration.
name: fire-rescue-env4
description: "fire-rescue building model, environment IV (stationary impenetrable objects)"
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
    - {name: block1, min: [1.570, 1.267, 0.800], max: [1.690, 1.387, 0.920], material: metal}  # P1 -> anchor 4
    - {name: block2, min: [2.409, 2.801, 1.200], max: [2.529, 2.921, 1.320], material: metal}  # P2 -> anchor 2
    - {name: block3, min: [2.605, 2.610, 1.200], max: [2.725, 2.730, 1.320], material: metal}  # P2 -> anchor 4
    - {name: block4, min: [1.646, 2.234, 1.400], max: [1.766, 2.354, 1.599], material: metal}  # P3 -> anchor 2
    - {name: block5, min: [1.175, 1.756, 1.800], max: [1.295, 1.876, 1.920], material: metal}  # P4 -> anchor 2
    - {name: block6, min: [1.357, 1.567, 1.800], max: [1.477, 1.687, 1.920], material: metal}  # P4 -> anchor 4
    - {name: base-frame,  min: [0.98, 0.98, -0.05], max: [3.02, 3.02, -0.01], material: steel}
materials:
  # Glass floors (2 mm, fitted to Table 4) and cabinet panes (4 mm), n = 2.5: the refracted ray's delay
  # t·(sqrt(n² − sin²θ) − cos θ) per pane, ≈ 2·t at the oblique incidences of these paths.
  glass: {refraction: true}
  # Thin stainless-steel columns and frame: the first path diffracts around them (a 4 cm column adds a
  # knife-edge detour below 1 mm), so the persistent excess is small, unlike the blocks of env IV.
  # The blocks are small (12 cm) metal objects of a 1:10 model standing next to a tag on its path to a
  # ground anchor (one path of P1 and P3, two of P2 and P4: a higher point's paths cross more storeys):
  # the first path is a detour or reflection, a few cm longer (median fitted to Table 4).
  metal: {excess_median: 0.028, excess_log_sigma: 0.3, excess_jitter: 0.01, excess_jitter_rel: 0.2}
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
  arrival_jitter: 60.0e-12
  range: {multipath_probability: 0.0}
