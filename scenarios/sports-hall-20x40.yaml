# Sports hall, set-up 2 of the Bielefeld dissertation (the op10 log): anchors on 1.2 m tripods at the
# corners of 20 × 40 m; a runner with the tag on top of the head (line of sight to every anchor) jogs
# along the basketball-court border (2.45, 5.94)–(17.56, 34.07) m at about 2 m/s.
name: sports-hall-20x40
description: "sports hall 20 x 40 m, TWR, tag on the runner's head (LOS), basketball-court border"
duration: 55
seed: 1
site:
  volume: {min: [-2.0, -2.0, 0.0], max: [22.0, 42.0, 8.0]}
anchors:
  - {id: "0", position: [0.0, 0.0, 1.2]}
  - {id: "1", position: [20.0, 0.0, 1.2]}
  - {id: "2", position: [20.0, 40.0, 1.2]}
  - {id: "3", position: [0.0, 40.0, 1.2]}
tags:
  - id: runner
    trajectory:
      kind: waypoints
      speed: 2.0
      loop: true
      points: [[2.45, 5.94, 1.85], [17.56, 5.94, 1.85], [17.56, 34.07, 1.85], [2.45, 34.07, 1.85], [2.45, 5.94, 1.85]]
    carrier: {offset: 0.0, radius: 0.2, height: 1.75}
scheme: {kind: twr, variant: altds, rate: 10.0, packet_loss: 0.01}
noise:
  range: {sigma: 0.015, sigma_per_m: 0.0005, quantisation: 0.001, multipath_probability: 0.01, multipath_scale: 0.10}
