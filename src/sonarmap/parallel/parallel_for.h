#pragma once
// tbb::parallel_for and parallel_reduce with their hand-offs declared to ThreadSanitizer.
//
// Debian's oneTBB is not built with -fsanitize=thread, so ThreadSanitizer cannot see the
// synchronisation inside TBB's scheduler: a task's read of what the caller wrote before the loop, or of
// what another task wrote in the loop before, looks like a race. scripts/tsan.supp suppresses every
// race with libtbb on a stack for that reason, and every suppressed report still costs the runtime a
// search among all the racy addresses it has seen: quadratic in the number of distinct addresses. The
// separable ESDF (esdf/separable_edt.cpp: three passes, each reading every voxel the pass before wrote
// on other threads) made one test of scripts/tsan.sh take 163 s that way (docs/engine.md,
// "Concurrency testing"). parallelFor() and parallelReduce() declare the edges TBB really provides — the caller's writes
// before the loop happen before every task, every task's writes before the return — so those
// accesses are no longer reported at all. Outside a ThreadSanitizer build they are TBB's calls.
//
// The suppression stays: TBB's own header code (its tasks' fields, written by the thread that splits a
// range and read by the one that steals it) is still unsynchronised to TSan, and a race between two
// tasks is on a stack through libtbb, so TSan cannot report it in any case. That the result does not
// depend on the threads is what the tests comparing one thread with many check (esdf_parallel_test.cpp).
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <utility>

#if defined(__SANITIZE_THREAD__)
#define SONARMAP_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SONARMAP_THREAD_SANITIZER 1
#endif
#endif

#ifdef SONARMAP_THREAD_SANITIZER
extern "C" void __tsan_acquire(void* addr);  // the ThreadSanitizer runtime's annotation interface
extern "C" void __tsan_release(void* addr);
#endif

namespace sonarmap::parallel {

template <typename Range, typename Body>
void parallelFor(const Range& range, const Body& body) {
#ifdef SONARMAP_THREAD_SANITIZER
  char before = 0, after = 0;  // only their addresses matter: TSan's synchronisation objects
  __tsan_release(&before);
  tbb::parallel_for(range, [&](const Range& part) {
    __tsan_acquire(&before);
    body(part);
    __tsan_release(&after);
  });
  __tsan_acquire(&after);
#else
  tbb::parallel_for(range, body);
#endif
}

// tbb::parallel_reduce (functional form) with the same edges.
template <typename Range, typename Value, typename Body, typename Join>
Value parallelReduce(const Range& range, const Value& identity, const Body& body, const Join& join) {
#ifdef SONARMAP_THREAD_SANITIZER
  char before = 0, after = 0;
  __tsan_release(&before);
  Value result = tbb::parallel_reduce(
      range, identity,
      [&](const Range& part, Value value) {
        __tsan_acquire(&before);
        Value out = body(part, std::move(value));
        __tsan_release(&after);
        return out;
      },
      join);
  __tsan_acquire(&after);
  return result;
#else
  return tbb::parallel_reduce(range, identity, body, join);
#endif
}

}  // namespace sonarmap::parallel
