// Test entry point: floating-point traps on (division by zero, invalid, overflow), as Jolt's
// test binaries do, so a NaN born anywhere in the engine fails the test where it is born.
#include <cfenv>

#include <gtest/gtest.h>

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
#if defined(__GLIBC__) && !defined(PARTICLES_NO_FP_TRAPS)
    feenableexcept(FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW);
#endif
    return RUN_ALL_TESTS();
}
