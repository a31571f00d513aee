#pragma once
// The checkpoint arrays that only some runs have, friction's and the extrapolated dashpot's
// (docs/design.md, "Trajectory file"): one more dataset per array in each checkpoint slot,
// created with the file like the others and overwritten in place, so the slots stay
// crash-consistent.
//
//   dashpot_dx,        N values: the displacement the dashpots see next, d + ½·dt²·(a_prev + g)
//   dashpot_dy         (numerics.dashpot_velocity = "extrapolated", the default)
//   omega, torque      N values: Checkpoint::omega, torque (slot order)
//   wall_slip          4 per disk: left, right, bottom, top (walls.friction)
//   segment_key,       4 per disk: Checkpoint::segment_key and segment_slip (segment walls
//   segment_slip       with friction)
//   contact_partner    contact_slots per disk: the ids of the partners (of higher id) whose
//   contact_slip       contact the disk holds a slip for, and the slips (unit: m); −1 and 0 pad
//                      (contacts.friction). float64 ids: exact below 2^53.
//   contact_roll       contact_slots per disk beside contact_slip: ξ_r (contacts.rolling_friction)
//   wall_roll,         4 per disk beside wall_slip and segment_slip: ξ_r (walls.rolling_friction,
//   segment_roll       a segment's rolling_friction)

#include <cstddef>
#include <string>
#include <vector>

#include "particles/h5md.hpp"

namespace particles::detail {

/// One friction array of a checkpoint slot: its name and its values per disk.
struct FrictionArray {
    const char* name;
    std::size_t per_disk;
};

/// The optional arrays of a run with these parameters (none for a lagged, frictionless run).
std::vector<FrictionArray> frictionArrays(const RunParameters& parameters);

/// The checkpoint's friction state as the arrays `layout` names, each of count × per_disk values
/// (fewer disks than count: padded). Empty strings in `error` mean success; otherwise it says why
/// the state does not fit (a disk with more slipping contacts than the file has slots).
std::vector<std::vector<double>> packFriction(const Checkpoint& c, const std::vector<FrictionArray>& layout,
                                              std::size_t count, std::string& error);

/// The arrays read back (name, values of count × per_disk) into c's friction fields, for the
/// c.id.size() disks the slot holds. Returns an empty string, or what is wrong with them.
std::string unpackFriction(const std::vector<std::pair<FrictionArray, std::vector<double>>>& arrays, std::size_t count,
                           Checkpoint& c);

} // namespace particles::detail
