#pragma once
// The mount of a fault test (a small tmpfs that fills, a loop-mounted ext4 that turns read-only),
// unmounted whatever the test's outcome: a failed ASSERT returns early, and a test killed
// (ctest's timeout, Ctrl-C) runs no destructor at all, so the mount is also made in a mount
// namespace of the test process's own, which ends with the process and its children.

#include <sched.h>
#include <sys/mount.h>
#include <unistd.h>

#include <string>
#include <utility>

namespace particles::test {

/// Moves this process into a mount namespace of its own, whose mounts no other process sees and
/// which the kernel takes down with the last process in it; its children (the binary, h5py,
/// `mount -o loop`) share it. False where it is not permitted: mounts then stay shared, and only
/// the destructor of ScopedMount removes them.
inline bool ownMountNamespace() {
    static const bool done = ::unshare(CLONE_NEWNS) == 0 &&
                             ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
    return done;
}

/// Owns a mount point: unmounts it (lazily, MNT_DETACH, as a file may still be open) when it
/// goes out of scope or at unmount().
class ScopedMount {
public:
    /// Takes a mount made by other means (a shell's `mount -o loop`).
    explicit ScopedMount(std::string mount_point) : m_mount_point(std::move(mount_point)) {}
    ScopedMount(const ScopedMount&) = delete;
    ScopedMount& operator=(const ScopedMount&) = delete;
    ~ScopedMount() { unmount(); }

    /// Mounts a tmpfs with `options` ("size=2m") at `mount_point` (an existing folder), as root;
    /// mounted() says whether it was.
    static ScopedMount tmpfs(std::string mount_point, const std::string& options) {
        ScopedMount mount(std::move(mount_point));
        ownMountNamespace();
        mount.m_mounted = ::geteuid() == 0 &&
                          ::mount("tmpfs", mount.m_mount_point.c_str(), "tmpfs", 0, options.c_str()) == 0;
        return mount;
    }
    bool mounted() const noexcept { return m_mounted; }

    void unmount() noexcept {
        if (m_mounted) ::umount2(m_mount_point.c_str(), MNT_DETACH);
        m_mounted = false;
    }

private:
    ScopedMount(ScopedMount&& other) noexcept
        : m_mount_point(std::move(other.m_mount_point)), m_mounted(std::exchange(other.m_mounted, false)) {}

    std::string m_mount_point;
    bool m_mounted = true;
};

} // namespace particles::test
