// A LAMMPS data file as a starting state (readLammpsData, particles/h5md.hpp): what
// `write_data` writes for `atom_style sphere` in a 2D run, and what `export --to lammps-data`
// writes (docs/interop.md).
//
// Read: the header's "N atoms"; the "Atoms" section (a "# style" comment other than sphere is
// refused), rows "id type diameter density x y z [ix iy iz]"; the "Velocities" section when
// present, rows "id vx vy vz [wx wy wz]"; other sections are skipped. A sphere's mass is
// density · 4/3 π r³, as LAMMPS computes it (also in 2D). Disks come in LAMMPS id order; z and vz
// must be 0 (particles is 2D), and image flags are ignored (the box is the scene's).
// Errors are IoError "FILE:LINE: …".

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "particles/errors.hpp"
#include "particles/h5md.hpp"

namespace particles {
namespace {

struct Atom {
    double radius = 0.0, mass = 0.0, x = 0.0, y = 0.0, vx = 0.0, vy = 0.0;
    bool has_velocity = false;
};

std::string trimmed(const std::string& line) {
    const std::string text = line.substr(0, line.find('#'));
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos) return {};
    return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> words(const std::string& text) {
    std::istringstream in(text);
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

class DataFile {
public:
    explicit DataFile(const std::string& path) : m_path(path), m_in(path) {
        if (!m_in) throw IoError("cannot open '" + path + "': no such file or not readable");
    }

    [[noreturn]] void fail(const std::string& message) const {
        throw IoError(m_path + ":" + std::to_string(m_line) + ": " + message);
    }

    /// The next line (its comment kept in `comment`); false at the end.
    bool next(std::string& text, std::string& comment) {
        std::string line;
        if (!std::getline(m_in, line)) return false;
        ++m_line;
        const auto hash = line.find('#');
        comment = hash == std::string::npos ? std::string() : trimmed(line.substr(hash + 1));
        text = trimmed(line);
        return true;
    }

    double number(const std::string& word, const char* what) const {
        try {
            std::size_t used = 0;
            const double value = std::stod(word, &used);
            if (used == word.size() && std::isfinite(value)) return value;
        } catch (const std::exception&) {
        }
        fail(std::string("'") + word + "' is not a number (" + what + ")");
    }

    std::int64_t line() const { return m_line; }

private:
    std::string m_path;
    std::ifstream m_in;
    std::int64_t m_line = 0;
};

bool isSection(const std::string& text) {
    static const char* const kSections[] = {"Atoms", "Velocities", "Masses", "Bonds", "Angles", "Dihedrals",
                                            "Impropers", "Ellipsoids", "Lines", "Triangles", "Bodies",
                                            "Pair Coeffs", "PairIJ Coeffs", "Bond Coeffs", "Angle Coeffs"};
    return std::any_of(std::begin(kSections), std::end(kSections), [&](const char* s) { return text == s; });
}

} // namespace

LoadedFrame readLammpsData(const std::string& path) {
    DataFile file(path);
    std::string text, comment;
    file.next(text, comment); // the title line
    long long atoms = -1;
    std::map<std::int64_t, Atom> by_id;
    std::string section;
    while (file.next(text, comment)) {
        if (text.empty()) continue;
        if (isSection(text)) {
            section = text;
            if (section == "Atoms" && !comment.empty() && words(comment).front() != "sphere")
                file.fail("Atoms # " + comment + ": only atom_style sphere is read");
            continue;
        }
        const auto w = words(text);
        if (section.empty()) { // the header
            if (w.size() == 2 && w[1] == "atoms") atoms = static_cast<long long>(file.number(w[0], "atoms"));
            continue;
        }
        if (section == "Atoms") {
            if (w.size() != 7 && w.size() != 10)
                file.fail("an atom_style sphere row has 7 or 10 columns (id type diameter density x y z [ix iy iz]), this one " +
                          std::to_string(w.size()));
            const auto id = static_cast<std::int64_t>(file.number(w[0], "atom id"));
            const double diameter = file.number(w[2], "diameter");
            const double density = file.number(w[3], "density");
            if (!(diameter > 0.0) || !(density > 0.0)) file.fail("atom " + w[0] + ": diameter and density must be > 0");
            if (file.number(w[6], "z") != 0.0) file.fail("atom " + w[0] + " has z = " + w[6] + ": particles is 2D (z = 0)");
            Atom& a = by_id[id];
            a.radius = diameter / 2.0;
            a.mass = density * 4.0 / 3.0 * std::numbers::pi * a.radius * a.radius * a.radius;
            a.x = file.number(w[4], "x");
            a.y = file.number(w[5], "y");
        } else if (section == "Velocities") {
            if (w.size() != 4 && w.size() != 7) file.fail("a sphere velocity row has 7 columns (id vx vy vz wx wy wz)");
            const auto id = static_cast<std::int64_t>(file.number(w[0], "atom id"));
            if (file.number(w[3], "vz") != 0.0) file.fail("atom " + w[0] + " has vz = " + w[3] + ": particles is 2D");
            Atom& a = by_id[id];
            a.vx = file.number(w[1], "vx");
            a.vy = file.number(w[2], "vy");
            a.has_velocity = true;
        }
    }
    if (atoms < 0) file.fail("no \"N atoms\" line in the header");
    if (static_cast<long long>(by_id.size()) != atoms || std::any_of(by_id.begin(), by_id.end(), [](const auto& p) {
            return !(p.second.radius > 0.0);
        })) {
        file.fail("the header says " + std::to_string(atoms) + " atoms, the Atoms section holds " +
                  std::to_string(std::count_if(by_id.begin(), by_id.end(), [](const auto& p) { return p.second.radius > 0.0; })));
    }
    LoadedFrame frame;
    for (const auto& [id, a] : by_id) {
        frame.position.insert(frame.position.end(), {a.x, a.y});
        frame.velocity.insert(frame.velocity.end(), {a.vx, a.vy});
        frame.radius.push_back(a.radius);
        frame.mass.push_back(a.mass);
    }
    return frame;
}

LoadedFrame readStartingFrame(const std::string& path, FrameFileFormat format) {
    if (format == FrameFileFormat::Auto) format = startingFrameFormat(path);
    if (format == FrameFileFormat::Gsd)
        throw IoError("'" + path + "': a GSD file is read through scripts/import-gsd (particles run does it)");
    return format == FrameFileFormat::LammpsData ? readLammpsData(path) : readLastFrame(path);
}

FrameFileFormat startingFrameFormat(const std::string& path) {
    const auto dot = path.rfind('.');
    const std::string extension = dot == std::string::npos ? std::string() : path.substr(dot);
    if (extension == ".data" || extension == ".lmp" || extension == ".lammps") return FrameFileFormat::LammpsData;
    return extension == ".gsd" ? FrameFileFormat::Gsd : FrameFileFormat::H5md;
}

} // namespace particles
