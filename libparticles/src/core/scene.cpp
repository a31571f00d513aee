// Small helpers of the scene types (include/particles/scene.hpp). The parser is io/scene_parser.cpp.
#include "particles/scene.hpp"

namespace particles {

std::string SourceLocation::str() const {
    // The same shape as every parser message, so that `where.str() + ": " + what` reads like one:
    // "scene.toml:12: particles[0]", "--set particles.file=x.h5: particles[0]".
    std::string out = file.empty() ? std::string("<scene>") : file;
    if (line > 0) {
        out += ':';
        out += std::to_string(line);
    }
    if (!key.empty()) {
        out += ": ";
        out += key;
    }
    return out;
}

const char* toString(SpawnKind kind) {
    switch (kind) {
    case SpawnKind::Lattice: return "lattice";
    case SpawnKind::Hex: return "hex";
    case SpawnKind::Random: return "random";
    case SpawnKind::List: return "list";
    case SpawnKind::File: return "file";
    }
    return "?";
}
const char* toString(FrameFileFormat format) {
    switch (format) {
    case FrameFileFormat::Auto: return "auto";
    case FrameFileFormat::H5md: return "h5md";
    case FrameFileFormat::LammpsData: return "lammps-data";
    case FrameFileFormat::Gsd: return "gsd";
    }
    return "?";
}

const char* toString(Precision precision) {
    switch (precision) {
    case Precision::Float32: return "float32";
    case Precision::Float64: return "float64";
    case Precision::Mixed: return "mixed";
    }
    return "?";
}

const char* toString(StateForm state) { return state == StateForm::Absolute ? "absolute" : "displacement"; }

std::string stateConflict(Precision precision, StateForm state) {
    // The absolute form keeps x_prev in the state arrays, which "mixed" holds in float32.
    if (state == StateForm::Absolute && precision == Precision::Mixed)
        return "\"absolute\" needs time.precision = \"float32\" or \"float64\" (\"mixed\", the default, keeps only x in "
               "float64, not x_prev)";
    return {};
}
bool dashpotExtrapolates(const NumericsSettings& m) {
    return m.dashpot_velocity == DashpotVelocity::Extrapolated && m.integrator == Integrator::PositionVerlet &&
           m.state == StateForm::Displacement && m.response == CollisionResponse::Force;
}
const char* toString(DashpotVelocity velocity) {
    return velocity == DashpotVelocity::Extrapolated ? "extrapolated" : "lagged";
}
const char* toString(SqrtMode mode) {
    switch (mode) {
    case SqrtMode::Exact: return "exact";
    case SqrtMode::Rsqrt: return "rsqrt";
    case SqrtMode::RsqrtCancellationFree: return "rsqrt_cancellation_free";
    case SqrtMode::RsqrtNewton: return "rsqrt_newton";
    }
    return "?";
}
const char* toString(CollisionResponse response) { return response == CollisionResponse::Impulse ? "impulse" : "force"; }
const char* toString(Integrator integrator) {
    switch (integrator) {
    case Integrator::PositionVerlet: return "position_verlet";
    case Integrator::VelocityVerlet: return "velocity_verlet";
    case Integrator::SymplecticEuler: return "symplectic_euler";
    }
    return "?";
}

} // namespace particles
