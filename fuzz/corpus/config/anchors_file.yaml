site: {name: lab, floors: {count: 3, spacing: 3, base: 0}}
anchors_file: anchors.csv
server: {listen: "[::1]:8080", token_file: token, max_subscriptions: 50}
ingest: {udp: "0.0.0.0:9000", udp_allow: ["10.1.0.0/16", "192.0.2.7", "fd00::/8"], udp_receive_buffer: 1048576}
