// Runs work on a thread with a large stack: the parser and checker recurse on
// nesting, and a user's deeply nested genome must get a diagnostic, not a crash.
#pragma once
#include <cstddef>
#include <functional>

namespace sds {

// Runs fn on a fresh thread whose stack is `bytes` large (pages are only
// committed when touched) and waits for it. Exceptions propagate to the caller.
void run_with_stack(size_t bytes, const std::function<void()>& fn);

}  // namespace sds
