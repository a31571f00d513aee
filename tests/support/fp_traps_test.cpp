// tests/support/test_main.cpp turns on floating-point traps so that a NaN born anywhere in the
// engine fails the test where it is born. These tests check that the traps really are on.
#include <cfenv>
#include <csignal>

#include <gtest/gtest.h>

namespace particles::test {
namespace {

#if defined(__GLIBC__) && !defined(PARTICLES_NO_FP_TRAPS)
TEST(TestMain, FloatingPointTrapsAreOn) {
    const int wanted = FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW;
    EXPECT_EQ(fegetexcept() & wanted, wanted);
}

TEST(TestMainDeathTest, AnInvalidOperationStopsTheTestWithSigfpe) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(
        {
            volatile double zero = 0.0;
            volatile double nan = zero / zero; // FE_INVALID
            (void)nan;
            std::exit(0);
        },
        ::testing::KilledBySignal(SIGFPE), "");
}
#endif

} // namespace
} // namespace particles::test
