// LLJIT wrapper after the ORC examples: create, add a module under its own
// ResourceTracker, look the kernel up. Runtime helpers (libm, and glibc's
// libmvec for vectorised maths) are registered explicitly as absolute
// symbols; the process's other symbols are never searched.
#include "jit/jit.h"

#include <dlfcn.h>
#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/LegacyPassManager.h>
#include <llvm/IR/Module.h>
#include <llvm/MC/TargetRegistry.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetMachine.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>

#include "codegen/codegen.h"

namespace sds {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

void init_llvm() {
  static std::once_flag once;
  std::call_once(once, [] {
    llvm::InitializeNativeTarget();
    llvm::InitializeNativeTargetAsmPrinter();
    llvm::InitializeNativeTargetAsmParser();
  });
}

void* libmvec() {
  static void* handle = dlopen("libmvec.so.1", RTLD_NOW | RTLD_LOCAL);
  return handle;
}

// The scalar helpers that LLVM's code generator may call for intrinsics.
struct Helper {
  const char* name;
  void* addr;
};
const std::vector<Helper>& helpers() {
  using D1 = double (*)(double);
  using D2 = double (*)(double, double);
  static const std::vector<Helper> h = {
      {"exp", reinterpret_cast<void*>(static_cast<D1>(&::exp))},
      {"log", reinterpret_cast<void*>(static_cast<D1>(&::log))},
      {"pow", reinterpret_cast<void*>(static_cast<D2>(&::pow))},
      {"sin", reinterpret_cast<void*>(static_cast<D1>(&::sin))},
      {"cos", reinterpret_cast<void*>(static_cast<D1>(&::cos))},
      {"floor", reinterpret_cast<void*>(static_cast<D1>(&::floor))},
      {"sqrt", reinterpret_cast<void*>(static_cast<D1>(&::sqrt))},
      {"fabs", reinterpret_cast<void*>(static_cast<D1>(&::fabs))},
      {"exp2", reinterpret_cast<void*>(static_cast<D1>(&::exp2))},
      {"log2", reinterpret_cast<void*>(static_cast<D1>(&::log2))},
      {"sincos", reinterpret_cast<void*>(&::sincos)},
      {"memset", reinterpret_cast<void*>(&::memset)},
      {"memcpy", reinterpret_cast<void*>(&::memcpy)},
      {"memmove", reinterpret_cast<void*>(&::memmove)},
  };
  return h;
}

std::string to_message(llvm::Error e) {
  std::string s;
  llvm::raw_string_ostream os(s);
  os << e;
  return s;
}

llvm::CodeGenOptLevel codegen_level(int opt) {
  return opt <= 0 ? llvm::CodeGenOptLevel::None : opt == 1 ? llvm::CodeGenOptLevel::Less
         : opt == 2 ? llvm::CodeGenOptLevel::Default : llvm::CodeGenOptLevel::Aggressive;
}

llvm::Expected<std::unique_ptr<llvm::TargetMachine>> host_machine(int opt) {
  init_llvm();
  auto jtmb = llvm::orc::JITTargetMachineBuilder::detectHost();
  if (!jtmb) return jtmb.takeError();
  jtmb->setCodeGenOptLevel(codegen_level(opt));
  return jtmb->createTargetMachine();
}

class LLJitKernel : public CompiledKernel {
 public:
  explicit LLJitKernel(llvm::orc::ResourceTrackerSP rt) : rt_(std::move(rt)) {}
  ~LLJitKernel() override {
    if (rt_) llvm::consumeError(rt_->remove());
  }

 private:
  llvm::orc::ResourceTrackerSP rt_;
};

class LLJit : public Jit {
 public:
  LLJit(std::unique_ptr<llvm::orc::LLJIT> jit, std::unique_ptr<llvm::TargetMachine> tm, int opt)
      : jit_(std::move(jit)), tm_(std::move(tm)), opt_(opt) {}

  llvm::Error register_helpers() {
    llvm::orc::SymbolMap syms;
    for (const Helper& h : helpers()) {
      syms[jit_->mangleAndIntern(h.name)] = {llvm::orc::ExecutorAddr::fromPtr(h.addr),
                                             llvm::JITSymbolFlags::Exported | llvm::JITSymbolFlags::Callable};
      defined_.insert(h.name);
    }
    return jit_->getMainJITDylib().define(llvm::orc::absoluteSymbols(std::move(syms)));
  }

  std::unique_ptr<CompiledKernel> compile(const ir::Kernel& k, std::string* error) override {
    std::lock_guard<std::mutex> lock(mu_);
    auto t0 = Clock::now();
    auto ctx = std::make_unique<llvm::LLVMContext>();
    std::string symbol = std::string(SDS_KERNEL_SYMBOL) + "_" + std::to_string(counter_++);
    std::unique_ptr<llvm::Module> m = codegen(k, symbol, *ctx);
    double t_codegen = ms_since(t0);
    auto t1 = Clock::now();
    std::string err = optimize(*m, *tm_, opt_);
    if (!err.empty()) {
      *error = err;
      return nullptr;
    }
    double t_opt = ms_since(t1);
    auto t2 = Clock::now();
    if (llvm::Error e = define_vector_helpers(*m)) {
      *error = to_message(std::move(e));
      return nullptr;
    }
    auto rt = jit_->getMainJITDylib().createResourceTracker();
    if (llvm::Error e = jit_->addIRModule(rt, llvm::orc::ThreadSafeModule(std::move(m), std::move(ctx)))) {
      *error = "JIT: " + to_message(std::move(e));
      return nullptr;
    }
    auto addr = jit_->lookup(symbol);
    if (!addr) {
      *error = "JIT: " + to_message(addr.takeError());
      llvm::consumeError(rt->remove());
      return nullptr;
    }
    auto out = std::make_unique<LLJitKernel>(rt);
    out->fn = addr->toPtr<SdsKernelFn>();
    out->codegen_ms = t_codegen;
    out->optimize_ms = t_opt;
    out->native_ms = ms_since(t2);
    return out;
  }

 private:
  // The vectoriser calls libmvec's variants (_ZGV...); each one the module
  // declares is looked up in libmvec and defined, once.
  llvm::Error define_vector_helpers(const llvm::Module& m) {
    llvm::orc::SymbolMap syms;
    for (const llvm::Function& f : m) {
      if (!f.isDeclaration() || f.isIntrinsic()) continue;
      std::string name = f.getName().str();
      if (defined_.count(name)) continue;
      void* addr = nullptr;
      if (name.rfind("_ZGV", 0) == 0 && libmvec()) addr = dlsym(libmvec(), name.c_str());
      if (!addr)
        return llvm::make_error<llvm::StringError>("JIT: the kernel needs '" + name + "', which sdsc does not provide",
                                                   llvm::inconvertibleErrorCode());
      syms[jit_->mangleAndIntern(name)] = {llvm::orc::ExecutorAddr::fromPtr(addr),
                                           llvm::JITSymbolFlags::Exported | llvm::JITSymbolFlags::Callable};
      defined_.insert(name);
    }
    if (syms.empty()) return llvm::Error::success();
    return jit_->getMainJITDylib().define(llvm::orc::absoluteSymbols(std::move(syms)));
  }

  std::unique_ptr<llvm::orc::LLJIT> jit_;
  std::unique_ptr<llvm::TargetMachine> tm_;
  int opt_;
  std::mutex mu_;
  std::set<std::string> defined_;
  int counter_ = 0;
};

// Builds and optimises a module for the host without a JIT (for emit).
std::unique_ptr<llvm::Module> optimized_module(const ir::Kernel& k, int opt, llvm::LLVMContext& ctx,
                                               std::unique_ptr<llvm::TargetMachine>& tm, std::string* error) {
  auto machine = host_machine(opt);
  if (!machine) {
    *error = to_message(machine.takeError());
    return nullptr;
  }
  tm = std::move(*machine);
  auto m = codegen(k, SDS_KERNEL_SYMBOL, ctx);
  std::string err = optimize(*m, *tm, opt);
  if (!err.empty()) {
    *error = err;
    return nullptr;
  }
  return m;
}

}  // namespace

std::unique_ptr<Jit> Jit::create(int opt_level, std::string* error) {
  init_llvm();
  auto jtmb = llvm::orc::JITTargetMachineBuilder::detectHost();
  if (!jtmb) {
    *error = to_message(jtmb.takeError());
    return nullptr;
  }
  jtmb->setCodeGenOptLevel(codegen_level(opt_level));
  auto tm = jtmb->createTargetMachine();
  if (!tm) {
    *error = to_message(tm.takeError());
    return nullptr;
  }
  auto jit = llvm::orc::LLJITBuilder()
                 .setJITTargetMachineBuilder(std::move(*jtmb))
                 .setLinkProcessSymbolsByDefault(false)
                 // No ORC runtime platform: kernels need no static initialisers or TLS.
                 .setPlatformSetUp(llvm::orc::setUpInactivePlatform)
                 .create();
  if (!jit) {
    *error = to_message(jit.takeError());
    return nullptr;
  }
  auto out = std::make_unique<LLJit>(std::move(*jit), std::move(*tm), opt_level);
  if (llvm::Error e = out->register_helpers()) {
    *error = to_message(std::move(e));
    return nullptr;
  }
  return out;
}

std::string emit_llvm(const ir::Kernel& k, int opt_level, std::string* error) {
  llvm::LLVMContext ctx;
  std::unique_ptr<llvm::TargetMachine> tm;
  auto m = optimized_module(k, opt_level, ctx, tm, error);
  if (!m) return "";
  std::string s;
  llvm::raw_string_ostream os(s);
  m->print(os, nullptr);
  return s;
}

std::string emit_asm(const ir::Kernel& k, int opt_level, std::string* error) {
  llvm::LLVMContext ctx;
  std::unique_ptr<llvm::TargetMachine> tm;
  auto m = optimized_module(k, opt_level, ctx, tm, error);
  if (!m) return "";
  llvm::SmallString<4096> buf;
  llvm::raw_svector_ostream os(buf);
  llvm::legacy::PassManager pm;
  if (tm->addPassesToEmitFile(pm, os, nullptr, llvm::CodeGenFileType::AssemblyFile)) {
    *error = "the target cannot emit assembly";
    return "";
  }
  pm.run(*m);
  return std::string(buf.str());
}

}  // namespace sds
