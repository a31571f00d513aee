#pragma once
/// Internal to particles::render: floating-point traps off while Mesa runs.
///
/// Mesa (the draw module, llvmpipe's setup and its JIT-compiled shaders) relies on IEEE
/// non-stop arithmetic: a degenerate interpolant divides by zero and the result is masked
/// later. A host that unmasks FE_DIVBYZERO / FE_INVALID / FE_OVERFLOW (the test binaries do, to
/// catch NaNs where they are born) would get SIGFPE inside Mesa. Every GL call of the renderer
/// runs inside a FloatingPointTrapsOff; the context is created inside one too, so llvmpipe's
/// rasteriser threads, which inherit the creating thread's environment, start with traps off.
/// The renderer's own arithmetic (colours, binning) runs outside, under the host's traps.

#include <cfenv>

namespace particles::detail {

class FloatingPointTrapsOff {
public:
    FloatingPointTrapsOff() noexcept {
#if defined(__GLIBC__)
        m_enabled = fegetexcept();
        if (m_enabled > 0) fedisableexcept(m_enabled);
#endif
    }
    ~FloatingPointTrapsOff() {
#if defined(__GLIBC__)
        if (m_enabled > 0) {
            // Flags Mesa raised must not fire the moment the traps are back.
            feclearexcept(FE_ALL_EXCEPT);
            feenableexcept(m_enabled);
        }
#endif
    }
    FloatingPointTrapsOff(const FloatingPointTrapsOff&) = delete;
    FloatingPointTrapsOff& operator=(const FloatingPointTrapsOff&) = delete;

private:
    int m_enabled = 0;
};

} // namespace particles::detail
