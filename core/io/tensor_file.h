#pragma once

#include <cstddef>
#include <string>

#include "core/tensor/hierarchical_tensor.h"

namespace sp::core {

// Writes a hierarchical tensor to an HDF5 file (layout in docs/TENSOR_FORMAT.md), atomically:
// encoded in memory, written to a temporary file beside `path`, then renamed
// (WriteFileAtomically). Datasets are chunked with Fletcher32 checksums, so corruption is
// detected on reading. Throws FileWriteError (a std::runtime_error) on failure.
void WriteTensorFile(const std::string& path, const HierarchicalTensor& tensor);
// The same, with `suspect` as the file's note of doubt instead of tensor.suspect() (a
// validation that found the tensor suspect after the acquisition; empty: not suspect).
void WriteTensorFile(const std::string& path, const HierarchicalTensor& tensor,
                     const std::string& suspect);

// Reads a tensor written by WriteTensorFile. A missing, truncated, corrupted or foreign file,
// or one whose structure fails HierarchicalTensor::Validate(), throws std::runtime_error with a
// message naming the file and the fault; nothing partial is ever returned.
HierarchicalTensor ReadTensorFile(const std::string& path);

// The same from a whole file's bytes held in memory (`size` bytes at `data`, copied, not kept);
// `name` stands for the file in messages. Refuses exactly what ReadTensorFile refuses.
HierarchicalTensor ReadTensorFileImage(const void* data, size_t size, const std::string& name);

}  // namespace sp::core
