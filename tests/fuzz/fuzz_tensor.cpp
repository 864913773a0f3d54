// Fuzzes ReadTensorFileImage (core/io/tensor_file.h), which parses an HDF5 tensor file held in
// memory with the same code as ReadTensorFile. The documented refusal is std::runtime_error;
// anything else is a finding. A tensor that is returned must pass its own Validate().

#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "core/io/tensor_file.h"

// HDF5's free lists keep what they free without a limit, so that the large structures of each
// file open (the metadata cache) are reused across inputs instead of being mapped and zeroed
// afresh (under ASan's allocator that was most of the time per input).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const sp::core::HierarchicalTensor t = sp::core::ReadTensorFileImage(data, size, "input");
    t.Validate();  // throws std::runtime_error (a finding: the reader let it through)
  } catch (const std::runtime_error& e) {
    if (std::string_view(e.what()).rfind("input: ", 0) != 0) __builtin_trap();  // not ours
  }
  return 0;
}
