# The simulated lecture hall of the AoA uncertainty paper (aoa-uncertainty.md §5.1): an
# 11.00 × 7.50 × 4.00 m room with the four location sensors of its Table 1 (simulation column), each
# measuring azimuth and elevation with a 0.45° standard error. A tag walks through the room at 1.0 m
# (the calibration point's height) and a second one stands at the calibration point (5.60, 4.00, 1.00).
name: lecture-hall-aoa
description: "lecture hall 11.0 x 7.5 x 4.0 m, four AoA sensors (Table 1), 0.45 deg angle error"
duration: 60
seed: 1
site:
  volume: {min: [0.0, 0.0, 0.0], max: [11.0, 7.5, 4.0]}
anchors:
  - {id: A, position: [11.00, 7.50, 4.00], aoa: {azimuth_sigma_deg: 0.45, elevation_sigma_deg: 0.45}}
  - {id: B, position: [0.00, 7.50, 4.00], aoa: {azimuth_sigma_deg: 0.45, elevation_sigma_deg: 0.45}}
  - {id: C, position: [0.00, 0.00, 3.00], aoa: {azimuth_sigma_deg: 0.45, elevation_sigma_deg: 0.45}}
  - {id: D, position: [11.00, 0.00, 3.00], aoa: {azimuth_sigma_deg: 0.45, elevation_sigma_deg: 0.45}}
tags:
  - id: walker
    trajectory: {kind: random_walk, points: [[5.5, 3.75, 1.0]], speed: 1.0, turn_sigma: 0.6,
                 bounds: {min: [0.5, 0.5, 1.0], max: [10.5, 7.0, 1.0]}}
  - id: calib
    trajectory: {kind: static, points: [[5.60, 4.00, 1.00]]}
scheme: {kind: aoa, rate: 10.0}
