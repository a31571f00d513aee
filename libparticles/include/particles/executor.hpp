#pragma once
/// The one interface through which the library runs work in parallel.
///
/// The library partitions every phase into opaque tasks whose number follows the data (stripes of
/// the grid, fixed-size particle chunks), never the thread count; a backend only decides which
/// thread runs which task. That is what keeps results bitwise identical across backends and thread
/// counts. Tasks never throw (OpenMP would terminate, TBB would cancel): they record conditions.
///
/// Threading contract: run() calls fn(i) exactly once for every i in [0, task_count) and returns
/// when all calls are done. Calls may run concurrently and in any order.

#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "particles/export.hpp"

namespace particles {

/// A non-owning reference to a callable `void(int task_index)`: no allocation per phase.
class TaskFunction {
public:
    template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, TaskFunction>>>
    /// Refers to `f`, which must outlive every call.
    TaskFunction(F& f) // NOLINT(google-explicit-constructor): meant to wrap lambdas implicitly
        : m_context(static_cast<void*>(&f)), m_call([](void* c, int i) { (*static_cast<F*>(c))(i); }) {}
    void operator()(int task_index) const { m_call(m_context, task_index); } ///< calls f(task_index)

private:
    void* m_context;
    void (*m_call)(void*, int);
};

/// Runs a phase's tasks: the library's backends (makeExecutor()) or a host program's own thread
/// pool (examples/embed/host_pool.hpp), under the threading contract of this file.
class PARTICLES_API Executor {
public:
    virtual ~Executor() = default;
    /// Number of worker threads this executor uses (1 for serial).
    virtual int concurrency() const = 0;
    /// "serial", "openmp" or "tbb".
    virtual std::string_view name() const = 0;
    /// Calls fn(i) for i in [0, task_count), possibly in parallel; returns when all are done.
    virtual void run(int task_count, TaskFunction fn) = 0;

    /// run() of a lambda or other callable.
    template <class F>
    void parallelFor(int task_count, F&& f) {
        auto& ref = f;
        run(task_count, TaskFunction(ref));
    }
};

/// Backends compiled into this build, in order of preference (tbb, openmp, serial).
PARTICLES_API std::vector<std::string> availableBackends();

/// Makes an executor. threads = 0 means "all hardware threads". Throws ConfigError for an unknown
/// or not-compiled backend or a negative thread count.
PARTICLES_API std::unique_ptr<Executor> makeExecutor(std::string_view backend, int threads);

} // namespace particles
