// The XDMF sidecar of a trajectory (writeXdmf, particles/export.hpp): ParaView and VisIt read the
// HDF5 file in place through it, without a copy.
//
// One temporal collection; per frame a Uniform grid of N points (Topology Polyvertex, Geometry XY;
// XYZ for the 3d layout) whose geometry and "velocity" are HyperSlabs [k, 0:N, 0:2] (0:3) of the
// frames' datasets, and whose
// "radius", "mass" and "id" are the per-particle datasets. Types and extents are the stored ones
// (float32 or float64; the extent includes rows past the frame count, which no slab selects).
// With open sides (world.open) a "present" attribute (1 in the world, 0 gone: its rows are NaN)
// is a HyperSlab [k, 0:N] of /particles/all/present/value, for ParaView's Threshold filter.

#include <filesystem>
#include <ostream>
#include <string>

#include "io/export/output_file.hpp"
#include "particles/trajectory_export.hpp"

namespace particles {
namespace {

std::string xmlEscaped(const std::string& text) {
    std::string out;
    for (const char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string extent(const StoredDataset& d) {
    std::string out;
    for (const auto n : d.dims) {
        if (!out.empty()) out += ' ';
        out += std::to_string(n);
    }
    return out;
}

/// <DataItem Format="HDF"> naming the whole dataset.
std::string hdfItem(const StoredDataset& d, const std::string& file, const std::string& indent) {
    return indent + "<DataItem Dimensions=\"" + extent(d) + "\" NumberType=\"" + (d.integer ? "Int" : "Float") +
           "\" Precision=\"" + std::to_string(d.bytes) + "\" Format=\"HDF\">" + file + ":" + d.path + "</DataItem>\n";
}

/// The rows of frame `frame` of a [F, N, 2] (or [F, N, 3]: the 3d layout) dataset.
std::string frameSlab(const StoredDataset& d, std::int64_t frame, const std::string& file, const std::string& indent) {
    const std::string n = std::to_string(d.dims[1]);
    const std::string columns = std::to_string(d.dims[2]);
    return indent + "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" + n + " " + columns + "\" Type=\"HyperSlab\">\n" +
           indent + "  <DataItem Dimensions=\"3 3\" Format=\"XML\">" + std::to_string(frame) + " 0 0  1 1 1  1 " + n +
           " " + columns + "</DataItem>\n" + hdfItem(d, file, indent + "  ") + indent + "</DataItem>\n";
}

/// The row of frame `frame` of a [F, N] dataset.
std::string rowSlab(const StoredDataset& d, std::int64_t frame, const std::string& file, const std::string& indent) {
    const std::string n = std::to_string(d.dims[1]);
    return indent + "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" + n + "\" Type=\"HyperSlab\">\n" + indent +
           "  <DataItem Dimensions=\"3 2\" Format=\"XML\">" + std::to_string(frame) + " 0  1 1  1 " + n + "</DataItem>\n" +
           hdfItem(d, file, indent + "  ") + indent + "</DataItem>\n";
}

} // namespace

std::string xdmfSidecarPath(const std::string& trajectory) {
    return std::filesystem::path(trajectory).replace_extension(".xmf").string();
}

void writeXdmf(const TrajectoryFrames& trajectory, const std::string& xmf_path) {
    namespace fs = std::filesystem;
    const TrajectoryContents& c = trajectory.contents();
    // Named relative to the sidecar's folder, so that the two files move together.
    const fs::path folder = fs::absolute(xmf_path).parent_path();
    const std::string file = xmlEscaped(fs::relative(fs::absolute(c.path), folder).generic_string());
    const std::string n = std::to_string(c.particles);
    detail::writeFileAtomically(xmf_path, [&](std::ostream& out) {
        out << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
            << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for (std::int64_t k = 0; k < c.frames; ++k) {
            const auto size = static_cast<std::size_t>(k);
            out << "   <Grid Name=\"step " << c.steps[size] << "\" GridType=\"Uniform\">\n"
                << "    <Time Value=\"" << detail::exactText(c.times[size]) << "\"/>\n"
                << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
                << "    <Geometry GeometryType=\"" << (c.position.dims[2] == 3 ? "XYZ" : "XY") << "\">\n"
                << frameSlab(c.position, k, file, "     ") << "    </Geometry>\n";
            if (!c.velocity.path.empty()) {
                out << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
                    << frameSlab(c.velocity, k, file, "     ") << "    </Attribute>\n";
            }
            if (!c.present.path.empty()) {
                out << "    <Attribute Name=\"present\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                    << rowSlab(c.present, k, file, "     ") << "    </Attribute>\n";
            }
            const std::pair<const char*, const StoredDataset*> constants[] = {
                {"radius", &c.radius_dataset}, {"mass", &c.mass_dataset}, {"id", &c.id_dataset}};
            for (const auto& [name, dataset] : constants) {
                out << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                    << hdfItem(*dataset, file, "     ") << "    </Attribute>\n";
            }
            out << "   </Grid>\n";
        }
        out << "  </Grid>\n </Domain>\n</Xdmf>\n";
    });
}

} // namespace particles
