#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/image.h"

namespace sp::core {

// Gray-code structured light for projector-to-camera correspondence, with inverse patterns and
// the per-bit decision of Moreno and Taubin (3DIMPVT 2012), which weighs each bit against the
// pixel's direct and global light so that inter-reflection and subsurface glow do not flip bits.
//
//   GrayCode code(pw, ph, /*stripe_px=*/2);
//   for (int k = 0; k < code.patterns(); ++k) images.push_back(Capture(code.Pattern(k)));
//   GrayDecode d = code.Decode(images, options);   // d.projector_x[pixel], d.valid[pixel]
//
// Pattern 2b shows bit b (x bits first, most significant first, then y bits), pattern 2b + 1
// its inverse. Stripes are `stripe_px` projector pixels wide, so a code names a stripe_px x
// stripe_px cell; the decoded position is its centre. Immutable; pure functions.
class GrayCode {
 public:
  // Throws std::invalid_argument for a size below 1 or a stripe width below 1.
  GrayCode(int projector_width, int projector_height, int stripe_px);
  int bits_x() const { return bits_x_; }
  int bits_y() const { return bits_y_; }
  int stripe_px() const { return stripe_; }
  // Number of patterns: 2 (pattern and inverse) per bit.
  int patterns() const { return 2 * (bits_x_ + bits_y_); }
  // Projector image of pattern k (projector pixels x 1, values 0 or 1).
  Image Pattern(int k) const;

  // How bits are decided.
  struct DecodeOptions {
    double black_level = 0.003;  // projector black level b (fraction of white) for the separation
    // Smallest direct light a pixel needs to be decoded, radiance units; pixels darker than this
    // in direct light are left undecoded.
    double min_direct = 0;
    // Bits used for the direct/global separation (per axis): separation_bits of them, after
    // leaving out the separation_skip finest (which the optics may blur below full contrast).
    int separation_bits = 2;
    int separation_skip = 0;
  };
  // Decodes camera images (one per pattern, in order; camera pixels x channels, radiance; the
  // channels are averaged). Throws std::invalid_argument for a wrong count or mismatched sizes.
  struct Decoded;
  Decoded Decode(const std::vector<Image>& images, const DecodeOptions& options) const;

 private:
  int width_, height_, stripe_, bits_x_, bits_y_;
};

// The decoded correspondence, per camera pixel.
struct GrayCode::Decoded {
  std::vector<uint8_t> valid;      // 1 where every bit was decided and the code is in the frame
  std::vector<float> projector_x;  // projector position (centre of the code's cell); -1 if invalid
  std::vector<float> projector_y;
  Image direct;                // per camera pixel: direct light L_d (channel mean)
  Image global;                // per camera pixel: global light L_g
  int64_t decoded = 0;         // valid pixels
  int64_t undecided_bits = 0;  // bits left undecided over all pixels with enough direct light
  int64_t dark = 0;            // pixels with too little direct light (left undecoded)
};

// Gray code of n and its inverse.
inline uint32_t ToGray(uint32_t n) { return n ^ (n >> 1); }
uint32_t FromGray(uint32_t g);

}  // namespace sp::core
