// Fuzzes ReadTensorFileImage (core/io/tensor_file.h), which parses an HDF5 tensor file held in
// memory with the same code as ReadTensorFile. The documented refusal is std::runtime_error;
// anything else is a finding. A tensor that is returned must pass its own Validate().

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "core/io/tensor_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const sp::core::HierarchicalTensor t = sp::core::ReadTensorFileImage(data, size, "input");
    t.Validate();  // throws std::runtime_error (a finding: the reader let it through)
  } catch (const std::runtime_error& e) {
    if (std::string_view(e.what()).rfind("input: ", 0) != 0) __builtin_trap();  // not ours
  }
  return 0;
}
