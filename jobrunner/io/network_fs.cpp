#include "io/network_fs.hpp"

#include <sys/vfs.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace rodflow::jobrunner {

namespace {

// f_type of statfs(2). Kernel file systems as in <linux/magic.h>; Lustre,
// GPFS, BeeGFS and PanFS from their clients' sources (their own modules,
// not in the kernel header).
constexpr std::array<std::pair<std::uint64_t, const char*>, 14> kNetworkFs = {{
    {0x6969, "NFS"},
    {0x517B, "SMB"},
    {0xFF534D42, "CIFS"},
    {0xFE534D42, "SMB2"},
    {0x0BD00BD0, "Lustre"},
    {0x47504653, "GPFS (IBM Spectrum Scale)"},
    {0x00C36400, "Ceph"},
    {0x19830326, "BeeGFS"},
    {0xAAD7AAEA, "PanFS"},
    {0x5346414F, "AFS"},
    {0x73757245, "Coda"},
    {0x564C, "NCP"},
    {0x7461636F, "OCFS2"},
    {0x01161970, "GFS2"},
}};

}  // namespace

std::optional<std::string> network_fs_name(std::uint64_t magic) noexcept {
  for (const auto& [m, name] : kNetworkFs)
    if (m == magic) return std::string(name);
  return std::nullopt;
}

std::uint64_t fs_magic(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p = fs::absolute(path.empty() ? fs::path(".") : fs::path(path));
  std::error_code ec;
  while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  struct statfs st {};
  if (::statfs(p.c_str(), &st) != 0) {
    throw std::runtime_error("cannot examine the file system of " + p.string() + ": " +
                             std::strerror(errno));
  }
  // f_type is a signed word: CIFS's 0xFF534D42 reads negative on 32 bits.
  return static_cast<std::uint64_t>(static_cast<std::uint32_t>(st.f_type));
}

void check_local_database(const std::string& path, bool allow) {
  const std::uint64_t magic = fs_magic(path);
  const auto name = network_fs_name(magic);
  if (!name || allow) return;
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%llx", static_cast<unsigned long long>(magic));
  throw NetworkFsError(
      "the database " + path + " is on a network file system (" + *name + ", statfs magic " + hex +
      "): SQLite's locks are not reliable there and concurrent writers can corrupt it. Keep the "
      "database on a local disk (e.g. the login node's /tmp or your workstation) and run the "
      "tasks on the cluster with `rodflow slurm submit --db DB --dir CAMPAIGN_DIR` (compute "
      "nodes write per-task files; `rodflow ingest` loads them), or pass --allow-network-fs if "
      "only one process at a time will ever open it");
}

}  // namespace rodflow::jobrunner
