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
#include <string>

#include "ast/ast.h"
#include "driver/driver.h"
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
  bool ok = d.check_ast(f, path).has_value();
  bool errors = d.diagnostics().has_errors();
  if (ok == errors) return ok ? "check succeeded with errors reported" : "check failed without reporting an error";
  if (!f && !errors) return "parse failed without reporting an error";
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
