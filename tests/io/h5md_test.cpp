// particles::h5md: the H5MD 1.1 layout checked with the raw HDF5 C API, checkpoint round trips,
// resume truncation, the last-frame reader on our files and on another writer's, and errors.
#include <fcntl.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "io/hdf5_handle.hpp"
#include "particles/errors.hpp"
#include "particles/h5md.hpp"
#include "particles/version.hpp"

namespace particles {
namespace {

namespace fs = std::filesystem;
using detail::Attribute;
using detail::Dataset;
using detail::Dataspace;
using detail::Datatype;
using detail::File;
using detail::Group;
using detail::PropertyList;

// --- fixtures and sample data ------------------------------------------------------------------

class H5mdTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        m_dir = fs::temp_directory_path() /
                ("particles_h5md_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    void TearDown() override {
        // Every identifier the library opened is closed again, on success and on every error.
        EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
        std::error_code ignored;
        fs::remove_all(m_dir, ignored);
    }
    std::string file(const std::string& name) const { return (m_dir / name).string(); }

    fs::path m_dir;
};

RunParameters sampleParameters() {
    RunParameters p;
    p.scene_toml = "[world]\nsize = [100.0, 50.0]\n\n[time]\ndt = 1e-4\n# é ü\n";
    p.backend = "openmp";
    p.threads = 4;
    p.dt = 1e-4;
    p.box = {100.0, 50.0};
    return p;
}

ParticleConstants sampleConstants(std::size_t n) {
    ParticleConstants c;
    for (std::size_t i = 0; i < n; ++i) {
        c.radius.push_back(1.0 + 0.25 * static_cast<double>(i));
        c.mass.push_back(3.0 + 0.5 * static_cast<double>(i));
    }
    return c;
}

/// Frame `k` of N particles: every value distinct, so a misplaced row shows.
Snapshot sampleSnapshot(std::size_t n, std::int64_t step, int k) {
    Snapshot s;
    s.step = step;
    s.time = 1e-4 * static_cast<double>(step);
    for (std::size_t i = 0; i < n; ++i) {
        const double base = 1000.0 * k + 10.0 * static_cast<double>(i);
        s.position.push_back(base + 1.0);
        s.position.push_back(base + 2.0);
        s.velocity.push_back(-base - 3.0);
        s.velocity.push_back(-base - 4.0);
    }
    s.observables.kinetic_energy = 1.5 + k;
    s.observables.potential_energy = 2.5 + k;
    s.observables.total_energy = 4.0 + 2 * k;
    s.observables.max_overlap = 0.01 * (k + 1);
    s.observables.contact_count = 7 + k;
    return s;
}

/// A checkpoint in a scrambled memory order, with values that only survive a bitwise round trip.
Checkpoint sampleCheckpoint(std::size_t n, std::int64_t step) {
    Checkpoint c;
    c.step = step;
    c.time = 0.1 * static_cast<double>(step) / 3.0;
    c.dt = 1.0 / 3.0 * 1e-4;
    c.precision_bits = 32;
    for (std::size_t i = 0; i < n; ++i) {
        const double v = static_cast<double>(i) + static_cast<double>(step);
        c.id.push_back(static_cast<std::int64_t>((i * 3 + 1) % n));
        c.x.push_back(std::nextafter(v / 7.0, 1e9));
        c.y.push_back(static_cast<double>(static_cast<float>(v / 11.0)));
        c.dx.push_back(i == 0 ? -0.0 : 1e-300 * v);
        c.dy.push_back(std::numeric_limits<double>::denorm_min() * (i + 1));
        c.ax.push_back(-981.0 + v);
        c.ay.push_back(1e300 / (v + 1.0));
        c.radius.push_back(0.5 + 0.1 * v);
        c.inv_mass.push_back(1.0 / (1.0 + v));
    }
    c.overlap.deepest = std::nextafter(0.25 + 1e-3 * static_cast<double>(step), 1e9);
    c.overlap.deepest_step = step / 2 + 1;
    c.overlap.warned = c.overlap.deepest / 3.0;
    c.overlap.steps_over = 3 * step + 7;
    return c;
}

bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool bitwiseEqual(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// The standard file: N = 5, frames at steps 0, 100, 200, a checkpoint at 200.
void writeStandardFile(const std::string& path, std::size_t n = 5) {
    auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
    for (int k = 0; k < 3; ++k) writer->writeFrame(sampleSnapshot(n, 100 * k, k));
    writer->writeCheckpoint(sampleCheckpoint(n, 200));
    writer->close();
}

// --- raw HDF5 reading (independent of the library's readers) -----------------------------------

File openRaw(const std::string& path) {
    File f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    EXPECT_TRUE(f.valid()) << path;
    return f;
}

bool exists(hid_t f, const std::string& path) { return detail::pathExists(f, path); }

std::vector<hsize_t> shapeOf(hid_t f, const std::string& path, std::vector<hsize_t>* max_dims = nullptr) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    EXPECT_TRUE(d.valid()) << path;
    if (!d.valid()) return {};
    Dataspace s(H5Dget_space(d.get()));
    const int rank = H5Sget_simple_extent_ndims(s.get());
    std::vector<hsize_t> dims(rank), max(rank);
    H5Sget_simple_extent_dims(s.get(), dims.data(), max.data());
    if (max_dims != nullptr) *max_dims = max;
    return dims;
}

template <class T>
std::vector<T> readRaw(hid_t f, const std::string& path, hid_t memory_type) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    EXPECT_TRUE(d.valid()) << path;
    if (!d.valid()) return {};
    Dataspace s(H5Dget_space(d.get()));
    std::vector<T> values(H5Sget_simple_extent_npoints(s.get()));
    EXPECT_GE(H5Dread(d.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0) << path;
    return values;
}

/// The stored type of a dataset: class and size in bytes.
std::pair<H5T_class_t, std::size_t> typeOf(hid_t f, const std::string& path) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    Datatype t(H5Dget_type(d.get()));
    return {H5Tget_class(t.get()), H5Tget_size(t.get())};
}

std::string readRawString(hid_t f, const std::string& object, const char* attribute = nullptr) {
    const detail::Hdf5Context context("test");
    if (attribute != nullptr) {
        Attribute a(H5Aopen_by_name(f, object.c_str(), attribute, H5P_DEFAULT, H5P_DEFAULT));
        EXPECT_TRUE(a.valid()) << object << "@" << attribute;
        return a.valid() ? detail::readString(context, a.get(), true, object) : "";
    }
    Dataset d(H5Dopen2(f, object.c_str(), H5P_DEFAULT));
    EXPECT_TRUE(d.valid()) << object;
    return d.valid() ? detail::readString(context, d.get(), false, object) : "";
}

template <class T>
std::vector<T> readRawAttribute(hid_t f, const std::string& object, const char* name, hid_t memory_type) {
    Attribute a(H5Aopen_by_name(f, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT));
    EXPECT_TRUE(a.valid()) << object << "@" << name;
    if (!a.valid()) return {};
    Dataspace s(H5Aget_space(a.get()));
    std::vector<T> values(H5Sget_simple_extent_npoints(s.get()));
    EXPECT_GE(H5Aread(a.get(), memory_type, values.data()), 0);
    return values;
}

/// The target of the soft link at `path`, or "" when it is not one.
std::string softLinkTarget(hid_t f, const std::string& path) {
    H5L_info_t info{};
    if (H5Lget_info(f, path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_SOFT) return "";
    std::string target(info.u.val_size, '\0');
    if (H5Lget_val(f, path.c_str(), target.data(), target.size(), H5P_DEFAULT) < 0) return "";
    target.resize(std::strlen(target.c_str()));
    return target;
}

/// Whether the object header at `path` is one chunk inside one 4 KiB page of the file: the
/// kernel writes it in one piece, so a kill during the flush that rewrites it cannot tear it
/// (a torn header fails its checksum: the object is lost for every reader).
bool headerInOnePage(hid_t f, const std::string& path) {
    H5O_info_t info{};
    EXPECT_GE(H5Oget_info_by_name2(f, path.c_str(), &info, H5O_INFO_BASIC | H5O_INFO_HDR, H5P_DEFAULT), 0)
        << path;
    return info.hdr.nchunks == 1 && info.addr / 4096 == (info.addr + info.hdr.space.total - 1) / 4096;
}

std::vector<hsize_t> chunkOf(hid_t f, const std::string& path) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    PropertyList p(H5Dget_create_plist(d.get()));
    if (H5Pget_layout(p.get()) != H5D_CHUNKED) return {};
    std::vector<hsize_t> chunk(3, 0);
    const int rank = H5Pget_chunk(p.get(), 3, chunk.data());
    chunk.resize(rank < 0 ? 0 : rank);
    return chunk;
}

const char* const kObservables[] = {"kinetic_energy", "potential_energy", "total_energy", "max_overlap",
                                    "contact_count"};

// --- layout ------------------------------------------------------------------------------------

TEST_F(H5mdTest, WritesTheH5mdLayout) {
    const std::size_t n = 5;
    const std::string path = file("layout.h5");
    writeStandardFile(path, n);

    File f = openRaw(path);
    const hid_t id = f.get();

    for (const char* group : {"/h5md", "/h5md/author", "/h5md/creator", "/particles", "/particles/all",
                              "/particles/all/box", "/particles/all/position", "/particles/all/velocity",
                              "/observables", "/parameters", "/checkpoint"}) {
        EXPECT_TRUE(exists(id, group)) << group;
        EXPECT_EQ(detail::objectKind(id, group), H5I_GROUP) << group;
    }

    // /h5md
    EXPECT_EQ(readRawAttribute<std::int32_t>(id, "/h5md", "version", H5T_NATIVE_INT32),
              (std::vector<std::int32_t>{1, 1}));
    EXPECT_FALSE(readRawString(id, "/h5md/author", "name").empty());
    EXPECT_EQ(readRawString(id, "/h5md/creator", "name"), "particles");
    EXPECT_EQ(readRawString(id, "/h5md/creator", "version"), kVersion);

    // box
    EXPECT_EQ(readRawAttribute<std::int32_t>(id, "/particles/all/box", "dimension", H5T_NATIVE_INT32),
              (std::vector<std::int32_t>{2}));
    {
        Attribute a(H5Aopen_by_name(id, "/particles/all/box", "boundary", H5P_DEFAULT, H5P_DEFAULT));
        ASSERT_TRUE(a.valid());
        Datatype t(H5Aget_type(a.get()));
        ASSERT_EQ(H5Tget_class(t.get()), H5T_STRING);
        ASSERT_EQ(H5Tis_variable_str(t.get()), 0);
        const std::size_t size = H5Tget_size(t.get());
        Dataspace s(H5Aget_space(a.get()));
        ASSERT_EQ(H5Sget_simple_extent_npoints(s.get()), 2);
        std::string buffer(2 * size, '\0');
        ASSERT_GE(H5Aread(a.get(), t.get(), buffer.data()), 0);
        EXPECT_EQ(std::string(buffer.c_str() + 0, strnlen(buffer.c_str(), size)), "none");
        EXPECT_EQ(std::string(buffer.c_str() + size, strnlen(buffer.c_str() + size, size)), "none");
    }
    EXPECT_EQ(readRaw<double>(id, "/particles/all/box/edges", H5T_NATIVE_DOUBLE),
              (std::vector<double>{100.0, 50.0}));

    // per-particle constants
    EXPECT_EQ(shapeOf(id, "/particles/all/id"), (std::vector<hsize_t>{n}));
    EXPECT_EQ(typeOf(id, "/particles/all/id"), std::make_pair(H5T_INTEGER, std::size_t{8}));
    EXPECT_EQ(readRaw<std::int64_t>(id, "/particles/all/id", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    const ParticleConstants constants = sampleConstants(n);
    EXPECT_EQ(readRaw<double>(id, "/particles/all/radius", H5T_NATIVE_DOUBLE), constants.radius);
    EXPECT_EQ(readRaw<double>(id, "/particles/all/mass", H5T_NATIVE_DOUBLE), constants.mass);

    // position and velocity
    for (const std::string element : {"position", "velocity"}) {
        const std::string base = "/particles/all/" + element;
        std::vector<hsize_t> max;
        EXPECT_EQ(shapeOf(id, base + "/value", &max), (std::vector<hsize_t>{3, n, 2}));
        EXPECT_EQ(max, (std::vector<hsize_t>{H5S_UNLIMITED, n, 2}));
        EXPECT_EQ(chunkOf(id, base + "/value"), (std::vector<hsize_t>{1, n, 2}));
        EXPECT_EQ(typeOf(id, base + "/value"), std::make_pair(H5T_FLOAT, std::size_t{8}));
        EXPECT_EQ(shapeOf(id, base + "/step", &max), (std::vector<hsize_t>{3}));
        EXPECT_EQ(max, (std::vector<hsize_t>{H5S_UNLIMITED}));
        EXPECT_EQ(typeOf(id, base + "/step"), std::make_pair(H5T_INTEGER, std::size_t{8}));
        EXPECT_EQ(readRaw<std::int64_t>(id, base + "/step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{0, 100, 200}));
        EXPECT_EQ(readRaw<double>(id, base + "/time", H5T_NATIVE_DOUBLE),
                  (std::vector<double>{0.0, 1e-4 * 100, 1e-4 * 200}));
        std::vector<double> expected;
        for (int k = 0; k < 3; ++k) {
            const Snapshot s = sampleSnapshot(n, 100 * k, k);
            const auto& part = element == "position" ? s.position : s.velocity;
            expected.insert(expected.end(), part.begin(), part.end());
        }
        EXPECT_EQ(readRaw<double>(id, base + "/value", H5T_NATIVE_DOUBLE), expected) << element;
    }

    // observables
    for (const std::string name : kObservables) {
        const std::string base = "/observables/" + name;
        std::vector<hsize_t> max;
        EXPECT_EQ(shapeOf(id, base + "/value", &max), (std::vector<hsize_t>{3})) << name;
        EXPECT_EQ(max, (std::vector<hsize_t>{H5S_UNLIMITED}));
        EXPECT_EQ(readRaw<std::int64_t>(id, base + "/step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{0, 100, 200}));
        EXPECT_EQ(readRaw<double>(id, base + "/time", H5T_NATIVE_DOUBLE).size(), 3u);
    }
    EXPECT_EQ(typeOf(id, "/observables/contact_count/value"), std::make_pair(H5T_INTEGER, std::size_t{8}));
    EXPECT_EQ(readRaw<std::int64_t>(id, "/observables/contact_count/value", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{7, 8, 9}));
    EXPECT_EQ(typeOf(id, "/observables/kinetic_energy/value"), std::make_pair(H5T_FLOAT, std::size_t{8}));
    EXPECT_EQ(readRaw<double>(id, "/observables/kinetic_energy/value", H5T_NATIVE_DOUBLE),
              (std::vector<double>{1.5, 2.5, 3.5}));
    EXPECT_EQ(readRaw<double>(id, "/observables/total_energy/value", H5T_NATIVE_DOUBLE),
              (std::vector<double>{4.0, 6.0, 8.0}));

    // parameters
    const RunParameters p = sampleParameters();
    EXPECT_EQ(readRawString(id, "/parameters/scene"), p.scene_toml);
    EXPECT_EQ(readRawString(id, "/parameters/program_version"), kVersion);
    EXPECT_EQ(readRawString(id, "/parameters/backend"), "openmp");
    EXPECT_EQ(readRaw<std::int32_t>(id, "/parameters/threads", H5T_NATIVE_INT32), (std::vector<std::int32_t>{4}));
    EXPECT_EQ(readRaw<double>(id, "/parameters/dt", H5T_NATIVE_DOUBLE), (std::vector<double>{1e-4}));
    EXPECT_EQ(readRaw<double>(id, "/parameters/box", H5T_NATIVE_DOUBLE), (std::vector<double>{100.0, 50.0}));

    // the count of complete frames
    EXPECT_EQ(readRawAttribute<std::int64_t>(id, "/particles/all", "frames", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{3}));
    // Every header that a frame rewrites (the extent of each series, the count) lies in one page.
    EXPECT_TRUE(headerInOnePage(id, "/particles/all"));
    std::vector<std::string> elements{"/particles/all/position", "/particles/all/velocity"};
    for (const char* name : kObservables) elements.push_back(std::string("/observables/") + name);
    for (const std::string& element : elements) {
        for (const char* part : {"/step", "/time", "/value"})
            EXPECT_TRUE(headerInOnePage(id, element + part)) << element + part;
    }

    // checkpoint: the first one goes to slot 0, which /checkpoint names and mirrors
    const Checkpoint c = sampleCheckpoint(n, 200);
    EXPECT_EQ(readRawAttribute<std::int32_t>(id, "/checkpoint", "slot", H5T_NATIVE_INT32),
              (std::vector<std::int32_t>{0}));
    for (const std::string object : {"/checkpoint", "/checkpoint/slot0"}) {
        SCOPED_TRACE(object);
        EXPECT_EQ(readRawAttribute<std::int64_t>(id, object, "step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{200}));
        EXPECT_EQ(readRawAttribute<double>(id, object, "time", H5T_NATIVE_DOUBLE), (std::vector<double>{c.time}));
        EXPECT_EQ(readRawAttribute<double>(id, object, "dt", H5T_NATIVE_DOUBLE), (std::vector<double>{c.dt}));
        EXPECT_EQ(readRawAttribute<std::int32_t>(id, object, "precision_bits", H5T_NATIVE_INT32),
                  (std::vector<std::int32_t>{32}));
    }
    EXPECT_EQ(readRawAttribute<std::int64_t>(id, "/checkpoint/slot1", "step", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{-1})); // never written
    EXPECT_EQ(softLinkTarget(id, "/checkpoint/current"), "slot0");
    for (const char* name : {"id", "x", "y", "dx", "dy", "ax", "ay", "radius", "inv_mass"}) {
        SCOPED_TRACE(name);
        EXPECT_EQ(softLinkTarget(id, std::string("/checkpoint/") + name), std::string("current/") + name);
        for (const char* slot : {"/checkpoint/", "/checkpoint/slot0/", "/checkpoint/slot1/"}) {
            const std::string path = slot + std::string(name);
            EXPECT_EQ(detail::objectKind(id, path), H5I_DATASET) << path;
            EXPECT_EQ(shapeOf(id, path), (std::vector<hsize_t>{n})) << path;
            EXPECT_EQ(typeOf(id, path), std::make_pair(std::string_view(name) == "id" ? H5T_INTEGER : H5T_FLOAT,
                                                       std::size_t{8})) << path;
        }
    }
    EXPECT_EQ(readRaw<std::int64_t>(id, "/checkpoint/id", H5T_NATIVE_INT64), c.id);
    EXPECT_TRUE(bitwiseEqual(readRaw<double>(id, "/checkpoint/x", H5T_NATIVE_DOUBLE), c.x));
    EXPECT_TRUE(bitwiseEqual(readRaw<double>(id, "/checkpoint/slot0/inv_mass", H5T_NATIVE_DOUBLE), c.inv_mass));
}

TEST_F(H5mdTest, LargeParticleCountsUseBoundedChunks) {
    const std::size_t n = 70000;
    const std::string path = file("large.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
        writer->writeFrame(sampleSnapshot(n, 0, 0));
        writer->close();
    }
    File f = openRaw(path);
    EXPECT_EQ(chunkOf(f.get(), "/particles/all/position/value"), (std::vector<hsize_t>{1, 65536, 2}));
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 0, 0).position);
}

TEST_F(H5mdTest, ZeroFramesAndEmptySceneText) {
    const std::string path = file("empty.h5");
    RunParameters parameters = sampleParameters();
    parameters.scene_toml.clear();
    H5mdWriter::create(path, parameters, sampleConstants(3))->close();
    File f = openRaw(path);
    EXPECT_EQ(shapeOf(f.get(), "/particles/all/position/value"), (std::vector<hsize_t>{0, 3, 2}));
    EXPECT_EQ(readRawString(f.get(), "/parameters/scene"), "");
    EXPECT_THROW(readLastFrame(path), IoError); // no frames yet
}

TEST_F(H5mdTest, NoParticles) {
    const std::string path = file("none.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(0));
        writer->writeFrame(sampleSnapshot(0, 0, 0));
        writer->writeCheckpoint(sampleCheckpoint(0, 0));
        writer->close();
    }
    File f = openRaw(path);
    EXPECT_EQ(shapeOf(f.get(), "/particles/all/position/value"), (std::vector<hsize_t>{1, 0, 2}));
    f.reset();
    EXPECT_TRUE(readLastFrame(path).position.empty());
    EXPECT_TRUE(readResumeData(path).checkpoint.x.empty());
}

// --- checkpoints and resume --------------------------------------------------------------------

TEST_F(H5mdTest, ResumeDataIsTheCheckpointBitForBit) {
    const std::size_t n = 6;
    const std::string path = file("resume.h5");
    RunParameters parameters = sampleParameters();
    // Longer than the 64 KiB an attribute can hold.
    for (int i = 0; i < 3000; ++i) parameters.scene_toml += "# padding line " + std::to_string(i) + " ✓\n";
    const Checkpoint expected = sampleCheckpoint(n, 300);
    {
        auto writer = H5mdWriter::create(path, parameters, sampleConstants(n));
        writer->writeFrame(sampleSnapshot(n, 0, 0));
        writer->writeCheckpoint(sampleCheckpoint(n, 0));
        writer->writeFrame(sampleSnapshot(n, 300, 1));
        writer->writeCheckpoint(expected); // replaces the first
        writer->close();
    }
    const ResumeData data = readResumeData(path);
    EXPECT_EQ(data.parameters.scene_toml, parameters.scene_toml);
    EXPECT_EQ(data.parameters.backend, parameters.backend);
    EXPECT_EQ(data.parameters.threads, parameters.threads);
    EXPECT_TRUE(bitwiseEqual(data.parameters.dt, parameters.dt));
    EXPECT_EQ(data.parameters.box, parameters.box);

    const Checkpoint& c = data.checkpoint;
    EXPECT_EQ(c.step, expected.step);
    EXPECT_TRUE(bitwiseEqual(c.time, expected.time));
    EXPECT_TRUE(bitwiseEqual(c.dt, expected.dt));
    EXPECT_EQ(c.precision_bits, expected.precision_bits);
    EXPECT_EQ(c.id, expected.id);
    EXPECT_TRUE(bitwiseEqual(c.x, expected.x));
    EXPECT_TRUE(bitwiseEqual(c.y, expected.y));
    EXPECT_TRUE(bitwiseEqual(c.dx, expected.dx));
    EXPECT_TRUE(std::signbit(c.dx[0]));
    EXPECT_TRUE(bitwiseEqual(c.dy, expected.dy));
    EXPECT_TRUE(bitwiseEqual(c.ax, expected.ax));
    EXPECT_TRUE(bitwiseEqual(c.ay, expected.ay));
    EXPECT_TRUE(bitwiseEqual(c.radius, expected.radius));
    EXPECT_TRUE(bitwiseEqual(c.inv_mass, expected.inv_mass));
    EXPECT_TRUE(bitwiseEqual(c.overlap.deepest, expected.overlap.deepest));
    EXPECT_EQ(c.overlap.deepest_step, expected.overlap.deepest_step);
    EXPECT_TRUE(bitwiseEqual(c.overlap.warned, expected.overlap.warned));
    EXPECT_EQ(c.overlap.steps_over, expected.overlap.steps_over);
}

// --- crash consistency ---------------------------------------------------------------------------

/// Overwrites the scalar attribute <object>@<name> of an existing file.
template <class T>
void writeRawAttribute(const std::string& path, const std::string& object, const char* name, hid_t memory_type,
                       T value) {
    File f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    ASSERT_TRUE(f.valid());
    detail::Object holder(H5Oopen(f.get(), object.c_str(), H5P_DEFAULT));
    Attribute a(H5Aopen(holder.get(), name, H5P_DEFAULT));
    ASSERT_TRUE(a.valid()) << object << "@" << name;
    ASSERT_GE(H5Awrite(a.get(), memory_type, &value), 0);
}

/// Overwrites the whole dataset at `dataset` with `values`.
void writeRawDoubles(const std::string& path, const std::string& dataset, const std::vector<double>& values) {
    File f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    ASSERT_TRUE(f.valid());
    Dataset d(H5Dopen2(f.get(), dataset.c_str(), H5P_DEFAULT));
    ASSERT_TRUE(d.valid()) << dataset;
    ASSERT_GE(H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
}

void expectCheckpoint(const Checkpoint& c, const Checkpoint& expected) {
    EXPECT_EQ(c.step, expected.step);
    EXPECT_TRUE(bitwiseEqual(c.time, expected.time));
    EXPECT_EQ(c.id, expected.id);
    const std::vector<double>* got[] = {&c.x, &c.y, &c.dx, &c.dy, &c.ax, &c.ay, &c.radius, &c.inv_mass};
    const std::vector<double>* want[] = {&expected.x,  &expected.y,  &expected.dx,     &expected.dy,
                                         &expected.ax, &expected.ay, &expected.radius, &expected.inv_mass};
    for (std::size_t a = 0; a < std::size(got); ++a) EXPECT_TRUE(bitwiseEqual(*got[a], *want[a])) << "array " << a;
    EXPECT_TRUE(bitwiseEqual(c.overlap.deepest, expected.overlap.deepest));
    EXPECT_EQ(c.overlap.deepest_step, expected.overlap.deepest_step);
    EXPECT_TRUE(bitwiseEqual(c.overlap.warned, expected.overlap.warned));
    EXPECT_EQ(c.overlap.steps_over, expected.overlap.steps_over);
}

void expectIoError(const std::function<void()>& call, const std::string& path, const std::string& text);

TEST_F(H5mdTest, CheckpointsAlternateBetweenTwoSlotsAndAllocateNothing) {
    const std::size_t n = 6;
    const std::string path = file("slots.h5");
    auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
    writer->writeFrame(sampleSnapshot(n, 0, 0));
    hsize_t size_after_two = 0;
    for (int k = 0; k < 6; ++k) {
        writer->writeCheckpoint(sampleCheckpoint(n, 100 * k));
        File f = openRaw(path);
        EXPECT_EQ(readRawAttribute<std::int32_t>(f.get(), "/checkpoint", "slot", H5T_NATIVE_INT32),
                  (std::vector<std::int32_t>{k % 2}));
        EXPECT_EQ(softLinkTarget(f.get(), "/checkpoint/current"), k % 2 == 0 ? "slot0" : "slot1");
        // The slot not named holds the checkpoint before, intact.
        const std::string other = k % 2 == 0 ? "/checkpoint/slot1" : "/checkpoint/slot0";
        EXPECT_EQ(readRawAttribute<std::int64_t>(f.get(), other, "step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{k == 0 ? -1 : 100 * (k - 1)}));
        if (k > 0) {
            EXPECT_TRUE(bitwiseEqual(readRaw<double>(f.get(), other + "/x", H5T_NATIVE_DOUBLE),
                                     sampleCheckpoint(n, 100 * (k - 1)).x));
        }
        // Every header a checkpoint or a frame count rewrites stays one chunk in one page (rewritten
        // in one piece), and checkpoints take no file space once both slots have held one.
        for (const char* object : {"/checkpoint", "/checkpoint/slot0", "/checkpoint/slot1", "/particles/all"})
            EXPECT_TRUE(headerInOnePage(f.get(), object)) << object;
        hsize_t size = 0;
        ASSERT_GE(H5Fget_filesize(f.get(), &size), 0);
        if (k == 1) size_after_two = size;
        if (k > 1) {
            EXPECT_EQ(size, size_after_two) << "checkpoint " << k;
        }
        f.reset();
        expectCheckpoint(readResumeData(path).checkpoint, sampleCheckpoint(n, 100 * k));
    }
    writer->close();
}

TEST_F(H5mdTest, AnUncommittedOrHalfCommittedCheckpointIsNeverTaken) {
    // The states a kill can leave, made by hand: committed checkpoints at 100 (slot 0) and 200
    // (slot 1), then the one of step 300 on its way into slot 0.
    const std::size_t n = 5;
    const std::string path = file("torn.h5");
    auto writeBase = [&] {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
        writer->writeFrame(sampleSnapshot(n, 100, 1));
        writer->writeCheckpoint(sampleCheckpoint(n, 100));
        writer->writeFrame(sampleSnapshot(n, 200, 2));
        writer->writeCheckpoint(sampleCheckpoint(n, 200));
        writer->close();
    };
    const Checkpoint c200 = sampleCheckpoint(n, 200), c300 = sampleCheckpoint(n, 300);
    auto fillSlot0With300 = [&] {
        writeRawDoubles(path, "/checkpoint/slot0/x", c300.x);
        writeRawDoubles(path, "/checkpoint/slot0/y", c300.y);
        writeRawAttribute<std::int64_t>(path, "/checkpoint/slot0", "step", H5T_NATIVE_INT64, 300);
    };
    {
        SCOPED_TRACE("killed while writing the slot: its arrays are new, its step is old");
        writeBase();
        writeRawDoubles(path, "/checkpoint/slot0/x", c300.x);
        expectCheckpoint(readResumeData(path).checkpoint, c200);
        // Resuming writes the next checkpoint into that slot again, not over the committed one.
        auto writer = H5mdWriter::openForResume(path);
        EXPECT_EQ(writer->frameCount(), 2);
        writer->writeFrame(sampleSnapshot(n, 300, 3));
        writer->writeCheckpoint(c300);
        writer->close();
        expectCheckpoint(readResumeData(path).checkpoint, c300);
        File f = openRaw(path);
        EXPECT_EQ(readRawAttribute<std::int64_t>(f.get(), "/checkpoint/slot1", "step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{200}));
    }
    {
        SCOPED_TRACE("killed while committing: the slot is named, the mirror still says 200");
        writeBase();
        fillSlot0With300();
        writeRawAttribute<std::int32_t>(path, "/checkpoint", "slot", H5T_NATIVE_INT32, 0);
        expectCheckpoint(readResumeData(path).checkpoint, c200);
    }
    {
        SCOPED_TRACE("killed while committing: the mirror says 300, the old slot is named");
        writeBase();
        fillSlot0With300();
        writeRawAttribute<std::int64_t>(path, "/checkpoint", "step", H5T_NATIVE_INT64, 300);
        const Checkpoint c = readResumeData(path).checkpoint;
        EXPECT_EQ(c.step, 300);
        EXPECT_TRUE(bitwiseEqual(c.x, c300.x));
        EXPECT_EQ(H5mdWriter::openForResume(path)->frameCount(), 2); // frames up to 300: both
    }
    {
        SCOPED_TRACE("no slot holds the step that /checkpoint names");
        writeBase();
        writeRawAttribute<std::int64_t>(path, "/checkpoint", "step", H5T_NATIVE_INT64, 250);
        expectIoError([&] { readResumeData(path); }, path, "inconsistent");
        expectIoError([&] { H5mdWriter::openForResume(path); }, path, "inconsistent");
    }
}

TEST_F(H5mdTest, RowsPastTheFrameCountAreNotFrames) {
    // Killed after a frame's rows were flushed, before its count was: the rows are there, the
    // count says they are not (and an index may point past the end of the file's allocation).
    const std::size_t n = 4;
    const std::string path = file("uncounted.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
        for (int k = 0; k < 3; ++k) {
            writer->writeFrame(sampleSnapshot(n, 100 * k, k));
            writer->writeCheckpoint(sampleCheckpoint(n, 100 * k));
        }
        writer->close();
    }
    writeRawAttribute<std::int64_t>(path, "/particles/all", "frames", H5T_NATIVE_INT64, 2);
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 100, 1).position);
    EXPECT_EQ(readLastFrame(path).velocity, sampleSnapshot(n, 100, 1).velocity);
    {
        auto writer = H5mdWriter::openForResume(path); // the checkpoint is at 200: the count wins
        EXPECT_EQ(writer->frameCount(), 2);
        writer->writeFrame(sampleSnapshot(n, 200, 7));
        writer->close();
    }
    File f = openRaw(path);
    EXPECT_EQ(shapeOf(f.get(), "/particles/all/position/value"), (std::vector<hsize_t>{3, n, 2}));
    EXPECT_EQ(readRawAttribute<std::int64_t>(f.get(), "/particles/all", "frames", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{3}));
    f.reset();
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 200, 7).position);

    writeRawAttribute<std::int64_t>(path, "/particles/all", "frames", H5T_NATIVE_INT64, 0);
    expectIoError([&] { readLastFrame(path); }, path, "no frames");
}

TEST_F(H5mdTest, OpenForResumeDropsFramesAfterTheCheckpointAndAppends) {
    const std::size_t n = 4;
    const std::string path = file("truncate.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
        writer->writeFrame(sampleSnapshot(n, 0, 0));
        writer->writeFrame(sampleSnapshot(n, 100, 1));
        writer->writeCheckpoint(sampleCheckpoint(n, 100));
        writer->writeFrame(sampleSnapshot(n, 200, 2)); // killed before its checkpoint
        EXPECT_EQ(writer->frameCount(), 3);
        writer->close();
    }
    {
        auto writer = H5mdWriter::openForResume(path);
        EXPECT_EQ(writer->frameCount(), 2);
        writer->writeFrame(sampleSnapshot(n, 200, 12));
        writer->writeCheckpoint(sampleCheckpoint(n, 200));
        writer->writeFrame(sampleSnapshot(n, 300, 13));
        writer->writeCheckpoint(sampleCheckpoint(n, 300));
        EXPECT_EQ(writer->frameCount(), 4);
        writer->close();
    }
    File f = openRaw(path);
    const std::vector<std::int64_t> steps{0, 100, 200, 300};
    for (const std::string series : {"/particles/all/position", "/particles/all/velocity", "/observables/kinetic_energy",
                                     "/observables/potential_energy", "/observables/total_energy",
                                     "/observables/max_overlap", "/observables/contact_count"}) {
        EXPECT_EQ(readRaw<std::int64_t>(f.get(), series + "/step", H5T_NATIVE_INT64), steps) << series;
        EXPECT_EQ(readRaw<double>(f.get(), series + "/time", H5T_NATIVE_DOUBLE).size(), 4u) << series;
        EXPECT_EQ(shapeOf(f.get(), series + "/value").at(0), 4u) << series;
    }
    std::vector<double> expected;
    for (const auto& [step, k] : std::vector<std::pair<int, int>>{{0, 0}, {100, 1}, {200, 12}, {300, 13}}) {
        const auto s = sampleSnapshot(n, step, k);
        expected.insert(expected.end(), s.position.begin(), s.position.end());
    }
    EXPECT_EQ(readRaw<double>(f.get(), "/particles/all/position/value", H5T_NATIVE_DOUBLE), expected);
    EXPECT_EQ(readRaw<std::int64_t>(f.get(), "/observables/contact_count/value", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{7, 8, 19, 20}));
    f.reset();
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 300, 13).position);
    EXPECT_EQ(readResumeData(path).checkpoint.step, 300);
}

TEST_F(H5mdTest, OpenForResumeCutsSeriesOfUnequalLength) {
    // A run killed in the middle of a frame: position got frame 2, the observables did not.
    const std::size_t n = 3;
    const std::string path = file("ragged.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
        writer->writeFrame(sampleSnapshot(n, 0, 0));
        writer->writeFrame(sampleSnapshot(n, 100, 1));
        writer->writeCheckpoint(sampleCheckpoint(n, 100));
        writer->writeFrame(sampleSnapshot(n, 200, 2));
        writer->close();
    }
    {
        File f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
        ASSERT_TRUE(f.valid());
        for (const char* name : {"step", "time", "value"}) {
            Dataset d(H5Dopen2(f.get(), (std::string("/observables/max_overlap/") + name).c_str(), H5P_DEFAULT));
            const hsize_t one = 1;
            ASSERT_GE(H5Dset_extent(d.get(), &one), 0);
        }
    }
    auto writer = H5mdWriter::openForResume(path);
    EXPECT_EQ(writer->frameCount(), 1);
    writer->writeFrame(sampleSnapshot(n, 100, 5));
    writer->close();
    File f = openRaw(path);
    EXPECT_EQ(readRaw<std::int64_t>(f.get(), "/particles/all/velocity/step", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{0, 100}));
    EXPECT_EQ(readRaw<std::int64_t>(f.get(), "/observables/max_overlap/step", H5T_NATIVE_INT64),
              (std::vector<std::int64_t>{0, 100}));
}

TEST_F(H5mdTest, AFileLeftWithoutClosingIsReadableUpToItsLastFrame) {
    // A child process writes two frames and a checkpoint, then dies without closing the file.
    const std::size_t n = 5;
    const std::string path = file("killed.h5");
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        try {
            auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
            writer->writeFrame(sampleSnapshot(n, 0, 0));
            writer->writeFrame(sampleSnapshot(n, 100, 1));
            writer->writeCheckpoint(sampleCheckpoint(n, 100));
            writer.release(); // never closed
        } catch (...) {
            std::_Exit(2);
        }
        std::_Exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);

    // A version 2 superblock, whose "open for writing" flag no reader enforces (version 3 would
    // make every reader refuse the file until `h5clear` is run).
    {
        std::ifstream in(path, std::ios::binary);
        char signature[9] = {};
        in.read(signature, sizeof signature);
        EXPECT_EQ(std::string(signature, 8), "\x89HDF\r\n\x1a\n");
        EXPECT_EQ(static_cast<int>(signature[8]), 2) << "superblock version";
    }
    if (fs::exists("/usr/bin/h5dump")) {
        const std::string command = "/usr/bin/h5dump '" + path + "' > /dev/null 2>&1";
        EXPECT_EQ(std::system(command.c_str()), 0);
    }
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 100, 1).position);
    EXPECT_EQ(readResumeData(path).checkpoint.step, 100);
    auto writer = H5mdWriter::openForResume(path);
    EXPECT_EQ(writer->frameCount(), 2);
    writer->writeFrame(sampleSnapshot(n, 200, 2));
    writer->close();
    EXPECT_EQ(readLastFrame(path).velocity, sampleSnapshot(n, 200, 2).velocity);
}

/// Rows [0, frames) of the dataset at `path` (frames × the size of a row).
std::vector<double> readRows(hid_t f, const std::string& path, hsize_t frames) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    EXPECT_TRUE(d.valid()) << path;
    if (!d.valid()) return {};
    Dataspace space(H5Dget_space(d.get()));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> count(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), count.data(), nullptr);
    EXPECT_GE(count[0], frames) << path;
    count[0] = frames;
    const std::vector<hsize_t> start(count.size(), 0);
    std::size_t size = 1;
    for (hsize_t c : count) size *= static_cast<std::size_t>(c);
    std::vector<double> values(size);
    if (size == 0) return values;
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    Dataspace memory(H5Screate_simple(rank, count.data(), nullptr));
    EXPECT_GE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, values.data()), 0)
        << path << ": the counted rows do not read";
    return values;
}

TEST_F(H5mdTest, WritersKilledAtRandomMomentsLeaveReadableResumableFiles) {
    // Children write frames and checkpoints as fast as they can, so that a kill lands in HDF5's
    // writes and flushes nearly every time, and are killed with SIGKILL a random delay after they
    // created the file. Every file holds its counted frames intact, the checkpoint of a complete
    // step, and resumes.
    const std::size_t n = 40;
    const unsigned seed = std::random_device{}();
    std::mt19937 random(seed);
    std::uniform_int_distribution<int> delay_us(0, 60000);
    for (int trial = 0; trial < 30 && !HasFailure(); ++trial) {
        const int delay = delay_us(random);
        SCOPED_TRACE("seed " + std::to_string(seed) + ", trial " + std::to_string(trial) + ": killed after " +
                     std::to_string(delay) + " us");
        const std::string path = file("killed" + std::to_string(trial) + ".h5");
        int created[2];
        ASSERT_EQ(::pipe(created), 0);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            try {
                auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
                if (::write(created[1], "c", 1) != 1) std::_Exit(3);
                for (int k = 0;; ++k) {
                    writer->writeFrame(sampleSnapshot(n, 10 * k, k));
                    writer->writeCheckpoint(sampleCheckpoint(n, 10 * k));
                }
            } catch (...) {
                std::_Exit(2);
            }
        }
        ::close(created[1]);
        char byte = 0;
        const bool ready = ::read(created[0], &byte, 1) == 1;
        ::close(created[0]);
        if (ready) ::usleep(static_cast<useconds_t>(delay));
        ::kill(child, SIGKILL);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(ready && WIFSIGNALED(status)) << "the writer failed: status " << status;

        std::int64_t frames = 0;
        try {
            File f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
            ASSERT_TRUE(f.valid()) << "the killed file does not open";
            const detail::Hdf5Context context(path);
            frames = detail::committedFrames(context, f.get());
            ASSERT_GE(frames, 0);
            std::vector<double> position, velocity;
            for (std::int64_t k = 0; k < frames; ++k) {
                const Snapshot s = sampleSnapshot(n, 10 * k, static_cast<int>(k));
                position.insert(position.end(), s.position.begin(), s.position.end());
                velocity.insert(velocity.end(), s.velocity.begin(), s.velocity.end());
            }
            const auto rows = static_cast<hsize_t>(frames);
            EXPECT_EQ(readRows(f.get(), "/particles/all/position/value", rows), position);
            EXPECT_EQ(readRows(f.get(), "/particles/all/velocity/value", rows), velocity);
            EXPECT_EQ(readRows(f.get(), "/observables/contact_count/value", rows).size(), rows);
            f.reset();
            if (frames == 0) continue;

            const Snapshot last = sampleSnapshot(n, 10 * (frames - 1), static_cast<int>(frames - 1));
            const LoadedFrame frame = readLastFrame(path);
            EXPECT_EQ(frame.position, last.position);
            EXPECT_EQ(frame.velocity, last.velocity);
            // The checkpoint of the last frame, or of the one before (killed between the two).
            ResumeData data;
            try {
                data = readResumeData(path);
            } catch (const IoError&) {
                EXPECT_EQ(frames, 1) << "no checkpoint, but " << frames << " frames";
                continue;
            }
            const std::int64_t step = data.checkpoint.step;
            EXPECT_TRUE(step == last.step || step == last.step - 10) << step << " for a last frame at " << last.step;
            expectCheckpoint(data.checkpoint, sampleCheckpoint(n, step));

            auto writer = H5mdWriter::openForResume(path);
            EXPECT_EQ(writer->frameCount(), step / 10 + 1);
            for (std::int64_t k = step / 10 + 1; k < step / 10 + 3; ++k) {
                writer->writeFrame(sampleSnapshot(n, 10 * k, static_cast<int>(k)));
                writer->writeCheckpoint(sampleCheckpoint(n, 10 * k));
            }
            writer->close();
            const Snapshot appended = sampleSnapshot(n, step + 20, static_cast<int>(step / 10 + 2));
            EXPECT_EQ(readLastFrame(path).position, appended.position);
            expectCheckpoint(readResumeData(path).checkpoint, sampleCheckpoint(n, step + 20));
        } catch (const std::exception& error) {
            ADD_FAILURE() << error.what();
        }
    }
}

// --- the overlap monitor's record -------------------------------------------------------------

// Issue 14, item 5: the checkpoint carries the overlap monitor's record, on the slot it belongs to,
// so that a resumed run reports the deepest overlap of the whole run. A slot of an earlier file
// lacks it: it reads as zero (the monitor starts afresh, as before) and is added on the next write.
TEST_F(H5mdTest, CheckpointCarriesTheOverlapMonitorsRecord) {
    const std::size_t n = 4;
    const std::string path = file("overlap.h5");
    writeStandardFile(path, n); // checkpoint of step 200 in slot 0
    const Checkpoint c = sampleCheckpoint(n, 200);
    {
        File f = openRaw(path);
        EXPECT_EQ(readRawAttribute<double>(f.get(), "/checkpoint/slot0", "overlap_deepest", H5T_NATIVE_DOUBLE),
                  (std::vector<double>{c.overlap.deepest}));
        EXPECT_EQ(readRawAttribute<std::int64_t>(f.get(), "/checkpoint/slot0", "overlap_deepest_step", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{101}));
        EXPECT_EQ(readRawAttribute<double>(f.get(), "/checkpoint/slot0", "overlap_warned", H5T_NATIVE_DOUBLE),
                  (std::vector<double>{c.overlap.warned}));
        EXPECT_EQ(readRawAttribute<std::int64_t>(f.get(), "/checkpoint/slot0", "overlap_steps_over", H5T_NATIVE_INT64),
                  (std::vector<std::int64_t>{607}));
        // The slot never written holds an empty record, created with the file.
        EXPECT_EQ(readRawAttribute<double>(f.get(), "/checkpoint/slot1", "overlap_deepest", H5T_NATIVE_DOUBLE),
                  (std::vector<double>{0.0}));
        EXPECT_TRUE(headerInOnePage(f.get(), "/checkpoint/slot0"));
    }
    expectCheckpoint(readResumeData(path).checkpoint, c);

    // A file of an earlier version: no record on its slots.
    {
        File f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
        ASSERT_TRUE(f.valid());
        for (const char* slot : detail::kCheckpointSlots)
            for (const char* name : {"overlap_deepest", "overlap_deepest_step", "overlap_warned", "overlap_steps_over"})
                ASSERT_GE(H5Adelete_by_name(f.get(), slot, name, H5P_DEFAULT), 0) << slot << "@" << name;
    }
    const Checkpoint old = readResumeData(path).checkpoint;
    EXPECT_EQ(old.step, 200);
    EXPECT_EQ(old.overlap.deepest, 0.0);
    EXPECT_EQ(old.overlap.deepest_step, 0);
    EXPECT_EQ(old.overlap.warned, 0.0);
    EXPECT_EQ(old.overlap.steps_over, 0);
    // Resumed by this version: the next checkpoint (slot 1) gets its record, and so does slot 0 after it.
    for (const std::int64_t step : {300, 400}) {
        auto writer = H5mdWriter::openForResume(path);
        writer->writeFrame(sampleSnapshot(n, step, static_cast<int>(step / 100)));
        writer->writeCheckpoint(sampleCheckpoint(n, step));
        writer->close();
        expectCheckpoint(readResumeData(path).checkpoint, sampleCheckpoint(n, step));
    }
}

// --- frame storage: output.compression, output.precision ---------------------------------------

/// The filters of a dataset, in order (H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, …).
std::vector<H5Z_filter_t> filtersOf(hid_t f, const std::string& path) {
    Dataset d(H5Dopen2(f, path.c_str(), H5P_DEFAULT));
    PropertyList p(H5Dget_create_plist(d.get()));
    std::vector<H5Z_filter_t> filters;
    const int count = H5Pget_nfilters(p.get());
    for (int i = 0; i < count; ++i) {
        unsigned flags = 0, config = 0;
        std::size_t values = 0;
        char name[64];
        filters.push_back(H5Pget_filter2(p.get(), static_cast<unsigned>(i), &flags, &values, nullptr, sizeof name,
                                         name, &config));
    }
    return filters;
}

/// A frame of n disks whose values, like a real pile's, change smoothly from disk to disk.
Snapshot smoothSnapshot(std::size_t n, std::int64_t step, int k) {
    Snapshot s = sampleSnapshot(n, step, k);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) / static_cast<double>(n);
        s.position[2 * i] = 300.0 * t + 0.01 * k + 1.0 / 3.0;
        s.position[2 * i + 1] = 50.0 + 20.0 * std::sin(40.0 * t) + 0.1 * k;
        s.velocity[2 * i] = 0.5 * std::cos(7.0 * t + k);
        s.velocity[2 * i + 1] = -9.81 * 1e-3 * k + 1e-3 * t;
    }
    return s;
}

// Issue 14, item 12: shuffle + deflate and float32 frames. The per-particle series carry the
// filters and the type; everything else (the checkpoint above all: --resume stays exact) stays
// float64 and uncompressed (frames and checkpoint carry a Fletcher32 checksum, issue 18). Every reader reads every combination, and a resumed writer appends in
// the file's own storage.
TEST_F(H5mdTest, FramesStoredDeflatedOrAsFloat32ReadBackAndResume) {
    const std::size_t n = 3000;
    struct Case {
        const char* name;
        FrameStorage storage;
    };
    FrameStorage deflate, float32, both;
    deflate.deflate = true;
    float32.float32 = true;
    both.deflate = both.float32 = true;
    hsize_t plain_bytes = 0;
    for (const Case& c : {Case{"plain", {}}, Case{"deflate", deflate}, Case{"float32", float32}, Case{"both", both}}) {
        SCOPED_TRACE(c.name);
        const std::string path = file(std::string(c.name) + ".h5");
        RunParameters parameters = sampleParameters();
        parameters.storage = c.storage;
        {
            auto writer = H5mdWriter::create(path, parameters, sampleConstants(n));
            for (int k = 0; k < 4; ++k) writer->writeFrame(smoothSnapshot(n, 100 * k, k));
            writer->writeCheckpoint(sampleCheckpoint(n, 300));
            writer->close();
        }
        const std::size_t bytes = c.storage.float32 ? 4 : 8;
        const std::vector<H5Z_filter_t> expected_filters =
            c.storage.deflate ? std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32}
                              : std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32};
        hsize_t stored = 0;
        {
            File f = openRaw(path);
            for (const char* element : {"/particles/all/position/value", "/particles/all/velocity/value"}) {
                EXPECT_EQ(typeOf(f.get(), element), std::make_pair(H5T_FLOAT, bytes)) << element;
                EXPECT_EQ(filtersOf(f.get(), element), expected_filters) << element;
                EXPECT_EQ(chunkOf(f.get(), element), (std::vector<hsize_t>{1, n, 2})) << element;
                Dataset d(H5Dopen2(f.get(), element, H5P_DEFAULT));
                stored += H5Dget_storage_size(d.get());
            }
            for (const char* name : detail::kCheckpointDatasets) {
                const std::string path_in_slot = std::string("/checkpoint/slot0/") + name;
                EXPECT_EQ(typeOf(f.get(), path_in_slot).second, std::size_t{8}) << path_in_slot;
                // Uncompressed, with a checksum (issue 18).
                EXPECT_EQ(filtersOf(f.get(), path_in_slot), std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32}) << path_in_slot;
            }
            EXPECT_EQ(typeOf(f.get(), "/observables/total_energy/value"), std::make_pair(H5T_FLOAT, std::size_t{8}));
            EXPECT_TRUE(filtersOf(f.get(), "/observables/total_energy/value").empty());
        }
        if (std::string_view(c.name) == "plain") {
            plain_bytes = stored;
        } else {
            EXPECT_LT(stored, plain_bytes) << "stored bytes of position and velocity";
        }
        if (c.storage.float32 && !c.storage.deflate) {
            // Half the values' bytes; each of the 8 chunks (2 series, 4 frames) keeps its 4-byte checksum.
            const hsize_t checksums = 8 * 4;
            EXPECT_EQ(stored, (plain_bytes - checksums) / 2 + checksums);
        }

        // Values: exact, or rounded once to float32.
        auto stored_value = [&](double v) { return c.storage.float32 ? static_cast<double>(static_cast<float>(v)) : v; };
        auto expected_frame = [&](int k) {
            Snapshot s = smoothSnapshot(n, 100 * k, k);
            for (auto* part : {&s.position, &s.velocity})
                for (double& v : *part) v = stored_value(v);
            return s;
        };
        const LoadedFrame last = readLastFrame(path);
        EXPECT_TRUE(last.position == expected_frame(3).position);
        EXPECT_TRUE(last.velocity == expected_frame(3).velocity);
        expectCheckpoint(readResumeData(path).checkpoint, sampleCheckpoint(n, 300)); // exact whatever the frames

        auto writer = H5mdWriter::openForResume(path);
        writer->writeFrame(smoothSnapshot(n, 400, 4));
        writer->writeCheckpoint(sampleCheckpoint(n, 400));
        writer->close();
        EXPECT_TRUE(readLastFrame(path).position == expected_frame(4).position);
        File f = openRaw(path);
        EXPECT_EQ(typeOf(f.get(), "/particles/all/position/value"), std::make_pair(H5T_FLOAT, bytes));
        EXPECT_EQ(readRows(f.get(), "/particles/all/velocity/value", 5).size(), 5 * 2 * n);
    }
}

// --- reading a file while another process writes it ----------------------------------------------

// Issue 14, item 10: `render --from live.h5` during `run` failed with "unable to lock file, errno =
// 11" (HDF5 locks a file it writes exclusively). A child writes frames and checkpoints as a run
// does; meanwhile the library's reader and a plain HDF5 open (what h5py does) read it: every read
// of the library gets a whole frame, the frames grow, and no open fails on the lock. A second
// writer is still refused, and leaves the file as it was.
TEST_F(H5mdTest, ReadersFollowAFileThatAnotherProcessWrites) {
    const std::size_t n = 2000;
    const std::string path = file("live.h5");
    int created[2], stop[2];
    ASSERT_EQ(::pipe(created), 0);
    ASSERT_EQ(::pipe(stop), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::close(stop[1]);
        ::fcntl(stop[0], F_SETFL, O_NONBLOCK);
        try {
            auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(n));
            for (int k = 0; k < 20000; ++k) {
                writer->writeFrame(sampleSnapshot(n, 100 * k, k));
                writer->writeCheckpoint(sampleCheckpoint(n, 100 * k));
                if (k == 0 && ::write(created[1], "c", 1) != 1) std::_Exit(3);
                char byte = 0;
                if (::read(stop[0], &byte, 1) == 1) break;
                ::usleep(2000);
            }
            writer->close();
        } catch (...) {
            std::_Exit(2);
        }
        std::_Exit(0);
    }
    ::close(created[1]);
    ::close(stop[0]);
    char byte = 0;
    const bool ready = ::read(created[0], &byte, 1) == 1;
    ::close(created[0]);

    int reads = 0, raw_opens = 0;
    std::int64_t first = -1, last = -1;
    std::vector<std::string> failures;
    if (ready) {
        const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
        while (std::chrono::steady_clock::now() < end && failures.size() < 5) {
            try {
                const LoadedFrame frame = readLastFrame(path);
                if (frame.position.size() != 2 * n) {
                    failures.push_back("a frame of " + std::to_string(frame.position.size() / 2) + " disks");
                    continue;
                }
                const auto k = static_cast<std::int64_t>(std::llround((frame.position[0] - 1.0) / 1000.0));
                const Snapshot expected = sampleSnapshot(n, 100 * k, static_cast<int>(k));
                EXPECT_TRUE(frame.position == expected.position) << "a torn frame " << k;
                EXPECT_TRUE(frame.velocity == expected.velocity) << "a torn frame " << k;
                EXPECT_GE(k, last) << "went back";
                if (first < 0) first = k;
                last = k;
                ++reads;
            } catch (const IoError& error) {
                failures.push_back(error.what());
            }
            // What h5py and h5dump do: a plain open with HDF5's default (locking) properties.
            // Between two of the writer's flushes it may fail otherwise, but never on the lock.
            const detail::Hdf5Context context(path);
            try {
                detail::ErrorPrintingOff quiet;
                const File f = detail::openFile(context, H5F_ACC_RDONLY);
                ++raw_opens;
            } catch (const IoError& error) {
                if (std::string_view(error.what()).find("unable to lock") != std::string_view::npos)
                    failures.push_back(error.what());
            }
        }
        // Another writer (a second `run -o live.h5`, h5py in mode "a") is refused.
        EXPECT_THROW(H5mdWriter::create(path, sampleParameters(), sampleConstants(n)), IoError);
        EXPECT_THROW(H5mdWriter::openForResume(path), IoError);
    }
    if (::write(stop[1], "s", 1) != 1) ADD_FAILURE() << "cannot stop the writer";
    ::close(stop[1]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(ready) << "the writer did not start";
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the writer failed: status " << status;
    for (const auto& failure : failures) ADD_FAILURE() << failure;
    EXPECT_GT(reads, 20);
    EXPECT_GT(raw_opens, 0);
    EXPECT_GT(last, first) << "the frames did not grow while read";
    // The refused writers left the file whole: every frame the writer wrote is there.
    const std::int64_t frames = readResumeData(path).checkpoint.step / 100 + 1;
    EXPECT_GT(frames, last);
    EXPECT_EQ(readLastFrame(path).position, sampleSnapshot(n, 100 * (frames - 1), static_cast<int>(frames - 1)).position);
}

// --- readLastFrame -----------------------------------------------------------------------------

TEST_F(H5mdTest, ReadLastFrameOfOurFile) {
    const std::size_t n = 5;
    const std::string path = file("ours.h5");
    writeStandardFile(path, n);
    const LoadedFrame frame = readLastFrame(path);
    const Snapshot last = sampleSnapshot(n, 200, 2);
    EXPECT_EQ(frame.position, last.position);
    EXPECT_EQ(frame.velocity, last.velocity);
    EXPECT_EQ(frame.radius, sampleConstants(n).radius);
    EXPECT_EQ(frame.mass, sampleConstants(n).mass);
}

/// Another writer's file: /particles/<group>/position/value float32 [frames, N, dim], a
/// time-dependent float32 mass, no velocity and no radius.
void writeForeignFile(const std::string& path, const char* group, std::size_t n, std::size_t dim,
                      bool with_mass) {
    File f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(f.valid());
    const std::string base = std::string("/particles/") + group;
    Group(H5Gcreate2(f.get(), "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    {
        // A dataset that sorts before the group must not be taken for the particle group.
        const hsize_t one = 1;
        Dataspace s(H5Screate_simple(1, &one, nullptr));
        Dataset(H5Dcreate2(f.get(), "/particles/aaa", H5T_IEEE_F32LE, s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    }
    Group(H5Gcreate2(f.get(), base.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    Group(H5Gcreate2(f.get(), (base + "/position").c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    std::vector<float> values;
    for (int frame = 0; frame < 2; ++frame)
        for (std::size_t i = 0; i < n * dim; ++i) values.push_back(0.5f * static_cast<float>(i) + 100.0f * frame);
    const hsize_t dims[3] = {2, n, dim};
    Dataspace space(H5Screate_simple(3, dims, nullptr));
    Dataset value(H5Dcreate2(f.get(), (base + "/position/value").c_str(), H5T_IEEE_F32LE, space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(value.valid());
    ASSERT_GE(H5Dwrite(value.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    const std::int32_t steps[2] = {0, 10};
    const hsize_t two = 2;
    Dataspace step_space(H5Screate_simple(1, &two, nullptr));
    Dataset step(H5Dcreate2(f.get(), (base + "/position/step").c_str(), H5T_STD_I32LE, step_space.get(),
                            H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_GE(H5Dwrite(step.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps), 0);
    if (with_mass) {
        Group(H5Gcreate2(f.get(), (base + "/mass").c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        std::vector<float> masses;
        for (int frame = 0; frame < 2; ++frame)
            for (std::size_t i = 0; i < n; ++i) masses.push_back(1.0f + static_cast<float>(i) + 10.0f * frame);
        const hsize_t mass_dims[2] = {2, n};
        Dataspace mass_space(H5Screate_simple(2, mass_dims, nullptr));
        Dataset mass(H5Dcreate2(f.get(), (base + "/mass/value").c_str(), H5T_IEEE_F32LE, mass_space.get(),
                                H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
        ASSERT_GE(H5Dwrite(mass.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, masses.data()), 0);
    }
}

TEST_F(H5mdTest, ReadLastFrameOfAnotherWritersFile) {
    const std::size_t n = 4;
    const std::string path = file("foreign.h5");
    writeForeignFile(path, "atoms", n, 2, true);
    const LoadedFrame frame = readLastFrame(path);
    std::vector<double> expected;
    for (std::size_t i = 0; i < 2 * n; ++i) expected.push_back(0.5 * static_cast<double>(i) + 100.0);
    EXPECT_EQ(frame.position, expected);
    EXPECT_TRUE(frame.velocity.empty());
    EXPECT_TRUE(frame.radius.empty());
    EXPECT_EQ(frame.mass, (std::vector<double>{11.0, 12.0, 13.0, 14.0}));
    EXPECT_THROW(readResumeData(path), IoError);
}

// 3D vectors read as 2D only when every z is 0 (the 3d layout, tests/interop: Interop.layout-3d).
TEST_F(H5mdTest, ReadLastFrameRejectsThreeDimensionsWithNonZeroZ) {
    const std::string path = file("three_d.h5");
    writeForeignFile(path, "atoms", 3, 3, false); // last frame, row 0: (100, 100.5, 101)
    try {
        readLastFrame(path);
        FAIL() << "expected IoError";
    } catch (const IoError& error) {
        EXPECT_NE(std::string(error.what()).find("is 3D: row 0 has z = 101"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    }
}

TEST_F(H5mdTest, ReadLastFrameRejectsFourDimensions) {
    const std::string path = file("four_d.h5");
    writeForeignFile(path, "atoms", 3, 4, false);
    try {
        readLastFrame(path);
        FAIL() << "expected IoError";
    } catch (const IoError& error) {
        EXPECT_NE(std::string(error.what()).find("dimension 4 not supported"), std::string::npos) << error.what();
        EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
    }
}

// --- errors ------------------------------------------------------------------------------------

void expectIoError(const std::function<void()>& call, const std::string& path, const std::string& text) {
    try {
        call();
        ADD_FAILURE() << "expected IoError mentioning '" << text << "'";
    } catch (const IoError& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find(path), std::string::npos) << message;
        EXPECT_NE(message.find(text), std::string::npos) << message;
    }
}

TEST_F(H5mdTest, MissingFileIsAnIoError) {
    const std::string path = file("does_not_exist.h5");
    expectIoError([&] { readLastFrame(path); }, path, "no such file");
    expectIoError([&] { readResumeData(path); }, path, "no such file");
    expectIoError([&] { H5mdWriter::openForResume(path); }, path, "no such file");
}

TEST_F(H5mdTest, NonHdf5FileIsAnIoError) {
    const std::string path = file("garbage.h5");
    std::ofstream(path) << "this is not an HDF5 file\n";
    expectIoError([&] { readLastFrame(path); }, path, "not an HDF5 file");
    expectIoError([&] { readResumeData(path); }, path, "not an HDF5 file");
    expectIoError([&] { H5mdWriter::openForResume(path); }, path, "not an HDF5 file");
}

TEST_F(H5mdTest, FileWithoutCheckpointIsAnIoError) {
    const std::string path = file("no_checkpoint.h5");
    {
        auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(2));
        writer->writeFrame(sampleSnapshot(2, 0, 0));
        writer->close();
    }
    expectIoError([&] { readResumeData(path); }, path, "has no checkpoint");
    expectIoError([&] { H5mdWriter::openForResume(path); }, path, "has no checkpoint");
    const std::string foreign = file("foreign.h5");
    writeForeignFile(foreign, "atoms", 2, 2, false);
    expectIoError([&] { readResumeData(foreign); }, foreign, "has no checkpoint");
}

TEST_F(H5mdTest, CreateInAMissingFolderIsAnIoError) {
    const std::string path = file("no/such/folder/out.h5");
    expectIoError([&] { H5mdWriter::create(path, sampleParameters(), sampleConstants(2)); }, path, "cannot create");
}

TEST_F(H5mdTest, MisuseIsAnIoError) {
    const std::string path = file("misuse.h5");
    auto writer = H5mdWriter::create(path, sampleParameters(), sampleConstants(3));
    expectIoError([&] { writer->writeFrame(sampleSnapshot(2, 0, 0)); }, path, "position and velocity");
    expectIoError([&] { writer->writeCheckpoint(sampleCheckpoint(4, 0)); }, path, "checkpoint");
    Checkpoint ragged = sampleCheckpoint(3, 0);
    ragged.ay.pop_back();
    expectIoError([&] { writer->writeCheckpoint(ragged); }, path, "'ay'");
    EXPECT_EQ(writer->frameCount(), 0);
    writer->close();
    writer->close(); // closing twice is harmless
    expectIoError([&] { writer->writeFrame(sampleSnapshot(3, 0, 0)); }, path, "closed");
    ParticleConstants mismatched = sampleConstants(3);
    mismatched.mass.pop_back();
    expectIoError([&] { H5mdWriter::create(file("m.h5"), sampleParameters(), mismatched); }, file("m.h5"), "masses");
}

TEST_F(H5mdTest, ErrorsDoNotPrintHdf5Stacks) {
    // The library silences HDF5's printing itself, and restores the caller's setting.
    H5E_auto2_t function = nullptr;
    void* data = nullptr;
    H5Eset_auto2(H5E_DEFAULT, reinterpret_cast<H5E_auto2_t>(H5Eprint2), stderr);
    ::testing::internal::CaptureStderr();
    const std::string path = file("no/such/folder/out.h5");
    EXPECT_THROW(H5mdWriter::create(path, sampleParameters(), sampleConstants(2)), IoError);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    H5Eget_auto2(H5E_DEFAULT, &function, &data);
    EXPECT_EQ(function, reinterpret_cast<H5E_auto2_t>(H5Eprint2));
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// --- external tools ----------------------------------------------------------------------------

TEST_F(H5mdTest, H5dumpReadsTheFile) {
    if (!fs::exists("/usr/bin/h5dump")) GTEST_SKIP() << "h5dump not installed";
    const std::string path = file("dump.h5");
    writeStandardFile(path);
    const std::string command = "/usr/bin/h5dump -H '" + path + "' > /dev/null 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0);
}

TEST_F(H5mdTest, H5pyCheckAcceptsTheLayout) {
    // Lexically (tests/data need not exist): <root>/tests/data -> <root>/scripts/check_h5md.py.
    const fs::path script = fs::path(PARTICLES_TEST_DATA_DIR).parent_path().parent_path() / "scripts" / "check_h5md.py";
    if (!fs::exists("/usr/bin/python3") || !fs::exists(script)) GTEST_SKIP() << "no python3 or script";
    if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no h5py";
    const std::string path = file("h5py.h5");
    writeStandardFile(path);
    const std::string command = "/usr/bin/python3 '" + script.string() + "' '" + path + "'";
    EXPECT_EQ(std::system(command.c_str()), 0);
}

} // namespace
} // namespace particles
