#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace sp::core {

namespace {

std::string ErrnoText(int err) { return std::strerror(err); }

// A failure of a system call on the temporary file: the reason (without the path) and errno.
struct OsFailure : std::runtime_error {
  OsFailure(const std::string& what, int err) : std::runtime_error(what + ": " + ErrnoText(err)), error(err) {}
  // `reason` already says the error, or there is none (err 0).
  struct Said {};
  OsFailure(const std::string& reason, int err, Said) : std::runtime_error(reason), error(err) {}
  int error;
};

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
  if (fd < 0) throw OsFailure("cannot reopen the temporary file", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw OsFailure("cannot flush the file to disk", err);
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
  if (fd < 0) throw OsFailure("cannot create the file", errno);
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw OsFailure("cannot write the file", err);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw OsFailure("cannot write the file", errno);
}

}  // namespace

int InjectedWriteFault(const std::string& path) {
  const char* control = std::getenv("SP_TEST_WRITE_FAULT");
  if (!control || !*control) return 0;
  std::ifstream in(control);
  if (!in) return 0;
  std::string name, part;
  in >> name >> part;
  if (!part.empty() && path.find(part) == std::string::npos) return 0;
  static const std::pair<const char*, int> kNames[] = {{"ENOSPC", ENOSPC}, {"EDQUOT", EDQUOT}, {"EACCES", EACCES},
                                                       {"EPERM", EPERM},   {"EROFS", EROFS},   {"EIO", EIO}};
  for (const auto& [n, e] : kNames)
    if (name == n) return e;
  return ENOSPC;
}

bool IsStorageError(int error) {
  switch (error) {
    case ENOSPC:
#ifdef EDQUOT
    case EDQUOT:
#endif
    case EACCES:
    case EPERM:
    case EROFS:
    case EIO:
      return true;
    default:
      return false;
  }
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write) {
  if (path.empty()) throw std::runtime_error("cannot write a file with an empty name");
  const std::string temp = TempPath(path);
  try {
    errno = 0;
    try {
      write(temp);
    } catch (const OsFailure&) {
      throw;
    } catch (const FileWriteError& e) {
      throw OsFailure(e.what(), e.error(), OsFailure::Said{});
    } catch (const std::exception& e) {
      // A library that reports no errno (HDF5): what its failed write left, when that names
      // a storage fault, so that a full disk is said and recognised as one.
      const int err = errno;
      if (!IsStorageError(err)) throw;
      const std::string reason = ErrnoText(err);
      const std::string what = e.what();
      if (what.find(reason) != std::string::npos) throw OsFailure(what, err, OsFailure::Said{});
      throw OsFailure(what + " (" + reason + ")", err, OsFailure::Said{});
    }
    if (const int err = InjectedWriteFault(path)) {
      // Half of what was written stays in the temporary file, as when a disk fills up.
      std::error_code ec;
      std::filesystem::resize_file(temp, std::filesystem::file_size(temp, ec) / 2, ec);
      throw OsFailure("cannot write the file", err);
    }
    SyncFile(temp);
    if (std::rename(temp.c_str(), path.c_str()) != 0)
      throw OsFailure("cannot rename the temporary file into place", errno);
  } catch (const OsFailure& e) {
    std::remove(temp.c_str());
    throw FileWriteError(path, e.error, path + ": " + e.what());
  } catch (const std::exception& e) {
    std::remove(temp.c_str());
    throw FileWriteError(path, 0, path + ": " + e.what());
  } catch (...) {
    std::remove(temp.c_str());
    throw FileWriteError(path, 0, path + ": writing failed");
  }
  SyncDirectory(DirectoryOf(path));
}

void WriteFileAtomically(const std::string& path, const void* data, size_t size) {
  WriteFileAtomically(path, [&](const std::string& temp) { WriteBytes(temp, data, size); });
}

}  // namespace sp::core
