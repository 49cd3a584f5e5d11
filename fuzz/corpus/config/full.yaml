site:
  name: warehouse                      # MQTT topic level: no '/', '#', '+' or spaces
  volume: {min: [0, 0, 0], max: [40, 20, 8]}   # default: the anchors' box grown by 1 m
  floors: [{name: ground, z: 0}, {name: mezzanine, z: 3.5}]   # or {count: 10, spacing: 3, base: 0}
  floor_tolerance: 0.3                 # a tag this far below a slab still counts as on it, m
  zones: [{name: dock, min: [0, 0, 0], max: [5, 20, 8]}]
anchors:                               # or anchors_file: anchors.csv (id,x,y,z[,delay]; relative to this file)
  - {id: A1, position: [0, 0, 3]}
server: {listen: "127.0.0.1:8080", token: "", max_request_bytes: 1048576, web_root: "", instance: main}
ingest: {udp: "127.0.0.1:9000", window: 0.005, max_wait: 0.02, workers: 0, queue: 65536}
mqtt: {host: 127.0.0.1, port: 1883, username: "", password: "", publish: true, subscribe: true,
       shard_count: 4, shards: [0, 1]}
history: {path: history.db, retention: 604800, batch_rows: 4096, flush_interval: 0.2,
          interval: 0}                 # s: store at most one fix per tag per interval (0 = all)
alerts: {no_motion_after: 30, no_motion_radius: 0.5, lost_after: 10}
pipelines:                             # the first whose tags match a tag's id wins
  - {name: firefighters, tags: ["FF*"], solver: robust, filter: ekf, motion: cv, accel_density: 0.3,
     tdoa_noise: correlated, tdoa_sigma: 0.05, gate: {enabled: true, threshold: 3.5}}
  - {name: assets, tags: "*", solver: gn, filter: none, dims: 2, height: 1.0, max_residual: 0.5}
demo: {scenario: fire-rescue-demo, speed: 1, duration: 600, seed: 1}
```
