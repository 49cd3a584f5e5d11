# NLOS study hall (docs/nlos.md, "Mitigation in simulation"): a 20 × 16 m hall with eight anchors,
# AltDS-TWR at 10 Hz, three tags carried by people walking loops (each body blocks the anchors
# behind its carrier), two metal shelving rows and a concrete pillar that block links for parts of
# the loops, and two people walking to and fro across the hall through other tags' links.
# Every link writes DW1000-like receive diagnostics with the simulator's truth label (los 1/0), so
# a channel model can be trained on one seed and scored on others.
name: nlos-hall
description: "NLOS study hall 20 x 16 m, TWR, 8 anchors, walkers, metal shelves, a pillar and passers-by"
duration: 120
seed: 1
site:
  volume: {min: [-1.0, -1.0, 0.0], max: [21.0, 17.0, 5.0]}
  obstacles:
    - {name: shelf-west, min: [5.0, 4.0, 0.0], max: [5.6, 12.0, 2.2], material: metal}
    - {name: shelf-east, min: [14.4, 4.0, 0.0], max: [15.0, 12.0, 2.2], material: metal}
    - {name: pillar, min: [9.7, 7.7, 0.0], max: [10.3, 8.3, 5.0], material: concrete}
    - {name: passer-1, min: [7.8, 2.0, 0.0], max: [8.2, 2.4, 1.8], material: human,
       motion: {amplitude: [0.0, 5.5, 0.0], period: 14.0}}
    - {name: passer-2, min: [11.8, 13.6, 0.0], max: [12.2, 14.0, 1.8], material: human,
       motion: {amplitude: [0.0, -5.5, 0.0], period: 17.0}}
anchors:
  - {id: "A1", position: [0.0, 0.0, 3.0]}
  - {id: "A2", position: [10.0, 0.0, 1.2]}
  - {id: "A3", position: [20.0, 0.0, 3.0]}
  - {id: "A4", position: [20.0, 8.0, 1.2]}
  - {id: "A5", position: [20.0, 16.0, 3.0]}
  - {id: "A6", position: [10.0, 16.0, 1.2]}
  - {id: "A7", position: [0.0, 16.0, 3.0]}
  - {id: "A8", position: [0.0, 8.0, 1.2]}
tags:
  - id: W1
    trajectory:
      kind: waypoints
      loop: true
      speed: 1.2
      points: [[2.5, 2.5, 1.3], [17.5, 2.5, 1.3], [17.5, 13.5, 1.3], [2.5, 13.5, 1.3], [2.5, 2.5, 1.3]]
    carrier: {offset: 0.3, radius: 0.2, height: 1.8}
  - id: W2
    trajectory:
      kind: waypoints
      loop: true
      speed: 1.0
      points: [[7.5, 3.0, 1.1], [7.5, 13.0, 1.1], [12.5, 13.0, 1.1], [12.5, 3.0, 1.1], [7.5, 3.0, 1.1]]
    carrier: {offset: 0.3, radius: 0.2, height: 1.8}
  - id: W3
    trajectory:
      kind: waypoints
      loop: true
      speed: 1.5
      points: [[3.0, 8.0, 1.4], [17.0, 8.0, 1.4], [17.0, 14.5, 1.4], [3.0, 14.5, 1.4], [3.0, 8.0, 1.4]]
    carrier: {offset: 0.3, radius: 0.2, height: 1.8}
scheme: {kind: twr, variant: altds, rate: 10.0, packet_loss: 0.01}
noise:
  range: {sigma: 0.02, sigma_per_m: 0.0005, quantisation: 0.001, multipath_probability: 0.0}
