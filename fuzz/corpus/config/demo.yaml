demo: {scenario: fire-rescue-demo, speed: 10, duration: 60, seed: 7}
mqtt: {host: broker, port: 1883, qos: 1, shard_count: 2}
history: {path: h.db, retention: 3600}
