#pragma once
// The reliability tests' fixture: a fresh folder per test, and the small scene they run.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace particles::test {

/// A fresh temporary folder for each test, removed after it.
class ReliabilityDir : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = std::filesystem::temp_directory_path() /
                ("particles_reliability_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                 "_" + std::to_string(::getpid()));
        std::filesystem::remove_all(m_dir);
        std::filesystem::create_directories(m_dir);
    }
    void TearDown() override {
        std::error_code ignored;
        std::filesystem::remove_all(m_dir, ignored);
    }
    std::string path(const std::string& name) const { return (m_dir / name).string(); }
    std::string writeScene(const std::string& name, const std::string& toml) const {
        std::ofstream(m_dir / name) << toml;
        return path(name);
    }

    std::filesystem::path m_dir;
};

/// Two blocks of `count_each` disks thrown at each other under gravity, between walls.
inline std::string smallBlocksScene(int count_each) {
    const std::string count = std::to_string(count_each);
    return "[world]\nsize = [60.0, 40.0]\n\n[time]\ndt = \"auto\"\nsteps = 1000\n\n"
           "[[particles]]\ncount = " + count + "\nradius = [0.5, 0.7]\nspawn = \"hex\"\nregion = [0.0, 0.0, 29.5, 40.0]\n"
           "velocity = [15.0, 0.0]\nseed = 2\n\n"
           "[[particles]]\ncount = " + count + "\nradius = [0.5, 0.7]\nspawn = \"hex\"\nregion = [30.5, 0.0, 60.0, 40.0]\n"
           "velocity = [-15.0, 0.0]\nseed = 3\n\n"
           "[gravity]\nacceleration = [0.0, -9.81]\n\n[contacts]\nstiffness = 1e4\ndamping = 2.0\n\n"
           "[walls]\nstiffness = 1e4\ndamping = 2.0\n";
}

} // namespace particles::test
