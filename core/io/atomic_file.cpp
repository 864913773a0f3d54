#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace sp::core {

namespace {

std::string ErrnoText(int err) { return std::strerror(err); }

// A temporary name unique within the process (the counter) and across processes (the pid).
std::string TempPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(static_cast<long>(::getpid())) + "-" +
         std::to_string(counter.fetch_add(1));
}

std::string DirectoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Flushes the file at `temp` to disk. Throws std::runtime_error (without the path) on failure.
void SyncFile(const std::string& temp) {
  const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot reopen the temporary file: " + ErrnoText(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("cannot flush the file to disk: " + ErrnoText(err));
}

// Makes the rename itself durable. Best effort: the new file is already in place, so a file
// system that cannot sync directories is not a reason to report the write as failed.
void SyncDirectory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// Writes all of `data` to the new file `temp`. Throws (without the path) on failure.
void WriteBytes(const std::string& temp, const void* data, size_t size) {
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot create the file: " + ErrnoText(errno));
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw std::runtime_error("cannot write the file: " + ErrnoText(err));
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw std::runtime_error("cannot write the file: " + ErrnoText(errno));
}

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write) {
  if (path.empty()) throw std::runtime_error("cannot write a file with an empty name");
  const std::string temp = TempPath(path);
  try {
    write(temp);
    SyncFile(temp);
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
      throw std::runtime_error("cannot rename the temporary file into place: " + ErrnoText(errno));
    }
  } catch (const std::exception& e) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": " + e.what());
  } catch (...) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": writing failed");
  }
  SyncDirectory(DirectoryOf(path));
}

void WriteFileAtomically(const std::string& path, const void* data, size_t size) {
  WriteFileAtomically(path, [&](const std::string& temp) { WriteBytes(temp, data, size); });
}

}  // namespace sp::core
