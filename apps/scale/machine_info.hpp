#pragma once
// What `particles scale` records about the machine with its results: CPU model, cores, compiler
// and flags, and the versions of the backend runtimes actually loaded.

#include "scale/scaling_model.hpp"

namespace particles::app::scale {

/// Reads /proc/cpuinfo, the CPU affinity, the compiler's predefined macros and the loaded
/// shared libraries (oneTBB's TBB_runtime_version(), the OpenMP runtime's file name), and the
/// load average (other work on a shared machine shows in every timing).
MachineInfo machineInfo();

} // namespace particles::app::scale
