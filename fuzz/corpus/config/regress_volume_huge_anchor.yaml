anchors:
  - {id: A1, position: [444444444444444444444440, 0, 33]}
