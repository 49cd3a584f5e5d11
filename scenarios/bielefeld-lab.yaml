# The CITrack lab of the Bielefeld TWR logs (Sang, dissertation ch. 4; ../shared/data/bielefeld-twr):
# four TREK1000 anchors at the positions fitted in the Vicon frame (lab/anchors_vicon_fit.csv), one
# tag per run, AltDS-TWR at 10 Hz, ranges logged in integer millimetres.
#   static   the 4vnm spot (tag antenna vertical, no obstruction)
#   ring     a ring walked around the lab centre at the carried height (like m2r)
#   blocked  the 4vba0 set-up (at another spot, so that the person shadows only this tag): a person
#            stands 1 m from the tag on the line to anchor 0
# Range noise calibrated to the static 4vnm log: docs/simulation.md §Calibration.
name: bielefeld-lab
description: "Bielefeld CITrack lab, TWR: static (4vnm), ring (m2r-like) and anchor-0-blocked (4vba0) runs"
duration: 240
seed: 1
site:
  volume: {min: [-3.5, -3.0, 0.0], max: [2.6, 3.0, 3.7]}
  obstacles:
    - {name: person-blocking-A0, min: [1.245, -1.08, 0.0], max: [1.645, -0.78, 1.8], material: human}
anchors:
  - {id: "0", position: [2.3625, 2.6979, 2.8302], clock: {drift_ppm: 3.0}}
  - {id: "1", position: [-3.0579, 2.6101, 2.9626], clock: {drift_ppm: -2.0}}
  - {id: "2", position: [-3.2456, -2.7259, 2.5492], clock: {drift_ppm: 1.5}}
  - {id: "3", position: [2.3031, -2.6547, 2.8558], clock: {drift_ppm: -4.0}}
tags:
  - id: static
    trajectory: {kind: static, points: [[-1.737, 0.293, 0.552]]}
    clock: {drift_ppm: 5.0}
  - id: ring
    trajectory:
      kind: waypoints
      loop: true
      speed: 0.6
      points: [[1.2, 0.0, 0.57], [0.85, 0.85, 0.57], [0.0, 1.2, 0.57], [-0.85, 0.85, 0.57], [-1.2, 0.0, 0.57],
               [-0.85, -0.85, 0.57], [0.0, -1.2, 0.57], [0.85, -0.85, 0.57], [1.2, 0.0, 0.57]]
  - id: blocked
    trajectory: {kind: static, points: [[1.20, -1.90, 0.552]]}
scheme: {kind: twr, variant: altds, rate: 10.0, reply_time: 0.4e-3, packet_loss: 0.01}
noise:
  range: {sigma: 0.0, sigma_per_m: 0.0045, quantisation: 0.001, multipath_probability: 0.0,
          close_range: 0.75, close_bias: 0.10, close_sigma: 0.05}
