#include "hw/camera/frame.h"

#include <cmath>

namespace sp::hw {

int Frame::raw(int x, int y, int c) const {
  return int(std::lround(double(at(x, y, c)) * full_scale()));
}

}  // namespace sp::hw
