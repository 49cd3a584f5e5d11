site: {floors: {count: 3, spacing: 1e308}}
anchors: [{id: A, position: [0, 0, 0]}]
