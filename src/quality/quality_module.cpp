// quality layer: see include/rtls/quality/
