# Sports hall, set-up 1 of the Bielefeld dissertation (positioning-algorithms.md §8.2; the op8 log):
# anchors on 1.2 m tripods at the corners of a 20 × 20 m square, TREK1000 AltDS-TWR at 10 Hz. A runner
# carries the tag 0.3 m in front of the chest ("soft NLOS"): the body blocks the anchors behind him,
# which lengthens those ranges by +0.1 … +1.6 m (the human material, docs/simulation.md). The path is
# the border of a square, then an X through the corners, as in Fig. 4.15.
name: sports-hall-20x20
description: "sports hall 20 x 20 m, TWR, runner with the tag on the chest (body-blocking NLOS), square then X"
duration: 75
seed: 1
site:
  volume: {min: [-2.0, -2.0, 0.0], max: [22.0, 22.0, 8.0]}
anchors:
  - {id: "0", position: [0.0, 0.0, 1.2]}
  - {id: "1", position: [20.0, 0.0, 1.2]}
  - {id: "2", position: [20.0, 20.0, 1.2]}
  - {id: "3", position: [0.0, 20.0, 1.2]}
tags:
  - id: runner
    trajectory:
      kind: waypoints
      speed: 2.5
      points: [[3.0, 3.0, 1.3], [17.0, 3.0, 1.3], [17.0, 17.0, 1.3], [3.0, 17.0, 1.3], [3.0, 3.0, 1.3],
               [17.0, 17.0, 1.3], [17.0, 3.0, 1.3], [3.0, 17.0, 1.3]]
    carrier: {offset: 0.3, radius: 0.2, height: 1.8}
scheme: {kind: twr, variant: altds, rate: 10.0, packet_loss: 0.01}
noise:
  range: {sigma: 0.015, sigma_per_m: 0.0005, quantisation: 0.001, multipath_probability: 0.01, multipath_scale: 0.10}
