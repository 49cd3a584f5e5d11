// eval layer: see include/rtls/eval/
