// Kernel IR -> LLVM IR. The exported function unpacks the ABI structs once and
// calls an internal body whose array arguments are all `noalias`: that is what
// lets the loop vectoriser treat every array as independent.
#include "codegen/codegen.h"

#include <llvm/Analysis/TargetLibraryInfo.h>
#include <llvm/IR/IRBuilder.h>
#include <llvm/IR/Intrinsics.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/Module.h>
#include <llvm/IR/Verifier.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetMachine.h>

#include <cmath>
#include <cstddef>
#include <map>
#include <tuple>

#include "abi/sds_kernel.h"
#include "support/diagnostics.h"

namespace sds {
namespace {

using ir::Op;
using ir::Out;

// One array the body reads or writes.
enum class Arr : uint8_t {
  X, Y, Z, Radius, Mass, Volume, Age, Generation, Tissue, OnBoundary, Id, Protein, State, GenePrev,
  NbrBegin, NbrIndex, Output
};

struct Slot {
  Arr arr;
  Out out = Out::Growth;  // for Arr::Output
  int32_t index = 0;
  bool operator<(const Slot& o) const {
    return std::tie(arr, out, index) < std::tie(o.arr, o.out, o.index);
  }
};

// Byte offsets of the ABI structs' fields (checked against the C header).
size_t cells_offset(Arr a) {
  switch (a) {
    case Arr::X: return offsetof(SdsCells, x);
    case Arr::Y: return offsetof(SdsCells, y);
    case Arr::Z: return offsetof(SdsCells, z);
    case Arr::Radius: return offsetof(SdsCells, radius);
    case Arr::Mass: return offsetof(SdsCells, mass);
    case Arr::Volume: return offsetof(SdsCells, volume);
    case Arr::Age: return offsetof(SdsCells, age);
    case Arr::Generation: return offsetof(SdsCells, generation);
    case Arr::Tissue: return offsetof(SdsCells, tissue);
    case Arr::OnBoundary: return offsetof(SdsCells, on_boundary);
    case Arr::Id: return offsetof(SdsCells, id);
    case Arr::Protein: return offsetof(SdsCells, protein);
    case Arr::State: return offsetof(SdsCells, state);
    case Arr::GenePrev: return offsetof(SdsCells, gene_prev);
    case Arr::NbrBegin: return offsetof(SdsCells, nbr_begin);
    case Arr::NbrIndex: return offsetof(SdsCells, nbr_index);
    case Arr::Output: break;
  }
  SDS_CHECK(false, "codegen: not a cell array");
}

bool per_k(Arr a) { return a == Arr::Protein || a == Arr::State || a == Arr::GenePrev; }

size_t output_offset(Out o, bool* is_per_k) {
  *is_per_k = true;
  switch (o) {
    case Out::GeneActivity: return offsetof(SdsOutputs, gene_activity);
    case Out::ProteinRate: return offsetof(SdsOutputs, protein_rate);
    case Out::Field: return offsetof(SdsOutputs, field);
    case Out::StateValue: return offsetof(SdsOutputs, state_value);
    case Out::StateSet: return offsetof(SdsOutputs, state_set);
    case Out::ProteinValue: return offsetof(SdsOutputs, protein_value);
    case Out::ProteinSet: return offsetof(SdsOutputs, protein_set);
    default: break;
  }
  *is_per_k = false;
  switch (o) {
    case Out::Growth: return offsetof(SdsOutputs, growth);
    case Out::MoveX: return offsetof(SdsOutputs, move_x);
    case Out::MoveY: return offsetof(SdsOutputs, move_y);
    case Out::MoveZ: return offsetof(SdsOutputs, move_z);
    case Out::Die: return offsetof(SdsOutputs, die);
    case Out::Divide: return offsetof(SdsOutputs, divide);
    case Out::DivideX: return offsetof(SdsOutputs, divide_x);
    case Out::DivideY: return offsetof(SdsOutputs, divide_y);
    case Out::DivideZ: return offsetof(SdsOutputs, divide_z);
    case Out::Become: return offsetof(SdsOutputs, become);
    default: break;
  }
  SDS_CHECK(false, "codegen: unknown output");
}

class Codegen {
 public:
  Codegen(const ir::Kernel& k, llvm::LLVMContext& ctx, llvm::Module& m)
      : k_(k), ctx_(ctx), m_(m), b_(ctx), f64_(b_.getDoubleTy()), i64_(b_.getInt64Ty()),
        i32_(b_.getInt32Ty()), i8_(b_.getInt8Ty()), i1_(b_.getInt1Ty()), ptr_(b_.getPtrTy()) {}

  void run(const std::string& symbol) {
    collect_slots();
    llvm::Function* body = make_body(symbol + ".body");
    make_entry(symbol, body);
  }

 private:
  const ir::Kernel& k_;
  llvm::LLVMContext& ctx_;
  llvm::Module& m_;
  llvm::IRBuilder<> b_;
  llvm::Type *f64_, *i64_, *i32_, *i8_, *i1_, *ptr_;
  std::map<Slot, unsigned> slots_;  // slot -> body argument number
  std::vector<Slot> slot_list_;
  // Body arguments after the arrays: params, time, dt, seed, step, begin, end.
  unsigned arg_params_ = 0;

  void need(Slot s) {
    if (slots_.count(s)) return;
    slots_[s] = static_cast<unsigned>(slot_list_.size());
    slot_list_.push_back(s);
  }

  void collect_slots() {
    for (const ir::Inst& in : k_.insts) {
      switch (in.op) {
        case Op::CellX: need({Arr::X}); break;
        case Op::CellY: need({Arr::Y}); break;
        case Op::CellZ: need({Arr::Z}); break;
        case Op::Radius: need({Arr::Radius}); break;
        case Op::Mass: need({Arr::Mass}); break;
        case Op::Volume: need({Arr::Volume}); break;
        case Op::Age: need({Arr::Age}); break;
        case Op::Generation: need({Arr::Generation}); break;
        case Op::Neighbours: need({Arr::NbrBegin}); break;
        case Op::OnBoundary: need({Arr::OnBoundary}); break;
        case Op::IsTissue: need({Arr::Tissue}); break;
        case Op::Random: need({Arr::Id}); break;
        case Op::Protein: need({Arr::Protein, Out::Growth, in.index}); break;
        case Op::State: need({Arr::State, Out::Growth, in.index}); break;
        case Op::GenePrev: need({Arr::GenePrev, Out::Growth, in.index}); break;
        case Op::NbrMean: case Op::NbrMax: case Op::NbrMin:
          need({Arr::NbrBegin});
          need({Arr::NbrIndex});
          need({Arr::Protein, Out::Growth, in.index});
          break;
        case Op::GradX: case Op::GradY: case Op::GradZ:
          need({Arr::NbrBegin});
          need({Arr::NbrIndex});
          need({Arr::Protein, Out::Growth, in.index});
          need({Arr::X});
          need({Arr::Y});
          if (k_.dimensions == 3) need({Arr::Z});
          break;
        default: break;
      }
    }
    for (const ir::Store& s : k_.stores) need({Arr::Output, s.out, s.index});
  }

  llvm::Type* elem_type(const Slot& s) {
    switch (s.arr) {
      case Arr::Generation: case Arr::Tissue: case Arr::NbrBegin: case Arr::NbrIndex: return i32_;
      case Arr::OnBoundary: return i8_;
      case Arr::Id: return i64_;
      case Arr::Output:
        if (s.out == Out::Become) return i32_;
        return ir::store_type(s.out) == ir::Type::Bool ? i8_ : f64_;
      default: return f64_;
    }
  }

  llvm::Function* make_body(const std::string& name) {
    std::vector<llvm::Type*> args(slot_list_.size(), ptr_);
    arg_params_ = static_cast<unsigned>(args.size());
    for (llvm::Type* t : {ptr_, f64_, f64_, i64_, i64_, i64_, i64_}) args.push_back(t);
    auto* fty = llvm::FunctionType::get(b_.getVoidTy(), args, false);
    auto* f = llvm::Function::Create(fty, llvm::Function::InternalLinkage, name, m_);
    for (unsigned a = 0; a <= arg_params_; ++a) {
      f->addParamAttr(a, llvm::Attribute::NoAlias);
      f->addParamAttr(a, llvm::Attribute::NoCapture);
    }
    f->addFnAttr(llvm::Attribute::NoUnwind);
    emit_loop(f);
    return f;
  }

  void make_entry(const std::string& name, llvm::Function* body) {
    auto* fty = llvm::FunctionType::get(b_.getVoidTy(), {ptr_, ptr_, ptr_, i64_, i64_}, false);
    auto* f = llvm::Function::Create(fty, llvm::Function::ExternalLinkage, name, m_);
    f->addFnAttr(llvm::Attribute::NoUnwind);
    llvm::Value *cells = f->getArg(0), *globals = f->getArg(1), *out = f->getArg(2);
    b_.SetInsertPoint(llvm::BasicBlock::Create(ctx_, "entry", f));
    auto load_ptr_at = [&](llvm::Value* base, size_t off) {
      return b_.CreateLoad(ptr_, b_.CreateConstInBoundsGEP1_64(i8_, base, off));
    };
    std::vector<llvm::Value*> args;
    for (const Slot& s : slot_list_) {
      llvm::Value* p;
      bool pk;
      if (s.arr == Arr::Output) {
        size_t off = output_offset(s.out, &pk);
        p = load_ptr_at(out, off);
      } else {
        pk = per_k(s.arr);
        p = load_ptr_at(cells, cells_offset(s.arr));
      }
      if (pk) p = b_.CreateLoad(ptr_, b_.CreateConstInBoundsGEP1_64(ptr_, p, static_cast<uint64_t>(s.index)));
      args.push_back(p);
    }
    args.push_back(load_ptr_at(globals, offsetof(SdsGlobals, params)));
    args.push_back(b_.CreateLoad(f64_, b_.CreateConstInBoundsGEP1_64(i8_, globals, offsetof(SdsGlobals, time))));
    args.push_back(b_.CreateLoad(f64_, b_.CreateConstInBoundsGEP1_64(i8_, globals, offsetof(SdsGlobals, dt))));
    args.push_back(b_.CreateLoad(i64_, b_.CreateConstInBoundsGEP1_64(i8_, globals, offsetof(SdsGlobals, seed))));
    args.push_back(b_.CreateLoad(i64_, b_.CreateConstInBoundsGEP1_64(i8_, globals, offsetof(SdsGlobals, step))));
    args.push_back(f->getArg(3));
    args.push_back(f->getArg(4));
    b_.CreateCall(body, args);
    b_.CreateRetVoid();
  }

  // --- the loop over cells ---
  llvm::Function* f_ = nullptr;
  llvm::Value* i_ = nullptr;  // the cell index (i64)
  std::vector<llvm::Value*> v_;
  // (op, protein, guard) -> value, so grad's components share one loop.
  std::map<std::tuple<Op, int32_t, ir::Value>, llvm::Value*> nbr_cache_;
  ir::Value guard_ = ir::kNone;

  llvm::Value* arg(const Slot& s) { return f_->getArg(slots_.at(s)); }
  llvm::Value* load(const Slot& s, llvm::Value* idx) {
    llvm::Type* t = elem_type(s);
    return b_.CreateLoad(t, b_.CreateInBoundsGEP(t, arg(s), idx));
  }
  llvm::Value* load_cell(Arr a, int32_t index = 0) { return load({a, Out::Growth, index}, i_); }

  // --- stages: loop fission around neighbour loops ---
  // A neighbour reduction is an inner loop with branches, which stops LLVM
  // from vectorising the loop over cells. So the cell loop is split, per chunk
  // of kChunk cells, into stages: even stages are straight-line (they
  // vectorise, with libmvec for exp/log/pow); odd stages run the neighbour
  // loops. Values that cross stages go through small stack arrays; constants
  // and params are computed once, and plain loads of cell data are repeated in
  // each stage that needs them rather than spilled.
  static constexpr int64_t kChunk = 256;
  std::vector<int> stage_;
  std::vector<bool> spill_;
  std::vector<llvm::Value*> scratch_, uniform_;
  int max_stage_ = 0, cur_stage_ = 0;
  llvm::Value* chunk_base_ = nullptr;
  std::map<ir::Value, llvm::Value*> loop_memo_;  // remat leaves and spilled loads, per stage loop

  static bool is_nbr(Op op) { return op >= Op::NbrMean && op <= Op::GradZ; }
  static bool is_uniform(Op op) { return op == Op::Const || op == Op::Param || op == Op::Time || op == Op::Dt; }
  static bool is_remat(Op op) { return ir::arity(op) == 0 && !is_nbr(op) && !is_uniform(op); }
  bool staged(ir::Value x) const {
    Op op = k_.insts[static_cast<size_t>(x)].op;
    return !is_uniform(op) && !is_remat(op);
  }

  void plan_stages() {
    size_t n = k_.insts.size();
    stage_.assign(n, 0);
    spill_.assign(n, false);
    max_stage_ = 0;
    for (size_t i = 0; i < n; ++i) {
      const ir::Inst& in = k_.insts[i];
      if (!staged(static_cast<ir::Value>(i))) continue;
      int s = 0;
      for (ir::Value o : {in.a, in.b, in.c})
        if (o != ir::kNone && staged(o)) s = std::max(s, stage_[static_cast<size_t>(o)]);
      if (is_nbr(in.op)) s = s % 2 == 0 ? s + 1 : s + 2;
      else if (s % 2 == 1) s += 1;
      stage_[i] = s;
      max_stage_ = std::max(max_stage_, s);
    }
    for (size_t i = 0; i < n; ++i) {
      const ir::Inst& in = k_.insts[i];
      if (!staged(static_cast<ir::Value>(i))) continue;
      for (ir::Value o : {in.a, in.b, in.c})
        if (o != ir::kNone && staged(o) && stage_[static_cast<size_t>(o)] != stage_[i]) spill_[static_cast<size_t>(o)] = true;
    }
  }

  int store_stage(const ir::Store& st) const { return staged(st.value) ? stage_[static_cast<size_t>(st.value)] : 0; }

  // Emits `for (i = lo; i < hi; ++i) body()`, assuming lo < hi.
  template <class Body>
  void cell_loop(llvm::Value* lo, llvm::Value* hi, const char* name, Body body) {
    llvm::BasicBlock* pre = b_.GetInsertBlock();
    auto* loop = llvm::BasicBlock::Create(ctx_, name, f_);
    auto* done = llvm::BasicBlock::Create(ctx_, std::string(name) + ".done", f_);
    b_.CreateBr(loop);
    b_.SetInsertPoint(loop);
    auto* phi = b_.CreatePHI(i64_, 2, "i");
    phi->addIncoming(lo, pre);
    i_ = phi;
    loop_memo_.clear();
    nbr_cache_.clear();
    body();
    llvm::Value* next = b_.CreateAdd(phi, llvm::ConstantInt::get(i64_, 1), "i.next", true, true);
    phi->addIncoming(next, b_.GetInsertBlock());
    b_.CreateCondBr(b_.CreateICmpSLT(next, hi), loop, done);
    b_.SetInsertPoint(done);
  }

  void stage_body(int s) {
    cur_stage_ = s;
    for (size_t n = 0; n < k_.insts.size(); ++n) {
      if (!staged(static_cast<ir::Value>(n)) || stage_[n] != s) continue;
      v_[n] = inst(k_.insts[n]);
      if (spill_[n]) b_.CreateStore(to_memory(v_[n]), scratch_slot(static_cast<ir::Value>(n)));
    }
    for (const ir::Store& st : k_.stores)
      if (store_stage(st) == s) store(st);
  }

  llvm::Value* to_memory(llvm::Value* v) { return v->getType() == i1_ ? b_.CreateZExt(v, i8_) : v; }

  llvm::Value* scratch_slot(ir::Value x) {
    llvm::Type* t = k_.insts[static_cast<size_t>(x)].type == ir::Type::Bool ? i8_ : f64_;
    llvm::Value* li = b_.CreateSub(i_, chunk_base_);
    return b_.CreateInBoundsGEP(t, scratch_[static_cast<size_t>(x)], li);
  }

  void emit_loop(llvm::Function* f) {
    f_ = f;
    plan_stages();
    llvm::Value* begin = f->getArg(arg_params_ + 5);
    llvm::Value* end = f->getArg(arg_params_ + 6);
    auto* entry = llvm::BasicBlock::Create(ctx_, "entry", f);
    auto* exit = llvm::BasicBlock::Create(ctx_, "exit", f);
    auto* start = llvm::BasicBlock::Create(ctx_, "start", f);
    b_.SetInsertPoint(entry);
    v_.assign(k_.insts.size(), nullptr);
    uniform_.assign(k_.insts.size(), nullptr);
    scratch_.assign(k_.insts.size(), nullptr);
    for (size_t n = 0; n < k_.insts.size(); ++n)
      if (is_uniform(k_.insts[n].op)) uniform_[n] = inst(k_.insts[n]);
    for (size_t n = 0; n < k_.insts.size(); ++n)
      if (spill_[n]) {
        llvm::Type* t = k_.insts[n].type == ir::Type::Bool ? i8_ : f64_;
        scratch_[n] = b_.CreateAlloca(llvm::ArrayType::get(t, kChunk));
      }
    b_.CreateCondBr(b_.CreateICmpSLT(begin, end), start, exit);
    b_.SetInsertPoint(start);
    if (max_stage_ == 0) {
      // No neighbour loop: one straight loop over all cells.
      chunk_base_ = begin;
      cell_loop(begin, end, "cell", [&] { stage_body(0); });
      b_.CreateBr(exit);
    } else {
      llvm::BasicBlock* pre = b_.GetInsertBlock();
      auto* chunk = llvm::BasicBlock::Create(ctx_, "chunk", f_);
      b_.CreateBr(chunk);
      b_.SetInsertPoint(chunk);
      auto* c = b_.CreatePHI(i64_, 2, "chunk.begin");
      c->addIncoming(begin, pre);
      llvm::Value* c_end = b_.CreateAdd(c, llvm::ConstantInt::get(i64_, kChunk));
      llvm::Value* hi = b_.CreateSelect(b_.CreateICmpSLT(c_end, end), c_end, end);
      chunk_base_ = c;
      for (int s = 0; s <= max_stage_; ++s) cell_loop(c, hi, s % 2 ? "nbr.stage" : "stage", [&] { stage_body(s); });
      c->addIncoming(c_end, b_.GetInsertBlock());
      b_.CreateCondBr(b_.CreateICmpSLT(c_end, end), chunk, exit);
    }
    b_.SetInsertPoint(exit);
    b_.CreateRetVoid();
  }

  llvm::Value* V(ir::Value x) {
    size_t n = static_cast<size_t>(x);
    if (uniform_[n]) return uniform_[n];
    if (staged(x) && stage_[n] == cur_stage_ && v_[n]) return v_[n];
    auto memo = loop_memo_.find(x);
    if (memo != loop_memo_.end()) return memo->second;
    llvm::Value* v;
    if (!staged(x)) {
      v = inst(k_.insts[n]);  // a plain load of cell data: repeat it here
    } else {
      SDS_CHECK(spill_[n], "codegen: a value crosses stages without a spill slot");
      bool is_bool = k_.insts[n].type == ir::Type::Bool;
      v = b_.CreateLoad(is_bool ? i8_ : f64_, scratch_slot(x));
      if (is_bool) v = b_.CreateICmpNE(v, b_.getInt8(0));
    }
    loop_memo_[x] = v;
    return v;
  }

  llvm::Value* c64(double d) { return llvm::ConstantFP::get(f64_, d); }

  llvm::Value* intrinsic(llvm::Intrinsic::ID id, std::vector<llvm::Value*> args) {
    return b_.CreateIntrinsic(id, {f64_}, args);
  }

  llvm::Value* inst(const ir::Inst& in) {
    switch (in.op) {
      case Op::Const:
        return in.type == ir::Type::Bool ? static_cast<llvm::Value*>(b_.getInt1(in.imm != 0)) : c64(in.imm);
      case Op::Param:
        return b_.CreateLoad(f64_, b_.CreateConstInBoundsGEP1_64(f64_, f_->getArg(arg_params_),
                                                                 static_cast<uint64_t>(in.index)));
      case Op::Time: return f_->getArg(arg_params_ + 1);
      case Op::Dt: return f_->getArg(arg_params_ + 2);
      case Op::CellX: return load_cell(Arr::X);
      case Op::CellY: return load_cell(Arr::Y);
      case Op::CellZ: return load_cell(Arr::Z);
      case Op::Radius: return load_cell(Arr::Radius);
      case Op::Mass: return load_cell(Arr::Mass);
      case Op::Volume: return load_cell(Arr::Volume);
      case Op::Age: return load_cell(Arr::Age);
      case Op::Generation: return b_.CreateSIToFP(load_cell(Arr::Generation), f64_);
      case Op::Neighbours: {
        auto [b, e] = nbr_range();
        return b_.CreateSIToFP(b_.CreateSub(e, b), f64_);
      }
      case Op::OnBoundary: return b_.CreateICmpNE(load_cell(Arr::OnBoundary), b_.getInt8(0));
      case Op::Protein: return load_cell(Arr::Protein, in.index);
      case Op::State: return load_cell(Arr::State, in.index);
      case Op::GenePrev: return load_cell(Arr::GenePrev, in.index);
      case Op::IsTissue: return b_.CreateICmpEQ(load_cell(Arr::Tissue), b_.getInt32(static_cast<uint32_t>(in.index)));
      case Op::Random: return random(static_cast<uint64_t>(in.index));
      case Op::NbrMean: case Op::NbrMax: case Op::NbrMin:
      case Op::GradX: case Op::GradY: case Op::GradZ:
        return guarded_neighbour(in);
      case Op::Neg: return b_.CreateFNeg(V(in.a));
      case Op::Add: return b_.CreateFAdd(V(in.a), V(in.b));
      case Op::Sub: return b_.CreateFSub(V(in.a), V(in.b));
      case Op::Mul: return b_.CreateFMul(V(in.a), V(in.b));
      case Op::Div: return b_.CreateFDiv(V(in.a), V(in.b));
      case Op::Pow: return intrinsic(llvm::Intrinsic::pow, {V(in.a), V(in.b)});
      // min/max exactly as ir::apply: b < a ? b : a and a < b ? b : a.
      case Op::Min: return b_.CreateSelect(b_.CreateFCmpOLT(V(in.b), V(in.a)), V(in.b), V(in.a));
      case Op::Max: return b_.CreateSelect(b_.CreateFCmpOLT(V(in.a), V(in.b)), V(in.b), V(in.a));
      case Op::Abs: return intrinsic(llvm::Intrinsic::fabs, {V(in.a)});
      case Op::Exp: return intrinsic(llvm::Intrinsic::exp, {V(in.a)});
      case Op::Log: return intrinsic(llvm::Intrinsic::log, {V(in.a)});
      case Op::Sqrt: return intrinsic(llvm::Intrinsic::sqrt, {V(in.a)});
      case Op::Sin: return intrinsic(llvm::Intrinsic::sin, {V(in.a)});
      case Op::Cos: return intrinsic(llvm::Intrinsic::cos, {V(in.a)});
      case Op::Floor: return intrinsic(llvm::Intrinsic::floor, {V(in.a)});
      case Op::Lt: return b_.CreateFCmpOLT(V(in.a), V(in.b));
      case Op::Le: return b_.CreateFCmpOLE(V(in.a), V(in.b));
      case Op::Gt: return b_.CreateFCmpOGT(V(in.a), V(in.b));
      case Op::Ge: return b_.CreateFCmpOGE(V(in.a), V(in.b));
      case Op::Eq: return b_.CreateFCmpOEQ(V(in.a), V(in.b));
      case Op::Ne: return b_.CreateFCmpUNE(V(in.a), V(in.b));
      case Op::And: return b_.CreateAnd(V(in.a), V(in.b));
      case Op::Or: return b_.CreateOr(V(in.a), V(in.b));
      case Op::Not: return b_.CreateNot(V(in.a));
      case Op::Select: return b_.CreateSelect(V(in.a), V(in.b), V(in.c));
      case Op::BoolToF64: return b_.CreateSelect(V(in.a), c64(1), c64(0));
    }
    SDS_CHECK(false, "codegen: unknown instruction");
  }

  void store(const ir::Store& s) {
    Slot slot{Arr::Output, s.out, s.index};
    llvm::Value* v = V(s.value);
    if (s.out == Out::Become) v = b_.CreateFPToSI(v, i32_);
    else if (ir::store_type(s.out) == ir::Type::Bool) v = b_.CreateZExt(v, i8_);
    b_.CreateStore(v, b_.CreateInBoundsGEP(elem_type(slot), arg(slot), i_));
  }

  // sds_random of runtime/abi/sds_kernel.h, inline.
  llvm::Value* mix(llvm::Value* z) {
    auto k = [&](uint64_t c) { return llvm::ConstantInt::get(i64_, c); };
    z = b_.CreateMul(b_.CreateXor(z, b_.CreateLShr(z, k(30))), k(0xbf58476d1ce4e5b9ULL));
    z = b_.CreateMul(b_.CreateXor(z, b_.CreateLShr(z, k(27))), k(0x94d049bb133111ebULL));
    return b_.CreateXor(z, b_.CreateLShr(z, k(31)));
  }

  llvm::Value* random(uint64_t site) {
    auto k = [&](uint64_t c) { return llvm::ConstantInt::get(i64_, c); };
    llvm::Value* seed = f_->getArg(arg_params_ + 3);
    llvm::Value* step = f_->getArg(arg_params_ + 4);
    llvm::Value* h = mix(b_.CreateXor(seed, k(0x9e3779b97f4a7c15ULL)));
    h = mix(b_.CreateXor(h, b_.CreateMul(load_cell(Arr::Id), k(0xd1b54a32d192ed03ULL))));
    h = mix(b_.CreateXor(h, b_.CreateMul(step, k(0xaef17502108ef2d9ULL))));
    h = mix(b_.CreateXor(h, k(site * 0xf58476d1ce4e5b9bULL)));
    return b_.CreateFMul(b_.CreateUIToFP(b_.CreateLShr(h, k(11)), f64_), c64(1.0 / 9007199254740992.0));
  }

  std::pair<llvm::Value*, llvm::Value*> nbr_range() {
    Slot s{Arr::NbrBegin};
    llvm::Value* b = load(s, i_);
    llvm::Value* e = load(s, b_.CreateAdd(i_, llvm::ConstantInt::get(i64_, 1)));
    return {b, e};
  }

  // Emits `for k in [b, e)` with accumulators; body(k, j, accs) returns the
  // next accumulators (j is the neighbour's cell index). Returns final values.
  template <class Body>
  std::vector<llvm::Value*> nbr_loop(std::vector<llvm::Value*> init, Body body) {
    auto [b, e] = nbr_range();
    llvm::BasicBlock* pre = b_.GetInsertBlock();
    auto* lp = llvm::BasicBlock::Create(ctx_, "nbr", f_);
    auto* done = llvm::BasicBlock::Create(ctx_, "nbr.done", f_);
    b_.CreateCondBr(b_.CreateICmpSLT(b, e), lp, done);
    b_.SetInsertPoint(lp);
    auto* k = b_.CreatePHI(i32_, 2, "k");
    k->addIncoming(b, pre);
    std::vector<llvm::PHINode*> accs;
    std::vector<llvm::Value*> cur;
    for (llvm::Value* v : init) {
      auto* p = b_.CreatePHI(v->getType(), 2);
      p->addIncoming(v, pre);
      accs.push_back(p);
      cur.push_back(p);
    }
    llvm::Value* j = b_.CreateSExt(load({Arr::NbrIndex}, b_.CreateSExt(k, i64_)), i64_);
    std::vector<llvm::Value*> next = body(j, cur);
    llvm::Value* k1 = b_.CreateAdd(k, b_.getInt32(1));
    llvm::BasicBlock* latch = b_.GetInsertBlock();
    k->addIncoming(k1, latch);
    for (size_t a = 0; a < accs.size(); ++a) accs[a]->addIncoming(next[a], latch);
    b_.CreateCondBr(b_.CreateICmpSLT(k1, e), lp, done);
    b_.SetInsertPoint(done);
    std::vector<llvm::Value*> out;
    for (size_t a = 0; a < init.size(); ++a) {
      auto* p = b_.CreatePHI(init[a]->getType(), 2);
      p->addIncoming(init[a], pre);
      p->addIncoming(next[a], latch);
      out.push_back(p);
    }
    // The count of neighbours, for mean and for the empty case.
    out.push_back(b_.CreateSub(e, b));
    return out;
  }

  // A neighbour loop under a guard runs in a conditional block; the result is
  // 0 where the guard is false (ir.h).
  llvm::Value* guarded_neighbour(const ir::Inst& in) {
    auto key = std::make_tuple(in.op, in.index, in.a);
    if (nbr_cache_.count(key)) return nbr_cache_[key];
    bool is_grad = in.op == Op::GradX || in.op == Op::GradY || in.op == Op::GradZ;
    guard_ = in.a;
    if (in.a == ir::kNone) return is_grad ? grad(in.op, in.index)[0] : reduce(in.op, in.index);
    llvm::BasicBlock* pre = b_.GetInsertBlock();
    auto* then = llvm::BasicBlock::Create(ctx_, "guarded", f_);
    auto* merge = llvm::BasicBlock::Create(ctx_, "guarded.done", f_);
    b_.CreateCondBr(V(in.a), then, merge);
    b_.SetInsertPoint(then);
    std::vector<llvm::Value*> vals;
    std::vector<Op> ops;
    if (is_grad) {
      vals = grad(in.op, in.index);
      ops = {Op::GradX, Op::GradY, Op::GradZ};
    } else {
      vals = {reduce(in.op, in.index)};
      ops = {in.op};
    }
    llvm::BasicBlock* then_end = b_.GetInsertBlock();
    b_.CreateBr(merge);
    b_.SetInsertPoint(merge);
    for (size_t c = 0; c < vals.size(); ++c) {
      auto* phi = b_.CreatePHI(f64_, 2);
      phi->addIncoming(c64(0), pre);
      phi->addIncoming(vals[c], then_end);
      nbr_cache_[std::make_tuple(ops[c], in.index, in.a)] = phi;
    }
    return nbr_cache_.at(key);
  }

  llvm::Value* reduce(Op op, int32_t p) {
    auto key = std::make_tuple(op, p, guard_);
    Slot P{Arr::Protein, Out::Growth, p};
    double init = op == Op::NbrMean ? 0.0 : op == Op::NbrMax ? -HUGE_VAL : HUGE_VAL;
    auto res = nbr_loop({c64(init)}, [&](llvm::Value* j, const std::vector<llvm::Value*>& acc) {
      llvm::Value* v = load(P, j);
      llvm::Value* a = acc[0];
      if (op == Op::NbrMean) return std::vector<llvm::Value*>{b_.CreateFAdd(a, v)};
      if (op == Op::NbrMax) return std::vector<llvm::Value*>{b_.CreateSelect(b_.CreateFCmpOLT(a, v), v, a)};
      return std::vector<llvm::Value*>{b_.CreateSelect(b_.CreateFCmpOLT(v, a), v, a)};
    });
    llvm::Value* count = res[1];
    llvm::Value* own = load(P, i_);
    llvm::Value* value = res[0];
    if (op == Op::NbrMean) value = b_.CreateFDiv(value, b_.CreateSIToFP(count, f64_));
    llvm::Value* r = b_.CreateSelect(b_.CreateICmpEQ(count, b_.getInt32(0)), own, value);
    if (guard_ == ir::kNone) nbr_cache_[key] = r;
    return r;
  }

  // All components of grad(P) in one loop; returns {x, y, z} with `op`'s first.
  std::vector<llvm::Value*> grad(Op op, int32_t p) {
    bool three = k_.dimensions == 3;
    Slot P{Arr::Protein, Out::Growth, p};
    llvm::Value* own = load(P, i_);
    llvm::Value* xi = load_cell(Arr::X);
    llvm::Value* yi = load_cell(Arr::Y);
    llvm::Value* zi = three ? load_cell(Arr::Z) : nullptr;
    std::vector<llvm::Value*> init{c64(0), c64(0)};
    if (three) init.push_back(c64(0));
    auto res = nbr_loop(init, [&](llvm::Value* j, const std::vector<llvm::Value*>& acc) {
      llvm::Value* dx = b_.CreateFSub(load({Arr::X}, j), xi);
      llvm::Value* dy = b_.CreateFSub(load({Arr::Y}, j), yi);
      llvm::Value* dz = three ? b_.CreateFSub(load({Arr::Z}, j), zi) : c64(0);
      // Same operation order as the interpreter: dx*dx + dy*dy + dz*dz.
      llvm::Value* len2 = b_.CreateFAdd(b_.CreateFAdd(b_.CreateFMul(dx, dx), b_.CreateFMul(dy, dy)), b_.CreateFMul(dz, dz));
      llvm::Value* len = intrinsic(llvm::Intrinsic::sqrt, {len2});
      llvm::Value* ok = b_.CreateFCmpOGT(len, c64(0));
      llvm::Value* w = b_.CreateFDiv(b_.CreateFSub(load(P, j), own), len);
      std::vector<llvm::Value*> next;
      llvm::Value* d[3] = {dx, dy, dz};
      for (size_t c = 0; c < acc.size(); ++c)
        next.push_back(b_.CreateSelect(ok, b_.CreateFAdd(acc[c], b_.CreateFMul(w, d[c])), acc[c]));
      return next;
    });
    std::vector<llvm::Value*> comps{res[0], res[1], three ? res[2] : c64(0)};
    if (guard_ == ir::kNone) {
      nbr_cache_[std::make_tuple(Op::GradX, p, ir::kNone)] = comps[0];
      nbr_cache_[std::make_tuple(Op::GradY, p, ir::kNone)] = comps[1];
      nbr_cache_[std::make_tuple(Op::GradZ, p, ir::kNone)] = comps[2];
      size_t first = op == Op::GradX ? 0 : op == Op::GradY ? 1 : 2;
      return {comps[first]};
    }
    return comps;
  }
};

}  // namespace

std::unique_ptr<llvm::Module> codegen(const ir::Kernel& k, const std::string& symbol, llvm::LLVMContext& ctx) {
  auto m = std::make_unique<llvm::Module>("sds." + k.name, ctx);
  Codegen(k, ctx, *m).run(symbol);
  return m;
}

std::string optimize(llvm::Module& m, llvm::TargetMachine& tm, int opt_level) {
  std::string err;
  llvm::raw_string_ostream os(err);
  if (llvm::verifyModule(m, &os)) return "the generated LLVM IR does not verify: " + os.str();
  m.setDataLayout(tm.createDataLayout());
  m.setTargetTriple(tm.getTargetTriple().str());
  // Target CPU and features on every function, so the vectoriser's cost model
  // sees the machine's vector units.
  for (llvm::Function& f : m) {
    if (f.isDeclaration()) continue;
    f.addFnAttr("target-cpu", tm.getTargetCPU());
    f.addFnAttr("target-features", tm.getTargetFeatureString());
  }
  if (opt_level <= 0) return "";
  llvm::LoopAnalysisManager lam;
  llvm::FunctionAnalysisManager fam;
  llvm::CGSCCAnalysisManager cgam;
  llvm::ModuleAnalysisManager mam;
  llvm::PipelineTuningOptions pto;
  pto.LoopVectorization = true;
  pto.SLPVectorization = true;
  llvm::PassBuilder pb(&tm, pto);
  // glibc's libmvec gives vector exp/log/pow/sin/cos to the loop vectoriser.
  llvm::TargetLibraryInfoImpl tlii(tm.getTargetTriple());
  tlii.addVectorizableFunctionsFromVecLib(llvm::TargetLibraryInfoImpl::LIBMVEC_X86, tm.getTargetTriple());
  fam.registerPass([&] { return llvm::TargetLibraryAnalysis(tlii); });
  pb.registerModuleAnalyses(mam);
  pb.registerCGSCCAnalyses(cgam);
  pb.registerFunctionAnalyses(fam);
  pb.registerLoopAnalyses(lam);
  pb.crossRegisterProxies(lam, fam, cgam, mam);
  llvm::OptimizationLevel level = opt_level == 1 ? llvm::OptimizationLevel::O1
                                  : opt_level == 2 ? llvm::OptimizationLevel::O2
                                                   : llvm::OptimizationLevel::O3;
  llvm::ModulePassManager mpm = pb.buildPerModuleDefaultPipeline(level);
  mpm.run(m, mam);
  return "";
}

}  // namespace sds
