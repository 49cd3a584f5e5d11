// engine layer: see include/rtls/engine/
