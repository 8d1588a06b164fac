// The reference interpreter of the kernel IR. Written for clarity, not speed:
// it defines what a kernel computes, and the JIT is tested against it.
#pragma once
#include <cstdint>

#include "abi/sds_kernel.h"
#include "ir/ir.h"

namespace sds {

// Evaluates the kernel for cells [begin, end), same contract as SdsKernelFn.
void interpret(const ir::Kernel& k, const SdsCells& cells, const SdsGlobals& globals, const SdsOutputs& out,
               int64_t begin, int64_t end);

}  // namespace sds
