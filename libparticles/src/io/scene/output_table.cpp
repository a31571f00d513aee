// [output]: the H5MD trajectory, its frame interval, how its frames are stored (and in which
// layout), and its XDMF sidecar.
#include "io/scene/scene_tables.hpp"

namespace particles::detail::scene_io {
namespace {

constexpr std::string_view kKeys[] = {"trajectory", "every", "compression", "precision", "xdmf", "h5md_layout"};
constexpr std::string_view kCompressionNames[] = {"none", "deflate"};
constexpr std::string_view kPrecisionNames[] = {"float64", "float32"};
constexpr std::string_view kLayoutNames[] = {"2d", "3d"};

void read(const TableReader& in, const toml::node* node, Scene& scene) {
    const TableRef t = in.table(node, "output");
    if (t.table == nullptr) return;
    in.checkKeys(t, kKeys);
    if (const toml::node* n = t.get("trajectory"))
        scene.output.trajectory = in.string(*n, t.path("trajectory"));
    if (const toml::node* n = t.get("every"))
        scene.output.every = in.integer(*n, t.path("every"), 1);
    if (const toml::node* n = t.get("compression"))
        scene.output.compression = in.choice(*n, t.path("compression"), kCompressionNames) == "deflate"
                                       ? OutputSettings::Compression::Deflate
                                       : OutputSettings::Compression::None;
    if (const toml::node* n = t.get("precision"))
        scene.output.precision = in.choice(*n, t.path("precision"), kPrecisionNames) == "float32"
                                     ? OutputSettings::Storage::Float32
                                     : OutputSettings::Storage::Float64;
    if (const toml::node* n = t.get("xdmf")) scene.output.xdmf = in.boolean(*n, t.path("xdmf"));
    if (const toml::node* n = t.get("h5md_layout"))
        scene.output.h5md_layout = in.choice(*n, t.path("h5md_layout"), kLayoutNames) == "3d" ? OutputSettings::Layout::ThreeD
                                                                                          : OutputSettings::Layout::TwoD;
}

void write(TomlWriter& out, const Scene& scene) {
    out.header("output");
    out.string("trajectory", scene.output.trajectory);
    out.integer("every", scene.output.every);
    out.string("compression", kCompressionNames[scene.output.compression == OutputSettings::Compression::Deflate ? 1 : 0]);
    out.string("precision", kPrecisionNames[scene.output.precision == OutputSettings::Storage::Float32 ? 1 : 0]);
    out.boolean("xdmf", scene.output.xdmf);
    out.string("h5md_layout", kLayoutNames[scene.output.h5md_layout == OutputSettings::Layout::ThreeD ? 1 : 0]);
}

} // namespace

extern const SceneTable kOutputTable{.name = "output", .keys = kKeys, .read = read, .write = write};

} // namespace particles::detail::scene_io
