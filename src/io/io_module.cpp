// io layer: see include/rtls/io/
