anchors: [{id: "\xff\u0000", position: [1e999, 0, 0]}]
site: {name: "a b", volume: {min: [0,0,0], max: [0,1,1]}}
