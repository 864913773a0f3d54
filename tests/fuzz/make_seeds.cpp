// Writes the valid seed inputs of the fuzz targets (and a few damaged ones derived from them)
// with the project's own writers, into DIR/NAME/ for each target:
//
//   fuzz_make_seeds tests/fuzz/corpus
//
// Each input is laid out as its target reads it (see the comment at the top of fuzz_NAME.cpp).

#include <ImfRgbaFile.h>
#include <png.h>

#include <QSettings>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "core/calib/calibration_file.h"
#include "core/engine/acquisition.h"
#include "core/io/capture_journal.h"
#include "core/io/image_file.h"
#include "core/io/npy.h"
#include "core/io/tensor_file.h"
#include "tests/fuzz/fuzz_util.h"
#include "tests/fuzz/journal_session.h"
#include "ui/session/run_record.h"
#include "ui/session/session_settings.h"

namespace fs = std::filesystem;
using namespace sp;

namespace {

fs::path g_out;   // the corpus root
fs::path g_temp;  // scratch files

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(g_out / target);
  sp::fuzz::WriteBytes((g_out / target / name).string(), bytes);
  std::cout << target << "/" << name << ": " << bytes.size() << " bytes\n";
}

std::string Join(std::initializer_list<std::string> parts) {
  std::string s;
  bool first = true;
  for (const std::string& p : parts) {
    if (!first) s += sp::fuzz::kPartSeparator;
    s += p;
    first = false;
  }
  return s;
}

core::DenseTransport RandomTransport(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  core::DenseTransport t;
  t.width = w;
  t.height = h;
  const int n = w * h;
  for (int k = 0; k < channels; ++k) {
    Eigen::MatrixXf m(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) m(i, j) = m(j, i) = u(rng) * (i == j ? 4.0f : 1.0f);
    t.channel.push_back(m);
  }
  return t;
}

// --- npy: selector byte (width 1 + b % 4, height 1 + (b / 4) % 4), then the file ---

char SizeByte(int w, int h) { return char((w - 1) + 4 * (h - 1)); }

void NpySeeds() {
  const fs::path p = g_temp / "t.npy";
  struct Case {
    int w, h, c;
  };
  for (const Case& k : {Case{1, 1, 1}, Case{2, 1, 1}, Case{2, 2, 3}, Case{3, 2, 1}}) {
    core::WriteNpyTransport(p.string(), RandomTransport(k.w, k.h, k.c, unsigned(k.w * 10 + k.h)));
    const std::string file = Bytes(p);
    const std::string name =
        std::to_string(k.w) + "x" + std::to_string(k.h) + (k.c == 3 ? "-rgb" : "-grey");
    Seed("npy", "seed-" + name + ".npy", SizeByte(k.w, k.h) + file);
    if (k.w == 2 && k.h == 1) {
      Seed("npy", "damaged-truncated-payload.npy",
           SizeByte(2, 1) + file.substr(0, file.size() - 5));
      std::string nan = file;
      const float q = std::nanf("");
      std::memcpy(&nan[nan.size() - 4], &q, 4);
      Seed("npy", "damaged-nan.npy", SizeByte(2, 1) + nan);
      std::string fortran = file;
      fortran.replace(fortran.find("False"), 5, "True ");
      Seed("npy", "damaged-fortran-order.npy", SizeByte(2, 1) + fortran);
    }
  }
  // float64, format 2.0 (uint32 header length), as NumPy writes them.
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }";
  dict.append((12 + dict.size() + 1 + 63) / 64 * 64 - 12 - dict.size() - 1, ' ');
  dict += '\n';
  std::string file = std::string("\x93NUMPY\x02\x00", 8);
  for (int k = 0; k < 4; ++k) file += char((dict.size() >> (8 * k)) & 0xff);
  file += dict;
  for (double v : {1.0, 0.5, 0.5, 2.0}) file.append(reinterpret_cast<const char*>(&v), 8);
  Seed("npy", "seed-2x1-f8-v2.npy", SizeByte(2, 1) + file);
}

// --- tensor: the HDF5 file ---

void TensorSeeds() {
  const fs::path p = g_temp / "t.h5";
  struct Case {
    int w, h, c;
  };
  for (const Case& k : {Case{4, 4, 1}, Case{2, 2, 3}, Case{4, 2, 1}}) {
    core::DenseMeasurement m(RandomTransport(k.w, k.h, k.c, 3), core::DenseMeasurementOptions{});
    const core::AcquisitionResult r = core::Acquire(m, core::AcquisitionOptions{});
    core::WriteTensorFile(p.string(), *r.tensor);
    const std::string file = Bytes(p);
    const std::string name = std::to_string(k.w) + "x" + std::to_string(k.h) + "-" +
                             std::to_string(k.c) + "ch-" +
                             std::to_string(r.tensor->nodes().size()) + "nodes";
    Seed("tensor", "seed-" + name + ".h5", file);
    if (k.w == 4 && k.h == 4) {
      Seed("tensor", "damaged-truncated.h5", file.substr(0, file.size() / 2));
      std::string flipped = file;
      flipped[flipped.size() - 100] = char(flipped[flipped.size() - 100] ^ 0x40);
      Seed("tensor", "damaged-flipped-byte.h5", flipped);
    }
  }
}

// --- image: selector byte (even PNG, odd EXR), then the file ---

std::string PngOf(int w, int h, png_uint_32 format, const void* pixels,
                  const png_color* colormap = nullptr, int entries = 0) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(w);
  png.height = png_uint_32(h);
  png.format = format;
  png.colormap_entries = png_uint_32(entries);
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, pixels, 0, colormap))
    throw std::runtime_error(png.message);
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&png, &bytes[0], &size, 0, pixels, 0, colormap))
    throw std::runtime_error(png.message);
  png_image_free(&png);
  bytes.resize(size);
  return bytes;
}

void ImageSeeds() {
  core::ImageFile grey{3, 2, core::Image(6, 1)};
  grey.pixels << 0, 0.2, 0.4, 0.6, 0.8, 1.0;
  core::ImageFile rgb{2, 2, core::Image(4, 3)};
  rgb.pixels << 0, 0.5, 1, 1, 0, 0.5, 0.25, 0.75, 0.125, 1, 1, 1;
  const fs::path png = g_temp / "i.png", exr = g_temp / "i.exr";
  core::WritePng(png.string(), grey);
  Seed("image", "seed-grey8-3x2.png", std::string(1, '\0') + Bytes(png));
  core::WritePng(png.string(), rgb);
  const std::string rgb_png = Bytes(png);
  Seed("image", "seed-rgb8-2x2.png", std::string(1, '\0') + rgb_png);
  Seed("image", "damaged-truncated.png",
       std::string(1, '\0') + rgb_png.substr(0, rgb_png.size() - 20));
  const uint16_t rgba16[16] = {0, 1000, 65535, 65535, 300,   0,     0,     65535,
                               5, 6,    7,     65535, 65535, 65535, 65535, 32768};
  Seed("image", "seed-rgba16-2x2.png",
       std::string(1, '\0') + PngOf(2, 2, PNG_FORMAT_RGBA | PNG_FORMAT_FLAG_LINEAR, rgba16));
  const uint8_t index[4] = {0, 1, 2, 1};
  const png_color palette[3] = {{0, 0, 0}, {255, 128, 0}, {10, 20, 30}};
  Seed("image", "seed-palette-2x2.png",
       std::string(1, '\0') + PngOf(2, 2, PNG_FORMAT_RGB_COLORMAP, index, palette, 3));
  core::WriteExr(exr.string(), grey);
  Seed("image", "seed-y32-3x2.exr", std::string(1, '\1') + Bytes(exr));
  core::WriteExr(exr.string(), rgb);
  const std::string rgb_exr = Bytes(exr);
  Seed("image", "seed-rgb32-2x2.exr", std::string(1, '\1') + rgb_exr);
  Seed("image", "damaged-truncated.exr",
       std::string(1, '\1') + rgb_exr.substr(0, rgb_exr.size() - 9));
  {
    Imf::Rgba px[6];
    for (int i = 0; i < 6; ++i)
      px[i] = Imf::Rgba(half(i * 0.1f), half(0.5f), half(1.0f), half(1.0f));
    Imf::RgbaOutputFile out(exr.c_str(), 3, 2, Imf::WRITE_RGBA);
    out.setFrameBuffer(px, 1, 3);
    out.writePixels(2);
  }
  Seed("image", "seed-rgba16-half-3x2.exr", std::string(1, '\1') + Bytes(exr));
}

// --- calibration: JSON, projector map, camera map ---

core::Homography Affine(double sx, double sy, double tx, double ty) {
  core::Homography h;
  h.m << sx, 0, tx, 0, sy, ty, 0, 0, 1;
  return h;
}

core::Calibration HandCalibration(bool two_views) {
  core::Calibration c;
  c.created_utc = "2026-12-17T00:00:00Z";
  c.rig = {"virtual camera", "virtual projector", 16, 16, 1, 16, 16};
  c.ray_width = two_views ? 6 : 4;
  c.ray_height = two_views ? 3 : 4;
  c.exposure_us = 10000;
  c.dark_level_dn = 1.5;
  c.black_level = 0.01;
  c.response.gamma = 2.2;
  c.response.drive = {0, 0.5, 1};
  c.response.response = {0, 0.22, 1};
  c.response.fit_rms = 0.002;
  auto view = [](core::Block tile, double tx) {
    core::ViewCalibration v;
    v.tile = tile;
    v.projector = Affine(2, 2, tx, 1);
    v.camera = Affine(1.5, 1.5, tx + 0.5, 2);
    for (int i = 0; i < 4; ++i) {
      const double x = (i == 1 || i == 2) ? tile.w : 0, y = i >= 2 ? tile.h : 0;
      v.camera_quad[size_t(i)] = v.camera.Apply(Eigen::Vector2d(x, y));
    }
    v.fit_rms_px = 0.01;
    return v;
  };
  if (two_views) {
    c.views = {view(core::Block{0, 0, 3, 3}, 0), view(core::Block{3, 0, 3, 3}, 8)};
  } else {
    c.views = {view(core::Block{0, 0, 4, 4}, 2)};
  }
  c.alignment_px = 0.1;
  c.asymmetry = 0.02;
  c.mapping_error_px = -1;
  return c;
}

void CalibrationSeeds() {
  for (const bool two : {false, true}) {
    const fs::path json = g_temp / "calib.json";
    core::WriteCalibration(json.string(), HandCalibration(two));
    const std::string j = Bytes(json), proj = Bytes(g_temp / "calib.projector.exr"),
                      cam = Bytes(g_temp / "calib.camera.exr");
    const std::string name = two ? "two-views-6x3" : "one-view-4x4";
    Seed("calibration", "seed-" + name, Join({j, proj, cam}));
    if (!two) {
      Seed("calibration", "damaged-no-maps", j);
      Seed("calibration", "damaged-maps-swapped", Join({j, cam, proj}));
      std::string stale = j;
      stale.replace(stale.find("\"version\": 1"), 12, "\"version\": 0");
      Seed("calibration", "damaged-stale-version", Join({stale, proj, cam}));
    }
  }
}

// --- journal: session.json, journal.jsonl, frames 0 and 1 (value, variance) ---

std::string SessionInput(const fs::path& dir) {
  std::string s;
  for (size_t k = 0; k < std::size(sp::fuzz::kJournalFiles); ++k) {
    if (k > 0) s += sp::fuzz::kPartSeparator;
    const fs::path f = dir / sp::fuzz::kJournalFiles[k];
    if (fs::exists(f)) s += Bytes(f);
  }
  return s;
}

// A device whose brightest values saturated: each capture's largest value is flagged.
class FlagsBrightest : public core::ForwardingMeasurement {
 public:
  using ForwardingMeasurement::ForwardingMeasurement;
  core::Capture Acquire(const core::Pattern& p) override {
    core::Capture c = inner().Acquire(p);
    Eigen::Index r = 0, col = 0;
    c.value.maxCoeff(&r, &col);
    c.saturated.setZero(c.value.rows(), c.value.cols());
    c.saturated(r, col) = 1;
    return c;
  }
};

void JournalSeeds() {
  {
    // Frames with saturation flags (the journal lines carry their indices).
    const fs::path dir = g_temp / "session-saturated";
    fs::remove_all(dir);
    {
      core::DenseMeasurement inner(sp::fuzz::JournalTransport(), sp::fuzz::JournalNoise());
      FlagsBrightest flagging(inner);
      core::JournaledMeasurement j(flagging, dir.string(), sp::fuzz::JournalIdentityOfFuzz());
      for (int k = 0; k < sp::fuzz::kJournalCaptures; ++k) j.Acquire(sp::fuzz::JournalPattern(k));
    }
    Seed("journal", "seed-saturated", SessionInput(dir));
  }
  for (int captures : {0, 1, 3}) {
    const fs::path dir = g_temp / ("session" + std::to_string(captures));
    fs::remove_all(dir);
    {
      core::DenseMeasurement inner(sp::fuzz::JournalTransport(), sp::fuzz::JournalNoise());
      core::JournaledMeasurement j(inner, dir.string(), sp::fuzz::JournalIdentityOfFuzz());
      for (int k = 0; k < captures; ++k) j.Acquire(sp::fuzz::JournalPattern(k));
    }
    const std::string input = SessionInput(dir);
    Seed("journal", "seed-" + std::to_string(captures) + "-captures", input);
    if (captures == 3) {
      // The journal's last line cut short, and frame 1 cut short.
      std::vector<std::string_view> parts =
          sp::fuzz::SplitParts(reinterpret_cast<const uint8_t*>(input.data()), input.size(), 6);
      std::string cut;
      for (size_t k = 0; k < parts.size(); ++k) {
        if (k > 0) cut += sp::fuzz::kPartSeparator;
        std::string_view p = parts[k];
        if (k == 1) p = p.substr(0, p.size() - 7);
        if (k == 4) p = p.substr(0, p.size() / 2);
        cut += p;
      }
      Seed("journal", "damaged-cut-line-and-frame", cut);
      std::string other = input;
      other.replace(other.find("fuzz-dense-2x2"), 14, "another-scene!");
      Seed("journal", "damaged-other-scene", other);
    }
  }
}

// --- gui_sidecar: selector byte (0 sidecar JSON, 2 run record JSON, odd settings INI), then the
// text ---

void GuiSeeds() {
  ui::TensorSidecar s;
  s.method = "symmetric";
  Seed("gui_sidecar", "seed-sidecar-scene.json",
       std::string(1, '\0') + ui::WriteTensorSidecar(s).toStdString());
  s.spec.kind = ui::SourceKind::kNpy;
  s.spec.npy_path = "/data/transport.npy";
  s.spec.width = 32;
  s.spec.height = 16;
  s.spec.channels = 1;
  s.spec.seed = 123456789012345ull;
  s.method = "dual";
  Seed("gui_sidecar", "seed-sidecar-npy.json",
       std::string(1, '\0') + ui::WriteTensorSidecar(s).toStdString());
  Seed("gui_sidecar", "damaged-sidecar-truncated.json",
       std::string(1, '\0') + ui::WriteTensorSidecar(s).toStdString().substr(0, 60));
  ui::RunRecord r;
  r.settings.source = s.spec;
  r.settings.method = core::Method::kDual;
  r.settings.pace = 0.05;
  r.devices.calibration = QStringLiteral("/data/rig.json");
  r.label = QStringLiteral("transport.npy 32x16 \u00b7 dual");
  r.started = QDateTime(QDate(2026, 12, 24), QTime(18, 30, 5, 123), Qt::UTC);
  Seed("gui_sidecar", "seed-run-record.json", std::string(1, '\2') + ui::WriteRunRecord(r).toStdString());
  for (const bool npy : {false, true}) {
    const fs::path ini = g_temp / (npy ? "npy.ini" : "scene.ini");
    fs::remove(ini);
    {
      ui::AcquisitionSettings a;
      if (npy) {
        a.source = s.spec;
        a.source.npy_noise_relative = 2.5e-4;
        a.source.npy_symmetrize = true;
        a.method = core::Method::kDual;
        a.rms_test = true;
        a.rms_threshold = 0.003;
        a.max_levels = 4;
        a.pace = 0.05;
      }
      QSettings st(QString::fromStdString(ini.string()), QSettings::IniFormat);
      st.setValue(QStringLiteral("window/geometry"), QByteArray("\x01\x02\xff", 3));
      ui::WriteAcquisitionSettings(a, st);
    }
    Seed("gui_sidecar", npy ? "seed-settings-npy.ini" : "seed-settings-scene.ini",
         std::string(1, '\1') + Bytes(ini));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds CORPUS_DIR\n";
    return 2;
  }
  g_out = argv[1];
  g_temp = fs::temp_directory_path() / ("symphoto-seeds-" + std::to_string(long(::getpid())));
  fs::create_directories(g_temp);
  NpySeeds();
  TensorSeeds();
  ImageSeeds();
  CalibrationSeeds();
  JournalSeeds();
  GuiSeeds();
  fs::remove_all(g_temp);
  return 0;
}
