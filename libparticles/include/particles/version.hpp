#pragma once
namespace particles {
/// The program version, written into every trajectory (/h5md/creator/version).
inline constexpr const char* kVersion = "0.1.0";
} // namespace particles
