#pragma once

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

namespace sp::core {

// A file could not be written. what() is "<path>: <what went wrong>"; error() is the errno of
// the system call that failed (ENOSPC, EACCES, ...), or 0 when the failure was not one (an
// encoder's exception, say), so a caller can tell a full or read-only disk from other faults.
class FileWriteError : public std::runtime_error {
 public:
  FileWriteError(std::string path, int error, const std::string& what)
      : std::runtime_error(what), path_(std::move(path)), error_(error) {}
  const std::string& path() const { return path_; }
  int error() const { return error_; }

 private:
  std::string path_;
  int error_;
};

// True for the errno values that mean the storage refuses writes for now but may take them
// again once someone acts: ENOSPC and EDQUOT (disk or quota full), EACCES and EPERM
// (permissions), EROFS (read-only file system), EIO (a device error). Not for others (EBADF,
// EINVAL, ENAMETOOLONG: a program's fault, which waiting does not fix).
bool IsStorageError(int error);

// Test hook for write failures that cannot be made for real (a full disk without a small file
// system to fill, an unwritable directory when running as root): when the environment variable
// SP_TEST_WRITE_FAULT names a file and that file exists, writes fail as if the system refused
// them, until the file is removed. The file holds an errno's name (ENOSPC, EDQUOT, EACCES,
// EPERM, EROFS, EIO; empty or another word: ENOSPC), optionally followed by a text: then only
// writes of paths containing it fail ("/frames/", "journal.jsonl", ".h5"). Returns the errno a
// write of `path` is to fail with now, 0 when none (no variable, no file, another path).
// WriteFileAtomically applies it (after writing half the content to the temporary file, as a
// disk that fills up does); other writers call it themselves (the capture journal's appends).
int InjectedWriteFault(const std::string& path);

// Atomic replacement of a file: the content goes to a temporary file beside `path` (same
// directory, so the rename cannot cross file systems), named "<path>.tmp-<pid>-<n>", which is
// flushed to disk (fsync) and then renamed over `path`. Readers see either the old file or the
// complete new one, never a partial file. On any failure the temporary file is removed and
// FileWriteError (a std::runtime_error) is thrown with a message "<path>: <what went wrong>"
// and the errno of the failed call.
//
//   WriteFileAtomically("out.png", bytes.data(), bytes.size());
//   WriteFileAtomically("out.h5", [&](const std::string& tmp) { WriteHdf5To(tmp); });
//
// Safe to call from any thread; concurrent writes to one path leave one of the contents.

// Writes `size` bytes from `data`.
void WriteFileAtomically(const std::string& path, const void* data, size_t size);

// Lets `write` create and fill the file at the temporary path it is given (and close it), then
// syncs and renames it. An exception thrown by `write` aborts the replacement; its what() becomes
// the reason in the message, so it should not repeat the path. A FileWriteError from `write`
// keeps its error(); for any other exception, error() is the errno that a failed write of the
// temporary file left (a library that does not report it, as HDF5 on a full disk), else 0.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write);

}  // namespace sp::core
