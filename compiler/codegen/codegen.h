// LLVM code generation for a kernel: one function that loops over the cell
// range itself, so LLVM can vectorise the loop. Only codegen and jit see LLVM.
#pragma once
#include <memory>
#include <string>

#include "ir/ir.h"

namespace llvm {
class LLVMContext;
class Module;
class TargetMachine;
}  // namespace llvm

namespace sds {

// Builds the module defining `symbol` with the SdsKernelFn signature.
std::unique_ptr<llvm::Module> codegen(const ir::Kernel& k, const std::string& symbol, llvm::LLVMContext& ctx);

// Verifies, then optimises at opt_level (0-3) for `tm` with glibc's vector
// math library. Returns an error message, or "" on success.
std::string optimize(llvm::Module& m, llvm::TargetMachine& tm, int opt_level);

}  // namespace sds
