// sim layer: see include/rtls/sim/
