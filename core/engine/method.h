#pragma once

#include <string>

namespace sp::core {

// The acquisition methods, all measured through the Measurement interface. The engine
// (Acquire) runs the two hierarchical ones; the baselines (core/baselines) the other two, and
// RunMethod and RunController any of them.
enum class Method {
  kBrute,      // one pattern per projector ray
  // Dual photography as framed in the paper's section 6.1: hierarchy and scheduling, empty
  // culling only, no rank-1 test; a node whose children all fall below the noise floor keeps its
  // coarse estimate.
  kDual,
  kSymmetric,  // symmetric photography (the paper): rank-1 and empty leaves
  kLanczos,    // Krylov baseline with optical products
};

const char* MethodName(Method m);
// Parses "brute", "dual", "symmetric" or "lanczos"; throws std::invalid_argument otherwise.
Method ParseMethod(const std::string& name);
// True for the methods the hierarchical engine runs (symmetric and dual).
inline bool Hierarchical(Method m) { return m == Method::kSymmetric || m == Method::kDual; }

}  // namespace sp::core
