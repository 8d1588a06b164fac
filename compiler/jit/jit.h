// The JIT: compiles a kernel to native code with LLVM's ORC LLJIT and hands
// back a callable SdsKernelFn. No LLVM type appears in this header.
#pragma once
#include <memory>
#include <string>

#include "abi/sds_kernel.h"
#include "ir/ir.h"

namespace sds {

class CompiledKernel {
 public:
  virtual ~CompiledKernel() = default;  // releases the code
  SdsKernelFn fn = nullptr;
  double codegen_ms = 0;   // IR -> LLVM IR
  double optimize_ms = 0;  // LLVM passes
  double native_ms = 0;    // machine code + linking
};

class Jit {
 public:
  virtual ~Jit() = default;
  // A JIT for the host CPU at opt_level 0-3; null with *error set on failure.
  static std::unique_ptr<Jit> create(int opt_level, std::string* error);
  // Compiles one kernel; null with *error set on failure (an internal error).
  virtual std::unique_ptr<CompiledKernel> compile(const ir::Kernel& k, std::string* error) = 0;
};

// The optimised LLVM IR (text), as `sdsc emit --llvm` prints it, after
// verification. Empty with *error set on failure.
std::string emit_llvm(const ir::Kernel& k, int opt_level, std::string* error);
// The host machine code (assembly text), as `sdsc emit --asm` prints it.
std::string emit_asm(const ir::Kernel& k, int opt_level, std::string* error);

}  // namespace sds
