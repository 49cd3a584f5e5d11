anchors: &a [{id: A1, position: [0, 0, 1]}, {id: A1, position: [1, 1, 1]}]
server: {max_request_bytes: 1e300, listen: ":99999"}
pipelines: [{dims: 2}, {solver: ekf}, {tags: []}]
mqtt: {shards: [0.5, -1, 7]}
