anchors:
  - {id: A1, position: [0, 0, 3]}
  - {id: A2, position: [10, 0, 3], antenna_delay: 1.0e-10}
