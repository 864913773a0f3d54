#pragma once

#include <string>

#include "core/engine/dense_measurement.h"

namespace sp::core {

// Reads a dense transport from a NumPy .npy file: float32 or float64 (little-endian), C order,
// shape (n, n) for one channel or (n, n, 3) for RGB, with n = width * height and ray index
// y * width + x. Refuses (std::runtime_error naming the file and the fault) a missing or
// unreadable file, a wrong magic or header, another dtype, Fortran order, a shape that does not
// match width * height, a truncated payload, and any NaN or Inf entry (giving its position).
// float64 values are rounded to float32 (one beyond float32's range is refused). The payload is
// streamed, so memory holds only the result. Symmetry is not checked here (see
// DenseTransport::MeasureAsymmetry).
DenseTransport ReadNpyTransport(const std::string& path, int width, int height);

// Writes a dense transport as float32 .npy ((n, n) or (n, n, 3)), atomically: to a temporary
// file beside `path`, flushed and renamed, so a failure never leaves a partial file.
void WriteNpyTransport(const std::string& path, const DenseTransport& transport);

}  // namespace sp::core
