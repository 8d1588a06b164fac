# Tests of stdlib (registered by its owner).
