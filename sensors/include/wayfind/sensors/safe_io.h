// Files written so that a crash, a full disk or a hostile folder never costs what was there:
// the one atomic writer and the one path-containment check the whole program uses.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>

namespace wayfind::sensors {

/// A file written under a fresh temporary name beside `path` ("<path>.tmp.XXXXXX", created
/// with O_CREAT | O_EXCL | O_NOFOLLOW, so a file or symlink planted there is never opened),
/// and given its name by Commit(): flushed, fsync'd, renamed over `path`, and the folder
/// fsync'd. Destroyed without Commit (an error, an exception), the temporary is removed.
/// Throws std::runtime_error naming `path`.
/// When a committed file's data reaches the disk: now (fsync, then the rename and an fsync of
/// the folder), or later, when the caller calls SyncFileSystem before relying on it.
enum class Sync { kNow, kLater };

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// The open file (for libpng and fwrite). Not with stream() on one object.
  FILE* file() { return file_; }
  /// A stream over the file. Not with file() on one object.
  std::ostream& stream();
  void Write(const void* data, size_t size);
  void Commit(Sync sync = Sync::kNow);
  const std::string& path() const { return path_; }

 private:
  struct Stream;
  std::string path_, tmp_;
  FILE* file_ = nullptr;
  std::unique_ptr<Stream> stream_;
  bool committed_ = false;
};

/// Makes all that was written to the file system holding `path` durable (syncfs): one call
/// for many files committed with Sync::kLater.
void SyncFileSystem(const std::string& path);

/// Removes what AtomicFile left behind in `dir` and its sub-folders when a process was killed
/// mid-write ("*.tmp.XXXXXX"; symlinks by that name are removed, never followed). Returns how
/// many.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

/// `relative` resolved under `base`, refused (std::runtime_error naming `what`) when it is
/// absolute, empty, or lands outside `base` once `..` and the symlinks of what exists are
/// resolved. `base` itself need not exist yet.
std::filesystem::path ContainedPath(const std::filesystem::path& base,
                                    const std::filesystem::path& relative, const std::string& what);

/// Throws std::runtime_error naming `path` unless it is a regular file (a FIFO or a device
/// would block a reader or never end) of at most `max_bytes`; returns its size.
uintmax_t RequireRegularFile(const std::string& path, uintmax_t max_bytes = uintmax_t{1} << 30);

/// A copy of `text` fit for a message: control bytes (terminal escapes among them) shown as
/// \xNN, and at most `max` bytes.
std::string Printable(const std::string& text, size_t max = 200);

}  // namespace wayfind::sensors
