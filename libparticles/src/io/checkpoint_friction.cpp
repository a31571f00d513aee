#include "io/checkpoint_friction.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <unordered_map>

namespace particles::detail {

std::vector<FrictionArray> frictionArrays(const RunParameters& p) {
    std::vector<FrictionArray> out;
    if (p.dashpot_extrapolated) {
        out.push_back({"dashpot_dx", 1});
        out.push_back({"dashpot_dy", 1});
    }
    if (!p.rotation) return out;
    out.push_back({"omega", 1});
    out.push_back({"torque", 1});
    if (p.wall_friction) out.push_back({"wall_slip", 4});
    if (p.segment_friction) {
        out.push_back({"segment_key", 4});
        out.push_back({"segment_slip", 4});
    }
    if (p.contact_slots > 0) {
        out.push_back({"contact_partner", static_cast<std::size_t>(p.contact_slots)});
        out.push_back({"contact_slip", static_cast<std::size_t>(p.contact_slots)});
        if (p.contact_rolling) out.push_back({"contact_roll", static_cast<std::size_t>(p.contact_slots)});
    }
    if (p.wall_rolling) out.push_back({"wall_roll", 4});
    if (p.segment_rolling) out.push_back({"segment_roll", 4});
    return out;
}

namespace {
/// The checkpoint's per-disk array of that name (dashpot_dx … segment_slip), or null for the contacts.
template <class C>
auto* perDiskArray(C& c, std::string_view name) {
    return name == "dashpot_dx"     ? &c.dashpot_dx
           : name == "dashpot_dy"   ? &c.dashpot_dy
           : name == "omega"        ? &c.omega
           : name == "torque"       ? &c.torque
           : name == "wall_slip"    ? &c.wall_slip
           : name == "segment_key"  ? &c.segment_key
           : name == "segment_slip" ? &c.segment_slip
           : name == "wall_roll"    ? &c.wall_roll
           : name == "segment_roll" ? &c.segment_roll
                                    : nullptr;
}
} // namespace

std::vector<std::vector<double>> packFriction(const Checkpoint& c, const std::vector<FrictionArray>& layout,
                                              std::size_t count, std::string& error) {
    std::vector<std::vector<double>> out;
    const std::size_t n = c.id.size();
    std::unordered_map<std::int64_t, std::size_t> slot_of_id;
    for (const FrictionArray& a : layout) {
        const std::string_view name = a.name;
        std::vector<double> values(count * a.per_disk, name == "contact_partner" ? -1.0 : 0.0);
        const std::vector<double>* from = perDiskArray(c, name);
        if (from) {
            if (from->size() != n * a.per_disk) {
                error = std::string("checkpoint array '") + a.name + "' has " + std::to_string(from->size()) +
                        " values for " + std::to_string(n) + " particles";
                return {};
            }
            std::copy(from->begin(), from->end(), values.begin());
        } else {
            if (slot_of_id.empty())
                for (std::size_t i = 0; i < n; ++i) slot_of_id[c.id[i]] = i;
            if (name == "contact_roll" && c.contact_roll.size() != c.contact_a.size()) {
                error = "checkpoint contact_roll has " + std::to_string(c.contact_roll.size()) + " values for " +
                        std::to_string(c.contact_a.size()) + " contacts";
                return {};
            }
            std::vector<std::size_t> used(n, 0);
            for (std::size_t k = 0; k < c.contact_a.size(); ++k) {
                const auto at = slot_of_id.find(c.contact_a[k]);
                if (at == slot_of_id.end()) {
                    error = "checkpoint contact " + std::to_string(k) + " names particle " +
                            std::to_string(c.contact_a[k]) + ", which the checkpoint does not hold";
                    return {};
                }
                const std::size_t i = at->second;
                if (used[i] == a.per_disk) {
                    error = "particle " + std::to_string(c.contact_a[k]) + " holds the slip of more than " +
                            std::to_string(a.per_disk) +
                            " contacts, the most this trajectory's checkpoint was made for (frictionContactSlots())";
                    return {};
                }
                values[i * a.per_disk + used[i]++] = name == "contact_partner" ? static_cast<double>(c.contact_b[k])
                                                     : name == "contact_roll"  ? c.contact_roll[k]
                                                                               : c.contact_slip[k];
            }
        }
        out.push_back(std::move(values));
    }
    return out;
}

std::string unpackFriction(const std::vector<std::pair<FrictionArray, std::vector<double>>>& arrays, std::size_t count,
                           Checkpoint& c) {
    const std::size_t n = c.id.size();
    const std::vector<double>* partner = nullptr;
    const std::vector<double>* slip = nullptr;
    const std::vector<double>* roll = nullptr;
    std::size_t slots = 0;
    for (const auto& [a, values] : arrays) {
        if (values.size() != count * a.per_disk)
            return std::string("'") + a.name + "' does not hold " + std::to_string(count * a.per_disk) + " values";
        const std::string_view name = a.name;
        std::vector<double>* to = perDiskArray(c, name);
        if (to) {
            to->assign(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n * a.per_disk));
        } else if (name == "contact_partner") {
            partner = &values;
            slots = a.per_disk;
        } else if (name == "contact_roll") {
            roll = &values;
        } else {
            slip = &values;
        }
    }
    c.contact_a.clear();
    c.contact_b.clear();
    c.contact_slip.clear();
    c.contact_roll.clear();
    if (!partner || !slip) return partner || slip || roll ? "'contact_partner' and 'contact_slip' come together" : "";
    struct Entry {
        std::int64_t a, b;
        double slip, roll;
    };
    std::vector<Entry> entries;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < slots; ++k) {
            const double b = (*partner)[i * slots + k];
            if (b < 0) continue;
            if (!(b == std::floor(b) && b < 9007199254740992.0))
                return "'contact_partner' holds " + std::to_string(b) + ", not a particle id";
            entries.push_back({c.id[i], static_cast<std::int64_t>(b), (*slip)[i * slots + k], roll ? (*roll)[i * slots + k] : 0.0});
        }
    std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    for (const Entry& e : entries) {
        c.contact_a.push_back(e.a);
        c.contact_b.push_back(e.b);
        c.contact_slip.push_back(e.slip);
        if (roll) c.contact_roll.push_back(e.roll);
    }
    return "";
}

} // namespace particles::detail
