site: {floors: {count: 3, spacing: 1e-320, base: 1}}
anchors: [{id: A, position: [0, 0, 0]}]
