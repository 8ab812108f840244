// Running two independent pieces of work at once (the forward and backward passes of the template
// matching and of the refinement).
#pragma once

#include <functional>

namespace vmocap {

// Runs `there` on a second thread and `here` on the calling thread, and returns when both have
// ended. Rethrows what `here` threw, else what `there` threw (the other's exception is dropped).
void RunAtOnce(const std::function<void()>& here, const std::function<void()>& there);

}  // namespace vmocap
