#pragma once
/// @file
/// PARTICLES_API marks what the libraries export. They are compiled with hidden visibility
/// (-fvisibility=hidden), so a shared build exports the public API of include/particles/ and
/// nothing of src/ (docs/library.md, "Shared libraries").

#if defined(__GNUC__) || defined(__clang__)
#define PARTICLES_API __attribute__((visibility("default")))
#else
#define PARTICLES_API
#endif
