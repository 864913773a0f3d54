#include "core/engine/method.h"

#include <stdexcept>

namespace sp::core {

const char* MethodName(Method m) {
  switch (m) {
    case Method::kBrute: return "brute";
    case Method::kDual: return "dual";
    case Method::kSymmetric: return "symmetric";
    case Method::kLanczos: return "lanczos";
  }
  return "?";
}

Method ParseMethod(const std::string& name) {
  for (Method m : {Method::kBrute, Method::kDual, Method::kSymmetric, Method::kLanczos})
    if (name == MethodName(m)) return m;
  throw std::invalid_argument("unknown method '" + name + "' (brute, dual, symmetric or lanczos)");
}

}  // namespace sp::core
