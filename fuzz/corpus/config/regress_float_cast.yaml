server: {max_request_bytes: 1e300}
