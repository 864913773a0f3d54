#pragma once

#include <QString>
#include <memory>
#include <string>

#include "core/tensor/hierarchical_tensor.h"
#include "ui/session/acquisition_source.h"

namespace sp::ui {

// The tensor the views are showing, and where it came from.
struct TensorSession {
  std::shared_ptr<const core::HierarchicalTensor> tensor;
  SourceSpec spec;  // the scene it was measured from (as far as known)
  bool spec_known = false;
  std::string method;  // "symmetric", "dual", or empty
  std::string file;    // the tensor file it was read from or saved to, or empty
  // Why it is doubted (the engine's guard, the validation's noise check, or the file's note);
  // empty when it is not. Saved with it.
  std::string suspect;
};

// The session sidecar beside a tensor file: its scene and method, as JSON.
QString SidecarPath(const QString& tensor_path);

// Reads the tensor file at `path` (HDF5) and, when there is one, its sidecar. Throws
// std::runtime_error naming the file and the fault: a damaged tensor, or a sidecar that is there
// but cannot be read (then the tensor is not opened with a source it may not have).
//
//   const TensorSession s = ReadTensorSession("groove.h5");   // on a worker thread
TensorSession ReadTensorSession(const QString& path);

// Writes the tensor (with its suspect note) to `path` and, when its scene is known, the sidecar,
// each atomically. Throws std::runtime_error naming the file and the error.
void WriteTensorSession(const QString& path, const TensorSession& session);

}  // namespace sp::ui
