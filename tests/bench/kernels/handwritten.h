// Hand-written C++ kernels of the benchmark genomes, compiled with -O3: the
// yardstick the JIT is measured against. Each implements SdsKernelFn for one
// genome, with the same semantics (and operation order) as its kernel IR.
#pragma once
#include "abi/sds_kernel.h"

extern "C" {
// tests/golden/ast/spec_example/spec_example.genome (the spec's §3 example).
void sds_hand_spec_example(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin, int64_t end);
// tests/bench/kernels/limb.genome (the limb example before it moved to std.limb).
void sds_hand_limb(const SdsCells* c, const SdsGlobals* g, const SdsOutputs* o, int64_t begin, int64_t end);
}
