#pragma once
// The core's parallel loops: tbb::parallel_for and tbb::parallel_reduce, except under ThreadSanitizer.
//
// Debian's oneTBB is not built with -fsanitize=thread, so ThreadSanitizer cannot see the
// synchronisation inside TBB's scheduler: to TSan, a task's read of what the caller wrote before the
// loop, or of what another task wrote in the loop before, is a race. Such reports could only be
// suppressed by a rule matching libtbb on the stack — and every access inside a TBB task has libtbb on
// its stack (the worker's dispatch loop), so a real race between two tasks would be suppressed with
// them (tried: a loop whose tasks all increment one int, 54 reports, 0 with the rule). The suppressed
// reports were also slow: the separable ESDF's passes read every voxel the pass before wrote on other
// threads, and TSan's search among the racy addresses seen so far made one test take 163 s
// (docs/engine.md, "Concurrency testing").
//
// So in a ThreadSanitizer build these loops run their parts on std::threads, whose creation and join
// TSan sees: every part happens after the caller's writes before the loop, the caller's reads after it
// happen after every part, and two parts that touch the same memory without synchronisation are
// reported. The parts are the range split as TBB splits it (Range(r, tbb::split())), shared out among
// as many threads as TBB would use here (the arena's concurrency, within tbb::global_control's limit;
// one thread runs them in order). Every other build calls TBB directly.
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#if defined(__SANITIZE_THREAD__)
#define SONARMAP_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SONARMAP_THREAD_SANITIZER 1
#endif
#endif

#ifdef SONARMAP_THREAD_SANITIZER
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <utility>
#include <vector>
#endif

namespace sonarmap::parallel {

#ifdef SONARMAP_THREAD_SANITIZER
namespace detail {

inline int threadsAllowed() {
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::max(1, std::min(tbb::this_task_arena::max_concurrency(), static_cast<int>(limit)));
}

// The range split into up to `wanted` parts, in the range's order (a reduce then joins them as a serial
// loop would).
template <typename Range>
std::vector<Range> splitParts(const Range& range, size_t wanted) {
  std::vector<Range> parts;
  parts.reserve(wanted + 1);  // no reallocation while a part is split in place
  parts.push_back(range);
  for (bool split = true; split && parts.size() < wanted;) {
    split = false;
    const size_t n = parts.size();
    for (size_t i = 0; i < n && parts.size() < wanted; ++i)
      if (parts[i].is_divisible()) {
        parts.emplace_back(parts[i], tbb::split());  // parts[i] keeps the first half
        split = true;
      }
  }
  std::sort(parts.begin(), parts.end(), [](const Range& a, const Range& b) { return a.begin() < b.begin(); });
  return parts;
}

// Runs run(i) for every part index on `threads` threads (the caller is one of them); the first
// exception is rethrown after all have joined, as TBB rethrows a task's.
template <typename Run>
void runParts(size_t count, int threads, const Run& run) {
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::atomic<bool> failed{false};
  const auto work = [&] {
    for (size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
      try {
        run(i);
      } catch (...) {
        if (!failed.exchange(true)) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads && static_cast<size_t>(t) < count; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace detail
#endif

template <typename Range, typename Body>
void parallelFor(const Range& range, const Body& body) {
#ifdef SONARMAP_THREAD_SANITIZER
  const int threads = detail::threadsAllowed();
  // 4 parts per thread: parts of uneven cost still interleave.
  const std::vector<Range> parts = detail::splitParts(range, 4 * static_cast<size_t>(threads));
  detail::runParts(parts.size(), threads, [&](size_t i) { body(parts[i]); });
#else
  tbb::parallel_for(range, body);
#endif
}

// The functional form of tbb::parallel_reduce: body(part, value) → value, join(a, b) → value. Under
// TSan the parts' values are joined from the first part to the last.
template <typename Range, typename Value, typename Body, typename Join>
Value parallelReduce(const Range& range, const Value& identity, const Body& body, const Join& join) {
#ifdef SONARMAP_THREAD_SANITIZER
  const int threads = detail::threadsAllowed();
  const std::vector<Range> parts = detail::splitParts(range, 4 * static_cast<size_t>(threads));
  std::vector<Value> values(parts.size(), identity);
  detail::runParts(parts.size(), threads, [&](size_t i) { values[i] = body(parts[i], identity); });
  Value result = identity;
  for (Value& v : values) result = join(std::move(result), std::move(v));
  return result;
#else
  return tbb::parallel_reduce(range, identity, body, join);
#endif
}

}  // namespace sonarmap::parallel
