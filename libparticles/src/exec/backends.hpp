#pragma once
// Factories of the compiled backends; each lives in its own source file (serial.cpp, openmp.cpp,
// tbb.cpp, std_thread.cpp) chosen by CMake, so the header carries no #ifdef.
#include <memory>

#include "particles/executor.hpp"

namespace particles::detail {
std::unique_ptr<Executor> makeSerialExecutor();
std::unique_ptr<Executor> makeOpenMpExecutor(int threads);
std::unique_ptr<Executor> makeTbbExecutor(int threads);
std::unique_ptr<Executor> makeStdThreadExecutor(int threads);
} // namespace particles::detail
