// Minimal parallel-for over an index range with std::thread (the reference solver's only
// concurrency): dynamic chunks from an atomic counter, exceptions rethrown on the caller.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rb::reference {

template <class Fn>
void parallel_for(int count, Fn&& fn, int chunk = 16) {
    const int threads = std::max(
        1, std::min<int>(std::thread::hardware_concurrency(), (count + chunk - 1) / chunk));
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&] {
        try {
            for (int begin; (begin = next.fetch_add(chunk)) < count;)
                for (int i = begin; i < std::min(count, begin + chunk); ++i) fn(i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = count;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace rb::reference
