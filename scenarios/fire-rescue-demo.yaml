# The fire-rescue site at full scale, for `rtls serve --demo`: the building model of Yang, Li, Pedrycz
# (2023) scaled 15× — a 30 m square, 10-storey building with floors 3 m apart (glass slabs and walls,
# 1–2 cm) — watched by the paper's layout, one air anchor at 42.75 m (on an aerial ladder) and three
# ground anchors at 7.5 m on the corners of a 60 m square, plus a second aerial ladder and three
# mid-height anchors (turntable ladders at 21 m) so that a lost reception still leaves a fix;
# fibre-synchronised TDOA. Six firefighters carry tags 1.2 m above the floor and climb the stairwell
# in the south-west corner to their floors. FF4 stops on floor 3 (the "man down" case); the demo
# source silences FF6 for a while (the "lost" case, rtls serve --demo).
name: fire-rescue-demo
description: "fire-rescue building at full scale, six firefighters moving through ten floors"
duration: 600
seed: 7
site:
  volume: {min: [-2.0, -2.0, 0.0], max: [62.0, 62.0, 45.0]}
  floors: {count: 10, spacing: 3.0, base: 0.0}
  floor_slabs: {min: [15.0, 15.0], max: [45.0, 45.0], thickness: 0.02, material: glass, from_floor: 1}
  obstacles:
    - {name: wall-south, min: [15.0, 15.0, 0.0], max: [45.0, 15.01, 30.0], material: glass}
    - {name: wall-north, min: [15.0, 44.99, 0.0], max: [45.0, 45.0, 30.0], material: glass}
    - {name: wall-west,  min: [15.0, 15.0, 0.0], max: [15.01, 45.0, 30.0], material: glass}
    - {name: wall-east,  min: [44.99, 15.0, 0.0], max: [45.0, 45.0, 30.0], material: glass}
anchors:
  - {id: "1", position: [0.0, 0.0, 42.75]}
  - {id: "2", position: [0.0, 60.0, 7.5]}
  - {id: "3", position: [60.0, 60.0, 7.5]}
  - {id: "4", position: [60.0, 0.0, 7.5]}
  - {id: "5", position: [60.0, 60.0, 42.75]}
  - {id: "6", position: [30.0, -5.0, 21.0]}
  - {id: "7", position: [65.0, 30.0, 21.0]}
  - {id: "8", position: [-5.0, 30.0, 21.0]}
sync: {kind: fibre, tdc_resolution: 25.0e-12, jitter: 0.0}
tags:
  - id: FF1
    trajectory:
      kind: stairs
      speed: 1.2
      tag_height: 1.2
      loop: true
      points: [[18, 16, 0], [18, 22, 1], [18, 16, 2], [18, 22, 3], [18, 16, 4], [30, 20, 4], [40, 38, 4],
               [22, 40, 4], [18, 16, 4], [18, 22, 3], [18, 16, 2], [18, 22, 1], [18, 16, 0]]
  - id: FF2
    trajectory:
      kind: stairs
      speed: 1.1
      tag_height: 1.2
      loop: true
      points: [[19, 16, 0], [19, 22, 1], [19, 16, 2], [32, 25, 2], [40, 20, 2], [19, 16, 2], [19, 22, 3],
               [19, 16, 4], [19, 22, 5], [19, 16, 6], [35, 35, 6], [19, 16, 6], [19, 22, 5], [19, 16, 4],
               [19, 22, 3], [19, 16, 2], [19, 22, 1], [19, 16, 0]]
  - id: FF3
    trajectory:
      kind: stairs
      speed: 1.3
      tag_height: 1.2
      loop: true
      points: [[20, 16, 0], [20, 22, 1], [20, 16, 2], [20, 22, 3], [20, 16, 4], [20, 22, 5], [20, 16, 6],
               [20, 22, 7], [20, 16, 8], [38, 30, 8], [20, 16, 8], [20, 22, 7], [20, 16, 6], [20, 22, 5],
               [20, 16, 4], [20, 22, 3], [20, 16, 2], [20, 22, 1], [20, 16, 0]]
  - id: FF4
    trajectory:
      kind: stairs
      speed: 1.2
      tag_height: 0.4
      points: [[18, 17, 0], [18, 23, 1], [18, 17, 2], [18, 23, 3], [28, 30, 3]]
  - id: FF5
    trajectory:
      kind: stairs
      speed: 1.0
      tag_height: 1.2
      loop: true
      points: [[21, 16, 1], [21, 22, 2], [21, 16, 3], [21, 22, 4], [21, 16, 5], [42, 42, 5], [25, 38, 5],
               [21, 16, 5], [21, 22, 4], [21, 16, 3], [21, 22, 2], [21, 16, 1]]
  - id: FF6
    trajectory:
      kind: stairs
      speed: 1.2
      tag_height: 1.2
      loop: true
      points: [[17, 16, 0], [30, 30, 0], [17, 16, 0], [17, 22, 1], [17, 16, 2], [40, 40, 2], [17, 16, 2],
               [17, 22, 1], [17, 16, 0]]
scheme: {kind: tdoa, rate: 5.0, aloha: true, frame_duration: 150.0e-6, blink_jitter: 0.1, sensitivity_dbm: -118.0}
noise:
  arrival_jitter: 60.0e-12
  range: {multipath_probability: 0.0}
