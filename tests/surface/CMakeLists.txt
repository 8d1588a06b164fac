# Tests of surface (registered by its owner).
