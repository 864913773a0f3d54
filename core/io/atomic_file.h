#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace sp::core {

// Atomic replacement of a file: the content goes to a temporary file beside `path` (same
// directory, so the rename cannot cross file systems), named "<path>.tmp-<pid>-<n>", which is
// flushed to disk (fsync) and then renamed over `path`. Readers see either the old file or the
// complete new one, never a partial file. On any failure the temporary file is removed and
// std::runtime_error is thrown with a message "<path>: <what went wrong>".
//
//   WriteFileAtomically("out.png", bytes.data(), bytes.size());
//   WriteFileAtomically("out.h5", [&](const std::string& tmp) { WriteHdf5To(tmp); });
//
// Safe to call from any thread; concurrent writes to one path leave one of the contents.

// Writes `size` bytes from `data`.
void WriteFileAtomically(const std::string& path, const void* data, size_t size);

// Lets `write` create and fill the file at the temporary path it is given (and close it), then
// syncs and renames it. An exception thrown by `write` aborts the replacement; its what() becomes
// the reason in the message, so it should not repeat the path.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write);

}  // namespace sp::core
