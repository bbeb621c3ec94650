#include "wayfind/sensors/safe_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <random>
#include <stdexcept>
#include <system_error>

namespace wayfind::sensors {
namespace fs = std::filesystem;

namespace {
[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(Printable(path) + ": " + what);
}
std::string Errno() { return std::strerror(errno); }
}  // namespace

struct AtomicFile::Stream {
  explicit Stream(FILE* f) : buf(f, std::ios::out), os(&buf) {}
  __gnu_cxx::stdio_filebuf<char> buf;
  std::ostream os;
};

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  static thread_local std::mt19937_64 names(std::random_device{}());
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  for (int attempt = 0; attempt < 100 && !file_; ++attempt) {
    std::string suffix(6, 'a');
    for (char& c : suffix) c = kChars[names() % (sizeof kChars - 1)];
    tmp_ = path_ + ".tmp." + suffix;
    const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
      if (errno == EEXIST) continue;
      Fail(path_, "cannot open for writing: " + Errno());
    }
    file_ = ::fdopen(fd, "wb");
    if (!file_) {
      ::close(fd);
      ::unlink(tmp_.c_str());
      Fail(path_, "cannot open for writing: " + Errno());
    }
  }
  if (!file_) Fail(path_, "cannot find a free temporary name");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  stream_.reset();
  if (file_) std::fclose(file_);
  ::unlink(tmp_.c_str());
}

std::ostream& AtomicFile::stream() {
  if (!stream_) stream_ = std::make_unique<Stream>(file_);
  return stream_->os;
}

void AtomicFile::Write(const void* data, size_t size) {
  if (size && std::fwrite(data, 1, size, file_) != size) Fail(path_, "write failed: " + Errno());
}

void AtomicFile::Commit(Sync sync) {
  if (stream_) {
    stream_->os.flush();
    if (!stream_->os) Fail(path_, "write failed");
  }
  if (std::fflush(file_) != 0) Fail(path_, "write failed: " + Errno());
  if (sync == Sync::kNow && ::fsync(::fileno(file_)) != 0) Fail(path_, "fsync failed: " + Errno());
  stream_.reset();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) Fail(path_, "close failed: " + Errno());
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) Fail(path_, "rename failed: " + Errno());
  committed_ = true;
  if (sync == Sync::kLater) return;
  // The rename is durable once the folder is.
  const fs::path dir = fs::path(path_).parent_path();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void SyncFileSystem(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) Fail(path, "cannot open to sync: " + Errno());
  const int rc = ::syncfs(fd);
  const std::string err = Errno();
  ::close(fd);
  if (rc != 0) Fail(path, "syncfs failed: " + err);
}

int RemoveStaleTemporaries(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto at = name.rfind(".tmp.");
    if (at == std::string::npos || name.size() - at != 11) continue;
    if (it->is_symlink(ec) || it->is_regular_file(ec)) {
      if (fs::remove(it->path(), ec)) ++n;
    }
  }
  return n;
}

fs::path ContainedPath(const fs::path& base, const fs::path& relative, const std::string& what) {
  if (relative.empty()) throw std::runtime_error(what + ": empty path");
  if (relative.is_absolute()) {
    throw std::runtime_error(what + ": '" + Printable(relative.string()) +
                             "' is absolute; give a path inside " + Printable(base.string()));
  }
  std::error_code ec;
  // weakly_canonical resolves the symlinks of the part that exists and the dots of the rest.
  const fs::path b = fs::weakly_canonical(fs::absolute(base, ec), ec);
  if (ec) throw std::runtime_error(what + ": " + Printable(base.string()) + ": " + ec.message());
  const fs::path p = fs::weakly_canonical(b / relative, ec);
  if (ec) {
    throw std::runtime_error(what + ": " + Printable(relative.string()) + ": " + ec.message());
  }
  auto bi = b.begin(), pi = p.begin();
  for (; bi != b.end() && !bi->empty(); ++bi, ++pi) {
    if (pi == p.end() || *bi != *pi) {
      throw std::runtime_error(what + ": '" + Printable(relative.string()) + "' leads outside " +
                               Printable(base.string()));
    }
  }
  return p;
}

uintmax_t RequireRegularFile(const std::string& path, uintmax_t max_bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) Fail(path, "cannot open: no such file");
  if (!fs::is_regular_file(st)) Fail(path, "not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) Fail(path, "cannot open: " + ec.message());
  if (size > max_bytes) {
    Fail(path, "larger than " + std::to_string(max_bytes >> 20) + " MB");
  }
  return size;
}

std::string Printable(const std::string& text, size_t max) {
  std::string out;
  for (size_t i = 0; i < text.size() && out.size() < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (out.size() >= max && text.size() > max) out += "...";
  return out;
}

}  // namespace wayfind::sensors
