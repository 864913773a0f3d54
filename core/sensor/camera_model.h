#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "core/tensor/image.h"

namespace sp::core {

// The simulated camera of the virtual lab: a 12-bit machine-vision sensor behind a coaxial
// projector, and the exposure bracket and merge settings of its HDR capture. Radiance is in
// units of T (what T p returns); a white diffuse plane under the full projector has radiance
// 1/pi, and at the default exposure it fills about half of the sensor's range.
//
//   CameraModelOptions o;            // the defaults of a real rig
//   o.bayer = true;                  // colour sensor with an RGGB mosaic
//   o.Check();                       // throws std::invalid_argument with a sentence
//
// Simulated time of one HDR image (see HdrSeconds):
//   overhead_per_hdr_s + sum over the exposures taken of (exposure_us * 1e-6 +
//   overhead_per_exposure_s).
// At the defaults the full bracket of 9 exposures (640 ms down to 40 us) costs
// 0.7 + 9 * 0.18 + 0.8533 = 3.17 s; exposure planning takes only what a pattern needs, and an
// acquisition's images average about the paper's "an HDR image every 2 seconds".
struct CameraModelOptions {
  // --- Sensor ---
  int bits = 12;               // ADC resolution, bits (DN range 0 .. 2^bits - 1)
  double full_well_e = 10500;  // full-well capacity, electrons
  double gain_e_per_dn = 2.5;  // conversion gain, electrons per DN (ADC clips before full well)
  double read_noise_e = 6;     // read noise standard deviation, electrons
  double dark_level_dn = 64;   // sensor offset (dark level) added to every pixel, DN
  // Electrons per microsecond of exposure per unit of scene radiance (units of T). 1.6 makes a
  // white diffuse plane (radiance 1/pi) reach 5093 e = 2101 DN, 51% of full scale, at 10 ms.
  double sensitivity_e_per_unit_us = 1.6;
  // false: the top of the range is a value, not a clip. A screen grab reads what the display
  // shows, and the display shows nothing beyond its range: a value of max_dn is exact, and is
  // never flagged saturated (saturation_dn is then max_dn + 1).
  bool clips = true;

  // --- Exposure bracket ---
  double base_exposure_us = 10000;  // reference exposure at which white reaches ~50%, microseconds
  double bracket_stops = 2;         // stops between neighbouring exposures (2: a factor of 4)
  int max_exposures = 9;            // exposures in the full bracket
  // How many bracket exposures are longer than the base one. Three (up to 640 ms) reach the
  // dim images of single lit pixels at the finest levels, whose indirect light one long
  // exposure less leaves under the read noise (64x64 groove: relit error 1.8% with 1 above
  // the base, 0.5% with 3). With 9 exposures the shortest stays at 40 us.
  int exposures_above_base = 3;
  // Simulated time: see the formula above.
  double overhead_per_exposure_s =
      0.18;                         // exposure change, a discarded frame, readout, transfer, s
  double overhead_per_hdr_s = 0.7;  // pattern upload, projector settling, merge and storage, s

  // --- Projector ---
  double projector_black_level = 0.003;  // light the projector emits for black, fraction of white
  int black_frame_captures = 8;          // HDR captures averaged into the black-level frame

  // --- Colour ---
  // RGGB mosaic then bilinear demosaic, for 3-channel scenes (a 1-channel scene is a monochrome
  // sensor and ignores this).
  bool bayer = false;

  // --- Exposure planning and merge ---
  // The longest exposure kept for the brightest predicted pixel holds it below this fraction
  // of the usable range; the plan adds one shorter exposure that serves as the merge's pilot.
  double plan_headroom = 0.5;
  // The plan reaches an exposure long enough for the dimmest pixel of interest to collect this
  // fraction of the usable range (there shot noise dominates read noise), or the longest.
  double plan_dim_fraction = 0.05;
  // Predicted radiance below this fraction of the brightest predicted pixel is not "of interest"
  // (empty regions, an estimate's noise) and does not lengthen the plan. Two decades below the
  // 10^6 : 1 a stiff scene spans within one pattern, so that its dim part is exposed for.
  double plan_ignore_below = 1e-8;
  // A pixel of the shortest exposure taken above this fraction of the usable range means the
  // prediction was too low: one more, shorter, exposure is taken (if the bracket has one).
  double extend_above_fraction = 0.2;
  // Standard deviations of margin with which a pilot certifies that an exposure is unsaturated.
  double certify_sigmas = 4;
  // Do not trust a prediction far below what a lit pixel sees: with a black level the lab knows
  // T 1 (the black frame over b), which bounds a coarse prediction that spreads a lit block's
  // direct light too thin.
  bool plan_flood_bound = false;

  // Throws std::invalid_argument with a sentence naming the bad field and its value.
  void Check() const;

  // Largest DN the ADC can output: 2^bits - 1.
  int max_dn() const { return (1 << bits) - 1; }
  // DN at and above which a pixel counts as saturated: the ADC clip, or (if the full well is
  // reached first) the full-well level less five read-noise deviations; max_dn + 1 when the
  // sensor does not clip.
  int saturation_dn() const;
  // Electrons above the dark level that a pixel can hold unsaturated: (saturation_dn - dark) *
  // gain.
  double usable_e() const;
  // Exposure of bracket index k (0 = longest), microseconds:
  //   base_exposure_us * 2^(bracket_stops * (exposures_above_base - k)).
  double exposure_us(int k) const;
  // The full bracket, longest first, microseconds.
  std::vector<double> Bracket() const;
  // Simulated time of one HDR image made of the given exposures, seconds (formula above).
  double HdrSeconds(const std::vector<double>& exposures_us) const;
  // Simulated time of an HDR image taken with the full bracket, seconds.
  double FullBracketSeconds() const { return HdrSeconds(Bracket()); }
};

// The functions below are pure and may be called from any thread (a NoiseStream is not shared).

// Raw sensor values of one exposure: rows = pixels, cols = channels (or 1 for a mosaic).
using DnImage = Eigen::Array<uint16_t, Eigen::Dynamic, Eigen::Dynamic>;

// One raw frame and the exposure it was taken with.
struct Frame {
  double exposure_us = 0;
  DnImage dn;
};

// A reproducible stream of random numbers for one exposure: a 64-bit Mersenne twister seeded by
// a hash of (seed, stream, capture, exposure), with its own normal and uniform variates so the
// sequence is the same with every standard library. Not thread-safe; use one per exposure.
class NoiseStream {
 public:
  // Stream keys: `stream` separates kinds of captures (pattern, black frame), `capture` counts
  // them, `exposure` is the bracket index.
  NoiseStream(uint64_t seed, uint64_t stream, uint64_t capture, uint64_t exposure);
  // Uniform on (0, 1), never 0 or 1.
  double Uniform();
  // Standard normal (Marsaglia's polar method).
  double Normal();
  // Poisson variate of mean `mean` (exact; intended for means below ~30).
  double Poisson(double mean);

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// Mean photo-electrons of a pixel of radiance `radiance` (units of T) in an exposure of
// `exposure_us`. Negative radiance (round-off of a scene) counts as 0: light is never negative.
double MeanElectrons(double radiance, double exposure_us, const CameraModelOptions& o);

// Noise variance of an unsaturated pixel's signal above the dark level, electrons^2:
// shot noise (= mean) + read noise^2 + quantisation (gain^2 / 12).
double ElectronVariance(double mean_e, const CameraModelOptions& o);

// Expected DN and DN variance of an unsaturated pixel with `mean_e` electrons.
double ExpectedDn(double mean_e, const CameraModelOptions& o);
double DnVariance(double mean_e, const CameraModelOptions& o);

// Radiance estimate from one DN: (dn - dark) * gain / (sensitivity * exposure), units of T.
double DnToRadiance(double dn, double exposure_us, const CameraModelOptions& o);

// Noise variance of DnToRadiance for a pixel of true radiance `radiance` (clamped at 0),
// units of T squared.
double RadianceVariance(double radiance, double exposure_us, const CameraModelOptions& o);

// Simulates one exposure of the sensor: electrons = Poisson(mean) (exact below a mean of 30
// electrons, else a Gaussian of variance = mean, unbiased either way), clipped at the full well,
// plus Gaussian read noise; DN = round(electrons / gain + dark level), clipped to [0, max_dn].
// `radiance`: rows = pixels, cols = channels, finite (throws std::invalid_argument otherwise).
Frame SimulateExposure(const Image& radiance, double exposure_us, const CameraModelOptions& o,
                       NoiseStream& noise);

// True where a DN counts as saturated (>= saturation_dn()).
inline bool IsSaturated(uint16_t dn, const CameraModelOptions& o) {
  return int(dn) >= o.saturation_dn();
}

// The colour (0 = R, 1 = G, 2 = B) an RGGB mosaic samples at pixel (x, y): R at even row and
// even column, B at odd row and odd column, G elsewhere.
inline int BayerChannel(int x, int y) { return (y & 1) + (x & 1); }

// The mosaic a colour sensor records: rows = pixels (width * height, row-major), 1 column,
// each pixel keeping the channel BayerChannel() names. `rgb` has 3 columns.
Image BayerMosaic(const Image& rgb, int width, int height);

// Bilinear demosaic of a mosaic (width * height x 1) to 3 channels: each channel at each pixel
// is the kernel-weighted mean of the samples of that channel in its 3x3 neighbourhood (kernel
// 1-2-1 for R and B, the 4-neighbour cross for G, renormalised at the image border). Also
// propagates the per-sample noise variance: var = sum(w_q^2 var_q) / (sum w_q)^2 (samples
// independent; the correlation demosaicing introduces between neighbours is not represented).
// Needs width, height >= 2. Either output pointer may be null.
void BayerDemosaic(const Image& mosaic, const Image& mosaic_variance, int width, int height,
                   Image* rgb, Image* rgb_variance);

}  // namespace sp::core
