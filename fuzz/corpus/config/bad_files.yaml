anchors_file: bad.csv
server: {token_file: empty_token}
