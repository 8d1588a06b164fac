# Tests of runtime3d (registered by its owner).
