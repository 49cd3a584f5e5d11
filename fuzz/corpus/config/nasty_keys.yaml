? [complex, key]
: 1
anchors: [{id: A1, position: [0, 0, .nan]}]
