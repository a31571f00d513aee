// Issue 18: every frame chunk and checkpoint array carries a Fletcher32 checksum. A damaged chunk
// is refused with an IoError naming the file, the dataset and the frame; a damaged committed
// checkpoint slot makes readResumeData() (and openForResume()) take the other slot, and say so;
// a file without checksums (as written before) reads as before.

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "particles/errors.hpp"
#include "particles/h5md.hpp"
#include "reliability/chunk_damage.hpp"

namespace particles::test {
namespace {

namespace fs = std::filesystem;
constexpr std::size_t kDisks = 40;

class Checksum : public ::testing::Test {
protected:
    void SetUp() override {
        m_path = (fs::temp_directory_path() / ("particles_checksum_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".h5"))
                     .string();
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    void TearDown() override { fs::remove(m_path); }

    /// Frames at steps 0, 10, 20 with a checkpoint after each: slot0 holds step 20, slot1 step 10.
    void writeTrajectory(bool deflate = false) const {
        RunParameters parameters;
        parameters.scene_toml = "[world]\nsize = [10.0, 10.0]\n";
        parameters.backend = "serial";
        parameters.dt = 1e-3;
        parameters.box = {10.0, 10.0};
        parameters.storage.deflate = deflate;
        ParticleConstants constants;
        constants.radius.assign(kDisks, 0.1);
        constants.mass.assign(kDisks, 1.0);
        auto writer = H5mdWriter::create(m_path, parameters, constants);
        for (std::int64_t step = 0; step <= 20; step += 10) {
            Snapshot snapshot;
            snapshot.step = step;
            snapshot.time = 1e-3 * static_cast<double>(step);
            for (std::size_t i = 0; i < 2 * kDisks; ++i) {
                snapshot.position.push_back(static_cast<double>(step) + 0.01 * static_cast<double>(i));
                snapshot.velocity.push_back(-static_cast<double>(i));
            }
            writer->writeFrame(snapshot);
            Checkpoint checkpoint;
            checkpoint.step = step;
            checkpoint.time = snapshot.time;
            checkpoint.dt = 1e-3;
            checkpoint.precision_bits = 64;
            for (std::size_t i = 0; i < kDisks; ++i) {
                checkpoint.id.push_back(static_cast<std::int64_t>(i));
                for (auto* v : {&checkpoint.x, &checkpoint.y, &checkpoint.dx, &checkpoint.dy, &checkpoint.ax,
                                &checkpoint.ay, &checkpoint.radius, &checkpoint.inv_mass})
                    v->push_back(static_cast<double>(step + 1) * static_cast<double>(i + 1));
            }
            writer->writeCheckpoint(checkpoint);
        }
        writer->close();
    }

    std::string m_path;
};

/// The message of the IoError that `read` throws ("" when it throws none).
template <class Read>
std::string ioErrorOf(Read&& read) {
    try {
        read();
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

TEST_F(Checksum, DamagedLastFrameIsRefusedNamingFileDatasetAndFrame) {
    for (const bool deflate : {false, true}) {
        SCOPED_TRACE(deflate ? "deflated" : "plain");
        writeTrajectory(deflate);
        ASSERT_NO_THROW(readLastFrame(m_path));
        damageChunk(m_path, "/particles/all/position/value", {2, 0, 0});
        const std::string message = ioErrorOf([&] { readLastFrame(m_path); });
        EXPECT_NE(message.find(m_path), std::string::npos) << message;
        EXPECT_NE(message.find("/particles/all/position/value frame 2"), std::string::npos) << message;
        EXPECT_NE(message.find("Fletcher32 checksum"), std::string::npos) << message;
    }
}

TEST_F(Checksum, DamagedEarlierFrameLeavesTheLastOneReadable) {
    writeTrajectory();
    const LoadedFrame before = readLastFrame(m_path);
    damageChunk(m_path, "/particles/all/velocity/value", {0, 0, 0});
    const LoadedFrame after = readLastFrame(m_path);
    EXPECT_EQ(after.position, before.position);
    EXPECT_EQ(after.velocity, before.velocity);
}

TEST_F(Checksum, DamagedCommittedSlotFallsBackToTheOtherAndSaysSo) {
    writeTrajectory();
    const ResumeData intact = readResumeData(m_path);
    ASSERT_EQ(intact.checkpoint.step, 20);
    EXPECT_TRUE(intact.warnings.empty());
    damageChunk(m_path, "/checkpoint/slot0/x", {0});
    const ResumeData resumed = readResumeData(m_path);
    EXPECT_EQ(resumed.checkpoint.step, 10);
    EXPECT_EQ(resumed.checkpoint.x.at(3), 11.0 * 4.0);
    ASSERT_EQ(resumed.warnings.size(), 1u);
    EXPECT_NE(resumed.warnings[0].find("/checkpoint/slot0/x fails its Fletcher32 checksum"), std::string::npos)
        << resumed.warnings[0];
    EXPECT_NE(resumed.warnings[0].find("other checkpoint slot, step 10"), std::string::npos) << resumed.warnings[0];
    // The writer resumes from the same slot: the frame after step 10 is dropped.
    auto writer = H5mdWriter::openForResume(m_path);
    EXPECT_EQ(writer->frameCount(), 2);
    writer->close();
}

TEST_F(Checksum, BothSlotsDamagedIsRefused) {
    writeTrajectory();
    damageChunk(m_path, "/checkpoint/slot0/dy", {0});
    damageChunk(m_path, "/checkpoint/slot1/inv_mass", {0});
    const std::string message = ioErrorOf([&] { readResumeData(m_path); });
    EXPECT_NE(message.find("slot0/dy fails"), std::string::npos) << message;
    EXPECT_NE(message.find("the other checkpoint slot too"), std::string::npos) << message;
    EXPECT_THROW(H5mdWriter::openForResume(m_path), IoError);
}

TEST_F(Checksum, FileWithoutChecksumsReadsAsBefore) {
    // h5repack -f NONE removes every filter: the file as an earlier version wrote it.
    writeTrajectory();
    const std::string plain = m_path + ".plain.h5";
    const std::string command = "h5repack -f NONE " + m_path + " " + plain;
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const LoadedFrame a = readLastFrame(m_path), b = readLastFrame(plain);
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(readResumeData(plain).checkpoint.x, readResumeData(m_path).checkpoint.x);
    // Damage there passes unseen, as before: the point of the checksums.
    damageChunk(plain, "/particles/all/position/value", {2, 0, 0});
    EXPECT_NO_THROW(readLastFrame(plain));
    fs::remove(plain);
}

} // namespace
} // namespace particles::test
