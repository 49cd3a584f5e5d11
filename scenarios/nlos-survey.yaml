# Anchor self-calibration with blocked pairs (docs/nlos.md, "Calibration"): eight anchors in an
# 8 × 8 × 3 m room, every pair ranged five times, and a metal cabinet in the middle that blocks
# four pairs (1–3, 2–4, 5–7, 6–8). Anchors 1, 2 and 3 lie on z = 0 with 1 at the origin and 2 on +X,
# so the calibration's default frame is the site frame. A walker's tag gives receive diagnostics of
# other links to train a channel model on.
name: nlos-survey
description: "anchor survey 8 x 8 x 3 m, eight anchors, a metal cabinet blocking four pairs"
duration: 60
seed: 1
site:
  volume: {min: [-0.5, -0.5, 0.0], max: [8.5, 8.5, 3.2]}
  obstacles:
    - {name: cabinet, min: [3.4, 3.4, 0.0], max: [4.6, 4.6, 3.1], material: metal}
anchors:
  - {id: "1", position: [0.0, 0.0, 0.0]}
  - {id: "2", position: [8.0, 0.0, 0.0]}
  - {id: "3", position: [8.0, 8.0, 0.0]}
  - {id: "4", position: [0.0, 8.0, 2.8]}
  - {id: "5", position: [4.0, 0.0, 2.9]}
  - {id: "6", position: [8.0, 4.0, 2.7]}
  - {id: "7", position: [4.0, 8.0, 2.6]}
  - {id: "8", position: [0.0, 4.0, 1.5]}
tags:
  - id: W
    trajectory:
      kind: waypoints
      loop: true
      speed: 1.0
      points: [[1.5, 1.5, 1.2], [6.5, 1.5, 1.2], [6.5, 6.5, 1.2], [1.5, 6.5, 1.2], [1.5, 1.5, 1.2]]
    carrier: {offset: 0.3, radius: 0.2, height: 1.8}
scheme: {kind: twr, variant: altds, rate: 10.0, packet_loss: 0.01, inter_anchor_rounds: 5}
noise:
  range: {sigma: 0.03, sigma_per_m: 0.0, quantisation: 0.001, multipath_probability: 0.0}
