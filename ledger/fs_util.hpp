#pragma once
/// \file fs_util.hpp
/// Internal: the POSIX pieces of the commit protocol (fsync of files and
/// folders, whole-file reads) and small helpers (step file names, UTC time,
/// host name). All failures throw ledger::Error(Io) naming the path.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace jamlab::ledger::fs {

/// fsync a file by path (opened read-only: fsync needs no write access on Linux).
void fsync_file(const std::filesystem::path& p);
/// fsync a folder, making the renames and creations inside it durable.
void fsync_dir(const std::filesystem::path& p);
/// rename(2) from -> to, throwing on failure.
void rename(const std::filesystem::path& from, const std::filesystem::path& to);
/// Read a whole file.
std::vector<std::uint8_t> read_all(const std::filesystem::path& p);
/// Read up to n bytes from the start of a file.
std::vector<std::uint8_t> read_prefix(const std::filesystem::path& p, std::size_t n);
/// Write bytes at an offset of an existing file, then fsync it.
void pwrite_and_sync(const std::filesystem::path& p, std::uint64_t offset, const std::vector<std::uint8_t>& bytes);
/// Size of a file in bytes, or nullopt when it does not exist or is not a regular file.
std::optional<std::uint64_t> file_size(const std::filesystem::path& p);

/// "000042.h5": the file name of step k (six digits, more when k >= 10^6).
std::string step_file_name(std::int64_t k);
/// The step index of a name "NNNNNN.h5" (digits only), or nullopt.
std::optional<std::int64_t> parse_step_file_name(const std::string& name);

/// Current UTC time as ISO 8601 with seconds, "2026-12-14T19:20:25Z".
std::string utc_now();
/// This machine's host name.
std::string host_name();
/// The login name of the user, or "unknown".
std::string user_name();
/// True when a process with this pid exists on this machine.
bool process_alive(long pid);

}  // namespace jamlab::ledger::fs
