#include "exec/backends.hpp"

namespace particles::detail {
namespace {

class SerialExecutor final : public Executor {
public:
    int concurrency() const override { return 1; }
    std::string_view name() const override { return "serial"; }
    void run(int task_count, TaskFunction fn) override {
        for (int i = 0; i < task_count; ++i) fn(i);
    }
};

} // namespace

std::unique_ptr<Executor> makeSerialExecutor() { return std::make_unique<SerialExecutor>(); }

} // namespace particles::detail
