// A minimal parallel-for over [0, count) with dynamic scheduling. Work items must be
// independent; results must not depend on which thread ran them.
#pragma once

#include <functional>

namespace codedvo {

// Calls body(index, thread) for every index in [0, count) on up to num_threads threads
// (num_threads <= 0 means the hardware concurrency). thread is in [0, threads used). The first
// exception thrown by any body is rethrown after all threads stop; remaining items are skipped.
void ParallelFor(int count, int num_threads,
                 const std::function<void(int index, int thread)>& body);

// The number of threads ParallelFor uses for num_threads (resolves <= 0 to the hardware count).
int ResolveThreadCount(int num_threads);

}  // namespace codedvo
