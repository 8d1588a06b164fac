// libFuzzer target for the front end: the input bytes are a genome. Anything
// sdsc would report as an internal error (exit 4), any exception, crash,
// sanitizer report, leak or hang is a finding. Without SDS_LIBFUZZER this file
// only provides run_one(), which the corpus replay test drives.
#include "fuzz_frontend.h"

#include <pthread.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <new>
#include <optional>
#include <string>

#include "ast/ast.h"
#include "driver/driver.h"
#include "model/model.h"
#include "support/diagnostics.h"
#include "support/stack.h"

#ifndef SDS_FUZZ_ROOT
#error "SDS_FUZZ_ROOT (the directory relative imports are resolved from) must be defined"
#endif
#ifndef SDS_FUZZ_STDLIB
#error "SDS_FUZZ_STDLIB (the standard library directory) must be defined"
#endif

namespace sds::fuzz {

namespace {

// --- oracles beyond "no crash": what a checked model and a diagnostic promise ---

struct ModelCheck {
  const model::Model& m;
  std::string problem;

  void fail(const std::string& what) {
    if (problem.empty()) problem = what;
  }
  void index(int32_t i, size_t n, const char* what) {
    if (i < 0 || static_cast<size_t>(i) >= n)
      fail(std::string("checked model: ") + what + " index " + std::to_string(i) + " out of range (" +
           std::to_string(n) + ")");
  }
  void expr(const model::Expr& e, const char* where) {
    using model::Op;
    using model::Type;
    if (e.type == Type::Error) return fail(std::string("checked model: an error-typed expression in ") + where);
    // (A library is checked for both dimensions: only a runnable genome has one.)
    if (m.runnable && m.world.dimensions == 2 && e.op == Op::Vec && e.kids.size() == 3)
      fail(std::string("checked model: a 3-component vector in a 2D genome, in ") + where);
    size_t want = SIZE_MAX;
    switch (e.op) {
      case Op::Param: index(e.index, m.params.size(), "param"); want = 0; break;
      case Op::Protein: index(e.index, m.proteins.size(), "protein"); want = 0; break;
      case Op::State: index(e.index, m.states.size(), "state"); want = 0; break;
      case Op::Field: index(e.index, m.fields.size(), "field"); want = 0; break;
      case Op::GeneActivity:
      case Op::GeneOn: index(e.index, m.genes.size(), "gene"); want = 0; break;
      case Op::IsTissue: index(e.index, m.tissues.size(), "tissue"); want = 0; break;
      case Op::Const: case Op::Cell: want = 0; break;
      case Op::Vec:
        if (e.kids.size() != 2 && e.kids.size() != 3) fail("checked model: a vector with " + std::to_string(e.kids.size()) + " components");
        break;
      case Op::Component:
        want = 1;
        if (e.component < 0 || e.component > 2) fail("checked model: component " + std::to_string(e.component));
        if (!e.kids.empty() && e.kids[0].type != Type::Vec) fail("checked model: a component of a non-vector");
        break;
      case Op::Neg: case Op::Not: want = 1; break;
      case Op::In: want = 3; break;
      case Op::Call:
        switch (e.fn) {
          case model::Builtin::Grad: case model::Builtin::Mean: case model::Builtin::MaxNeighbour:
          case model::Builtin::MinNeighbour:
            index(e.index, m.proteins.size(), "neighbour builtin's protein");
            break;
          case model::Builtin::Random:
            if (e.call_site < 0 || e.call_site >= m.random_sites) fail("checked model: random() call site out of range");
            break;
          default: break;
        }
        break;
      default: want = 2; break;  // the binary operators
    }
    if (want != SIZE_MAX && e.kids.size() != want)
      fail(std::string("checked model: operator ") + model::to_string(e.op) + " with " + std::to_string(e.kids.size()) +
           " operands in " + where);
    for (const model::Expr& k : e.kids) expr(k, where);
  }
  // A constant expression must evaluate (lowering and the runtime's set-up do).
  void constant(const model::Expr& e, const char* where) {
    expr(e, where);
    if (problem.empty()) (void)model::eval_const(e, model::default_params(m));  // throws InternalError if not
  }

  void run() {
    for (const auto& p : m.params) {
      if (p.type == model::Type::Error || p.type == model::Type::Vec) fail("checked model: param '" + p.name + "' has no usable type");
      if (p.has_range && !(p.lo <= p.value && p.value <= p.hi)) fail("checked model: param '" + p.name + "' outside its range");
    }
    for (const auto& p : m.proteins) {
      constant(p.diffusion, "a protein's diffusion");
      constant(p.decay, "a protein's decay");
    }
    for (const auto& s : m.states) constant(s.init, "a state's initial value");
    for (const auto& f : m.fields) expr(f.value, "a field");
    for (const auto& g : m.genes) {
      if (g.activation != model::Activation::Always) expr(g.condition, "a gene's activation");
      for (const auto& a : g.actions) {
        using K = model::ActionKind;
        if (a.kind == K::Produce || a.kind == K::Consume) index(a.target, m.proteins.size(), "produced protein");
        if (a.kind == K::Become) index(a.target, m.tissues.size(), "tissue to become");
        if (a.kind == K::Set)
          index(a.target, a.set_target == model::SetTarget::State ? m.states.size() : m.proteins.size(), "set target");
        if (a.kind == K::Produce || a.kind == K::Consume || a.kind == K::Grow || a.kind == K::Set) expr(a.value, "an action's value");
        if (a.dir != model::DirKind::None) expr(a.direction, "a direction");
        if (a.kind == K::Move) expr(a.speed, "a speed");
      }
    }
    if (m.runnable) {
      if (m.world.dimensions != 2 && m.world.dimensions != 3) fail("checked model: world.dimensions is not 2 or 3");
      if (!(m.world.dt > 0)) fail("checked model: world.dt is not > 0");
      if (m.shape.cells < 1) fail("checked model: the embryo has no cells");
      if (m.tissues.empty() && !m.embryo.empty()) {
        for (const auto& r : m.embryo)
          if (r.kind == model::EmbryoRuleKind::Tissue) fail("checked model: an embryo tissue rule with no tissues");
      }
      for (const auto& r : m.embryo) {
        if (r.kind == model::EmbryoRuleKind::Tissue) index(r.target, m.tissues.size(), "embryo tissue");
        if (r.kind == model::EmbryoRuleKind::SetState) index(r.target, m.states.size(), "embryo state");
        if (r.kind == model::EmbryoRuleKind::SetProtein) index(r.target, m.proteins.size(), "embryo protein");
        if (r.kind != model::EmbryoRuleKind::Tissue) expr(r.value, "an embryo value");
        expr(r.where, "an embryo 'where'");
      }
    }
  }
};

// Every position a diagnostic points at is inside its file.
std::string check_positions(const Diagnostics& diags) {
  auto ok = [&](const SourceRange& r) -> std::string {
    if (r.file == kNoFile) return r.begin.line == 0 ? "" : "a position without a file";
    if (static_cast<size_t>(r.file) >= diags.sources().size()) return "a diagnostic in an unknown file";
    if (r.begin.line == 0) return "";
    const SourceFile& f = diags.sources().file(r.file);
    if (r.begin.line < 1 || static_cast<size_t>(r.begin.line) > f.line_starts.size())
      return "line " + std::to_string(r.begin.line) + " of a file with " + std::to_string(f.line_starts.size());
    size_t len = utf8_length(f.line(r.begin.line));
    if (r.begin.col < 1 || static_cast<size_t>(r.begin.col) > len + 1)
      return "column " + std::to_string(r.begin.col) + " of a line of " + std::to_string(len) + " characters";
    if (r.end.line < r.begin.line || (r.end.line == r.begin.line && r.end.col < r.begin.col))
      return "a range that ends before it begins";
    return "";
  };
  for (const Diagnostic& d : diags.sorted()) {
    std::string bad = ok(d.range);
    for (const DiagNote& n : d.notes)
      if (bad.empty()) bad = ok(n.range);
    if (!bad.empty()) return "diagnostic '" + d.message + "' points at " + bad;
    if (d.message.empty()) return "a diagnostic with no message";
  }
  return "";
}

std::string check_one(const std::string& text) {
  DriverOptions opt;
  opt.paths.stdlib_dirs = {SDS_FUZZ_STDLIB};
  opt.max_file_bytes = 8u << 20;  // imports of big files only slow the fuzzer down
  Driver d(opt);
  // A virtual file in a directory with a few libraries, so relative imports
  // such as `import "lib/thorn.genome"` in the seeds resolve; nothing is written.
  const std::string path = std::string(SDS_FUZZ_ROOT) + "/input.genome";
  const ast::File* f = d.parse_text(path, text);
  if (f) {
    std::string ast = ast::print(*f, d.sources());
    if (ast.empty()) return "the AST of a parsed file printed as nothing";
  }
  std::optional<model::Model> m = d.check_ast(f, path);
  bool ok = m.has_value();
  bool errors = d.diagnostics().has_errors();
  if (ok == errors) return ok ? "check succeeded with errors reported" : "check failed without reporting an error";
  if (!f && !errors) return "parse failed without reporting an error";
  if (m) {
    ModelCheck mc{*m, ""};
    mc.run();
    if (!mc.problem.empty()) return mc.problem;
  }
  if (std::string bad = check_positions(d.diagnostics()); !bad.empty()) return bad;
  RenderOptions ro;
  ro.error_limit = 50;
  std::string text_out = d.diagnostics().render_text(ro);
  ro.color = true;
  ro.error_limit = 0;
  d.diagnostics().render_text(ro);
  std::string json = d.diagnostics().render_json();
  if (errors && text_out.find("error:") == std::string::npos) return "errors reported but none rendered";
  if (json.empty() || json.front() != '{') return "JSON diagnostics are not an object";
  return "";
}

}  // namespace

// One long-lived thread with the stack sdsc gives the compiler (512 MiB, see
// guarded() in cli/sdsc.cpp) runs every input: a fresh thread per input, as
// run_with_stack makes, costs more than the parse itself under ASan.
class BigStackWorker {
 public:
  BigStackWorker() {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, size_t{512} << 20);
    started_ = pthread_create(&thread_, &attr, &BigStackWorker::loop, this) == 0;
    pthread_attr_destroy(&attr);
  }
  // Runs fn on the worker and waits for it (on this thread if none started).
  void run(const std::function<void()>& fn) {
    if (!started_) {
      run_with_stack(size_t{512} << 20, fn);
      return;
    }
    std::unique_lock<std::mutex> lock(mu_);
    job_ = &fn;
    cv_.notify_all();
    cv_.wait(lock, [&] { return job_ == nullptr; });
  }

 private:
  static void* loop(void* self) {
    auto* w = static_cast<BigStackWorker*>(self);
    std::unique_lock<std::mutex> lock(w->mu_);
    for (;;) {
      w->cv_.wait(lock, [&] { return w->job_ != nullptr; });
      (*w->job_)();  // never throws: run_one catches everything inside
      w->job_ = nullptr;
      w->cv_.notify_all();
    }
    return nullptr;
  }
  pthread_t thread_{};
  bool started_ = false;
  std::mutex mu_;
  std::condition_variable cv_;
  const std::function<void()>* job_ = nullptr;
};

std::string run_one(const uint8_t* data, size_t size) {
  static BigStackWorker* worker = new BigStackWorker;  // lives as long as the process
  std::string text(reinterpret_cast<const char*>(data), size);
  std::string problem;
  worker->run([&] {
    try {
      problem = check_one(text);
    } catch (const InternalError& e) {
      problem = std::string("internal error: ") + e.what();
    } catch (const std::bad_alloc&) {
      problem = "out of memory (std::bad_alloc)";
    } catch (const std::exception& e) {
      problem = std::string("exception: ") + e.what();
    } catch (...) {
      problem = "an exception that is not a std::exception";
    }
  });
  return problem;
}

}  // namespace sds::fuzz

#ifdef SDS_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string problem = sds::fuzz::run_one(data, size);
  if (!problem.empty()) {
    std::fprintf(stderr, "sds fuzz finding: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
#endif
