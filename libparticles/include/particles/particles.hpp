#pragma once
/// Umbrella header of particles::core.
#include "particles/errors.hpp"
#include "particles/executor.hpp"
#include "particles/scene.hpp"
#include "particles/simulation.hpp"
#include "particles/version.hpp"
