// Tests of the image files (core/io/image_file.h): OpenEXR and PNG round trips, the raw
// (ungamma'd) reading of PNG samples, and refusal of bad files.

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>
#include <png.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/image_file.h"
#include "tests/test_main.h"

using sp::core::ImageFile;
using sp::core::ReadImageFile;
using sp::core::WriteExr;
using sp::core::WritePng;

namespace {

// Values exactly representable in float32, spanning many magnitudes and signs.
ImageFile FloatImage(int w, int h, int channels) {
  std::mt19937 rng(sp::test::kSeed);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  ImageFile img;
  img.width = w;
  img.height = h;
  img.pixels.resize(int64_t(w) * h, channels);
  for (int64_t k = 0; k < img.pixels.size(); ++k) img.pixels.data()[k] = double(uni(rng));
  img.pixels(0, 0) = double(1e-4f);
  img.pixels(1, 0) = double(1e4f);
  img.pixels(2, channels - 1) = 0.0;
  img.pixels(3, 0) = double(3.0e-30f);
  img.pixels(4, channels - 1) = double(-65504.25f);
  return img;
}

std::string ErrorOfRead(const std::string& path) {
  try {
    ReadImageFile(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool WriteText(const std::string& path, const char* text) {
  QFile f(QString::fromStdString(path));
  return f.open(QIODevice::WriteOnly | QIODevice::Truncate) &&
         f.write(text) == qint64(std::strlen(text));
}

// An EXR written directly with OpenEXR: channel names, pixel type, data window origin.
void WriteRawExr(const std::string& path, int w, int h, const std::vector<std::string>& names,
                 Imf::PixelType type, const std::vector<float>& values, int x0 = 0, int y0 = 0) {
  const Imath::Box2i window(Imath::V2i(x0, y0), Imath::V2i(x0 + w - 1, y0 + h - 1));
  Imf::Header header(window, window);
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(type));
  const size_t nc = names.size();
  std::vector<half> halves(values.begin(), values.end());
  Imf::OutputFile out(path.c_str(), header);
  Imf::FrameBuffer fb;
  for (size_t k = 0; k < nc; ++k) {
    const void* base = type == Imf::HALF ? static_cast<const void*>(halves.data() + k)
                                         : static_cast<const void*>(values.data() + k);
    const size_t item = type == Imf::HALF ? sizeof(half) : sizeof(float);
    fb.insert(names[k], Imf::Slice::Make(type, base, window, item * nc, item * nc * size_t(w)));
  }
  out.setFrameBuffer(fb);
  out.writePixels(h);
}

// A PNG written with libpng's full API, so that the test controls the chunks: bit depth, colour
// type, an optional gAMA chunk and palette. `samples` are row-major, alpha included.
void WriteRawPng(const std::string& path, int w, int h, int depth, int color_type, double gamma,
                 const std::vector<uint16_t>& samples, const std::vector<png_color>& palette = {}) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  QVERIFY(fp);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (gamma > 0) png_set_gAMA(png, info, gamma);
  if (!palette.empty()) png_set_PLTE(png, info, palette.data(), int(palette.size()));
  png_write_info(png, info);
  const size_t per_row = samples.size() / size_t(h);
  for (int y = 0; y < h; ++y) {
    std::vector<png_byte> row;
    for (size_t k = 0; k < per_row; ++k) {
      const uint16_t v = samples[size_t(y) * per_row + k];
      if (depth == 16) row.push_back(png_byte(v >> 8));
      if (depth >= 8) {
        row.push_back(png_byte(v & 0xff));
      } else {  // pack sub-byte samples, most significant first
        const size_t bit = (k * size_t(depth)) % 8;
        if (bit == 0) row.push_back(0);
        row.back() = png_byte(row.back() | (v << (8 - depth - int(bit))));
      }
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

QStringList TempFiles(const std::string& dir) {
  return QDir(QString::fromStdString(dir)).entryList({"*.tmp-*"}, QDir::Files | QDir::Hidden);
}

}  // namespace

class TestImageFile : public QObject {
  Q_OBJECT

 private slots:
  void exrRoundTrip_data();
  void exrRoundTrip();
  void exrHalfWithOffsetWindow();
  void exrRefusals_data();
  void exrRefusals();
  void exrAttributesOutOfStep_data();
  void exrAttributesOutOfStep();
  void pngChunkPastTheEnd();
  void pngRoundTrip_data();
  void pngRoundTrip();
  void png16Bit();
  void pngStoredValuesIgnoreGamma();
  void pngAlphaPaletteAndLowDepth();
  void refusals_data();
  void refusals();
  void writeRefusals();

 private:
  const std::string dir_ = sp::test::ScratchDir("core_image_file");
};

void TestImageFile::exrRoundTrip_data() {
  QTest::addColumn<int>("channels");
  QTest::newRow("Y") << 1;
  QTest::newRow("RGB") << 3;
}

void TestImageFile::exrRoundTrip() {
  QFETCH(int, channels);
  const ImageFile img = FloatImage(7, 3, channels);
  const std::string path = dir_ + "/round_trip.exr";
  WriteExr(path, img);
  const ImageFile r = ReadImageFile(path);
  QCOMPARE(r.width, 7);
  QCOMPARE(r.height, 3);
  QCOMPARE(r.pixels.cols(), Eigen::Index(channels));
  QVERIFY(r.pixels == img.pixels);  // float32 exact: 1e-4 and 1e4 included
  QCOMPARE(r.pixels(1, 0), double(1e4f));

  // What other programs see: float channels R, G, B or Y.
  Imf::InputFile in(path.c_str());
  const Imf::ChannelList& list = in.header().channels();
  for (const char* name :
       channels == 3 ? std::vector<const char*>{"R", "G", "B"} : std::vector<const char*>{"Y"}) {
    QVERIFY(list.findChannel(name));
    QCOMPARE(int(list.findChannel(name)->type), int(Imf::FLOAT));
  }
  QVERIFY(TempFiles(dir_).isEmpty());
}

void TestImageFile::exrHalfWithOffsetWindow() {
  // Half data, a data window not at the origin, and an alpha channel that is ignored.
  std::vector<float> values;
  for (int k = 0; k < 4 * 3 * 4; ++k)
    values.push_back(0.125f * float(k) - 1.0f + (k == 5 ? 1e-3f : 0.0f));
  const std::string path = dir_ + "/half.exr";
  WriteRawExr(path, 4, 3, {"A", "B", "G", "R"}, Imf::HALF, values, 10, 20);
  const ImageFile r = ReadImageFile(path);
  QCOMPARE(r.width, 4);
  QCOMPARE(r.height, 3);
  QCOMPARE(r.pixels.cols(), Eigen::Index(3));
  for (int64_t p = 0; p < 12; ++p) {  // channels were given as A, B, G, R
    QCOMPARE(r.pixels(p, 0), double(float(half(values[size_t(p * 4 + 3)]))));
    QCOMPARE(r.pixels(p, 1), double(float(half(values[size_t(p * 4 + 2)]))));
    QCOMPARE(r.pixels(p, 2), double(float(half(values[size_t(p * 4 + 1)]))));
  }
}

void TestImageFile::exrRefusals_data() {
  QTest::addColumn<QString>("what");
  QTest::addColumn<QString>("fault");
  QTest::newRow("NaN") << "nan"
                       << "NaN at pixel (2, 1), channel G";
  QTest::newRow("Inf in Y") << "inf"
                            << "+Inf at pixel (0, 2), channel Y";
  QTest::newRow("no B") << "rg"
                        << "has channels {G, R}; expected R, G, B or Y";
  QTest::newRow("integer channel") << "uint"
                                   << "channel Y holds integers";
}

void TestImageFile::exrRefusals() {
  QFETCH(QString, what);
  QFETCH(QString, fault);
  const std::string path = dir_ + "/bad_values.exr";
  const std::string w = what.toStdString();
  std::vector<float> v(4 * 3 * 3, 0.5f);
  if (w == "nan") {
    v[size_t((1 * 4 + 2) * 3 + 1)] = std::numeric_limits<float>::quiet_NaN();
    WriteRawExr(path, 4, 3, {"R", "G", "B"}, Imf::FLOAT, v);
  } else if (w == "inf") {
    v.resize(12);
    v[8] = std::numeric_limits<float>::infinity();
    WriteRawExr(path, 4, 3, {"Y"}, Imf::FLOAT, v);
  } else if (w == "rg") {
    v.resize(24);
    WriteRawExr(path, 4, 3, {"R", "G"}, Imf::FLOAT, v);
  } else {
    const Imath::Box2i window(Imath::V2i(0, 0), Imath::V2i(3, 2));
    Imf::Header header(window, window);
    header.channels().insert("Y", Imf::Channel(Imf::UINT));
    std::vector<unsigned> u(12, 7);
    Imf::OutputFile out(path.c_str(), header);
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice::Make(Imf::UINT, u.data(), window));
    out.setFrameBuffer(fb);
    out.writePixels(3);
  }
  const std::string msg = ErrorOfRead(path);
  QVERIFY2(msg.rfind(path + ": ", 0) == 0, msg.c_str());
  QVERIFY2(msg.find(fault.toStdString()) != std::string::npos, msg.c_str());
}

// An attribute whose declared size differs from what OpenEXR reads for its type puts OpenEXR's
// parse out of step with the file: it then takes the next bytes as an attribute and allocates
// what they say (1.6 GB for a 133-byte file found by fuzz/image). Each is refused by name.
void TestImageFile::exrAttributesOutOfStep_data() {
  QTest::addColumn<QString>("attribute");  // "name\0type\0" of the attribute to damage
  QTest::addColumn<int>("delta");          // added to its declared size
  QTest::addColumn<QString>("fault");
  QTest::newRow("channel list shorter than its channels")
      << "channels/chlist" << -1 << "channel list 'channels' is damaged";
  QTest::newRow("channel list longer than its channels")
      << "channels/chlist" << 3 << "channel list 'channels' is damaged";
  QTest::newRow("compression of 4 bytes")
      << "compression/compression" << 3
      << "attribute 'compression' of type compression takes 4 bytes, not 1";
  QTest::newRow("data window of 12 bytes")
      << "dataWindow/box2i" << -4 << "attribute 'dataWindow' of type box2i takes 12 bytes, not 16";
}

void TestImageFile::exrAttributesOutOfStep() {
  QFETCH(QString, attribute);
  QFETCH(int, delta);
  QFETCH(QString, fault);
  const std::string path = dir_ + "/out_of_step.exr";
  WriteExr(path, FloatImage(4, 3, 3));
  QFile file(QString::fromStdString(path));
  QVERIFY(file.open(QIODevice::ReadOnly));
  QByteArray bytes = file.readAll();
  file.close();
  QByteArray key = attribute.toLatin1();
  key.replace('/', '\0');
  key.append('\0');
  const qsizetype at = bytes.indexOf(key);
  QVERIFY2(at > 0, "the attribute is in the file");
  char* size = bytes.data() + at + key.size();
  int32_t declared;
  std::memcpy(&declared, size, 4);  // little-endian, as on this machine
  declared += delta;
  std::memcpy(size, &declared, 4);
  QVERIFY(file.open(QIODevice::WriteOnly | QIODevice::Truncate));
  QCOMPARE(file.write(bytes), bytes.size());
  file.close();
  const std::string msg = ErrorOfRead(path);
  QVERIFY2(msg.rfind(path + ": cannot read OpenEXR: ", 0) == 0, msg.c_str());
  QVERIFY2(msg.find(fault.toStdString()) != std::string::npos, msg.c_str());
}

// libpng allocates what a chunk declares before reading it (1.3 GB for a 100-byte file found by
// fuzz/image); a chunk longer than the rest of the file is refused first.
void TestImageFile::pngChunkPastTheEnd() {
  const std::string path = dir_ + "/long_chunk.png";
  ImageFile img = FloatImage(4, 3, 3);
  img.pixels = img.pixels.cwiseAbs().cwiseMin(1.0);
  WritePng(path, img);
  QFile file(QString::fromStdString(path));
  QVERIFY(file.open(QIODevice::ReadWrite));
  QByteArray bytes = file.readAll();
  const qsizetype at = bytes.indexOf("IDAT") - 4;
  QVERIFY(at > 8);
  const unsigned char huge[4] = {0x4d, 0x00, 0x00, 0x00};  // 1,291,845,632 bytes
  QVERIFY(file.seek(at));
  QCOMPARE(file.write(reinterpret_cast<const char*>(huge), 4), qint64(4));
  file.close();
  const std::string msg = ErrorOfRead(path);
  const std::string expected = path + ": cannot read PNG: the chunk at byte " +
                               std::to_string(at) +
                               " claims 1291845632 bytes, more than the file holds";
  QVERIFY2(msg.rfind(expected, 0) == 0, msg.c_str());
}

void TestImageFile::pngRoundTrip_data() {
  QTest::addColumn<int>("channels");
  QTest::newRow("grey") << 1;
  QTest::newRow("rgb") << 3;
}

void TestImageFile::pngRoundTrip() {
  QFETCH(int, channels);
  ImageFile img = FloatImage(6, 5, channels);
  img.pixels = (img.pixels.array() * 0.8 + 0.5).matrix();  // mostly inside [0, 1]
  img.pixels(0, 0) = -0.5;                                 // clamped to 0
  img.pixels(1, 0) = 1.7;                                  // clamped to 1
  img.pixels(2, 0) = 100.0 / 255.0;                        // exact level
  img.pixels(3, 0) = 100.4 / 255.0;                        // rounds down
  img.pixels(4, 0) = 100.6 / 255.0;                        // rounds up
  const std::string path = dir_ + "/round_trip.png";
  WritePng(path, img);
  const ImageFile r = ReadImageFile(path);
  QCOMPARE(r.width, 6);
  QCOMPARE(r.height, 5);
  QCOMPARE(r.pixels.cols(), Eigen::Index(channels));
  for (int64_t p = 0; p < r.pixels.rows(); ++p)
    for (int c = 0; c < channels; ++c) {
      const double want =
          double(std::lround(std::min(1.0, std::max(0.0, img.pixels(p, c))) * 255.0)) / 255.0;
      QCOMPARE(r.pixels(p, c), want);
    }
  QCOMPARE(r.pixels(0, 0), 0.0);
  QCOMPARE(r.pixels(1, 0), 1.0);
  QCOMPARE(r.pixels(2, 0), 100.0 / 255.0);
  QCOMPARE(r.pixels(3, 0), 100.0 / 255.0);
  QCOMPARE(r.pixels(4, 0), 101.0 / 255.0);
  QVERIFY(TempFiles(dir_).isEmpty());
}

void TestImageFile::png16Bit() {
  // Written with libpng's simplified API as 16-bit linear RGB: each value reads as v / 65535.
  const int w = 5, h = 2;
  std::vector<uint16_t> v(size_t(w * h * 3));
  for (size_t k = 0; k < v.size(); ++k) v[k] = uint16_t((k * 7919u + 13u) % 65536u);
  v[0] = 0;
  v[1] = 65535;
  v[2] = 1;
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = w;
  image.height = h;
  image.format = PNG_FORMAT_LINEAR_RGB;
  const std::string path = dir_ + "/sixteen.png";
  QVERIFY2(png_image_write_to_file(&image, path.c_str(), 0, v.data(), 0, nullptr), image.message);
  const ImageFile r = ReadImageFile(path);
  QCOMPARE(r.width, w);
  QCOMPARE(r.height, h);
  QCOMPARE(r.pixels.cols(), Eigen::Index(3));
  for (int64_t p = 0; p < w * h; ++p)
    for (int c = 0; c < 3; ++c) QCOMPARE(r.pixels(p, c), v[size_t(p * 3 + c)] / 65535.0);
}

void TestImageFile::pngStoredValuesIgnoreGamma() {
  // A gAMA chunk would make libpng convert the samples; the stored values are what counts.
  const std::string p8 = dir_ + "/gamma1_8bit.png";
  WriteRawPng(p8, 4, 1, 8, PNG_COLOR_TYPE_GRAY, 1.0, {0, 10, 100, 255});
  const ImageFile r8 = ReadImageFile(p8);
  QCOMPARE(r8.pixels.cols(), Eigen::Index(1));
  QCOMPARE(r8.pixels(1, 0), 10.0 / 255.0);
  QCOMPARE(r8.pixels(2, 0), 100.0 / 255.0);

  const std::string p16 = dir_ + "/gamma045_16bit.png";
  WriteRawPng(p16, 4, 1, 16, PNG_COLOR_TYPE_GRAY, 0.45455, {0, 1000, 30000, 65535});
  const ImageFile r16 = ReadImageFile(p16);
  QCOMPARE(r16.pixels(1, 0), 1000.0 / 65535.0);
  QCOMPARE(r16.pixels(2, 0), 30000.0 / 65535.0);
  QCOMPARE(r16.pixels(3, 0), 1.0);
}

void TestImageFile::pngAlphaPaletteAndLowDepth() {
  // 8-bit RGBA: colour as stored whatever the alpha.
  const std::string rgba = dir_ + "/rgba.png";
  WriteRawPng(rgba, 2, 1, 8, PNG_COLOR_TYPE_RGB_ALPHA, 0, {10, 20, 30, 0, 200, 100, 50, 128});
  ImageFile r = ReadImageFile(rgba);
  QCOMPARE(r.pixels.cols(), Eigen::Index(3));
  QCOMPARE(r.pixels(0, 0), 10.0 / 255.0);
  QCOMPARE(r.pixels(0, 2), 30.0 / 255.0);
  QCOMPARE(r.pixels(1, 1), 100.0 / 255.0);

  // 16-bit grey + opaque alpha: as stored; a transparent pixel is refused (libpng would scale it).
  const std::string ga = dir_ + "/ga16.png";
  WriteRawPng(ga, 2, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA, 0, {1000, 65535, 54321, 65535});
  r = ReadImageFile(ga);
  QCOMPARE(r.pixels.cols(), Eigen::Index(1));
  QCOMPARE(r.pixels(0, 0), 1000.0 / 65535.0);
  QCOMPARE(r.pixels(1, 0), 54321.0 / 65535.0);
  WriteRawPng(ga, 2, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA, 0, {1000, 65535, 54321, 30000});
  const std::string msg = ErrorOfRead(ga);
  QVERIFY2(msg.rfind(ga + ": 16-bit PNG with transparency at pixel (1, 0)", 0) == 0, msg.c_str());

  // Palette: RGB of the entries.
  const std::string pal = dir_ + "/palette.png";
  WriteRawPng(pal, 3, 1, 8, PNG_COLOR_TYPE_PALETTE, 0, {2, 0, 1},
              {png_color{1, 2, 3}, png_color{40, 50, 60}, png_color{255, 128, 0}});
  r = ReadImageFile(pal);
  QCOMPARE(r.pixels.cols(), Eigen::Index(3));
  QCOMPARE(r.pixels(0, 0), 1.0);
  QCOMPARE(r.pixels(0, 1), 128.0 / 255.0);
  QCOMPARE(r.pixels(1, 2), 3.0 / 255.0);
  QCOMPARE(r.pixels(2, 0), 40.0 / 255.0);

  // 2-bit grey: levels v / 3.
  const std::string low = dir_ + "/grey2.png";
  WriteRawPng(low, 4, 2, 2, PNG_COLOR_TYPE_GRAY, 0, {0, 1, 2, 3, 3, 2, 1, 0});
  r = ReadImageFile(low);
  QCOMPARE(r.width, 4);
  QCOMPARE(r.height, 2);
  for (int64_t p = 0; p < 8; ++p) QCOMPARE(r.pixels(p, 0), double(p < 4 ? p : 7 - p) / 3.0);
}

void TestImageFile::refusals_data() {
  QTest::addColumn<QString>("name");
  QTest::addColumn<QString>("content");  // "" = no file; "valid png/exr, half" = a cut file
  QTest::addColumn<QString>("fault");
  QTest::newRow("missing exr") << "missing.exr"
                               << ""
                               << "cannot open: No such file or directory";
  QTest::newRow("missing png") << "missing.png"
                               << ""
                               << "cannot open: No such file or directory";
  QTest::newRow("unknown extension")
      << "image.tif"
      << "text"
      << "unknown image file extension '.tif' (expected .exr or .png)";
  QTest::newRow("no extension") << "image"
                                << "text"
                                << "unknown image file extension ''";
  QTest::newRow("text as png") << "text.png"
                               << "text"
                               << "not a PNG file";
  QTest::newRow("text as exr") << "text.exr"
                               << "text"
                               << "cannot read OpenEXR";
  QTest::newRow("cut png") << "cut.png"
                           << "png"
                           << "cannot read PNG";
  QTest::newRow("cut exr") << "cut.exr"
                           << "exr"
                           << "cannot read OpenEXR";
}

void TestImageFile::refusals() {
  QFETCH(QString, name);
  QFETCH(QString, content);
  QFETCH(QString, fault);
  const std::string path = dir_ + "/" + name.toStdString();
  const QString qpath = QString::fromStdString(path);
  QFile::remove(qpath);
  if (content == "text") {
    QVERIFY(WriteText(path, "not an image at all, just some text\n"));
  } else if (content == "png" || content == "exr") {
    ImageFile img = FloatImage(32, 32, 3);
    img.pixels = img.pixels.cwiseAbs();
    if (content == "png")
      WritePng(path, img);
    else
      WriteExr(path, img);
    QVERIFY(QFile::resize(qpath, QFileInfo(qpath).size() / 2));
  }
  const std::string msg = ErrorOfRead(path);
  QVERIFY2(msg.rfind(path + ": ", 0) == 0, msg.c_str());
  QVERIFY2(msg.find(fault.toStdString()) != std::string::npos, msg.c_str());
}

void TestImageFile::writeRefusals() {
  ImageFile img = FloatImage(4, 3, 3);
  img.pixels(5, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string exr = dir_ + "/nan_out.exr", png = dir_ + "/nan_out.png";
  QFile::remove(QString::fromStdString(exr));
  QFile::remove(QString::fromStdString(png));
  QCOMPARE(ErrorOf([&] { WriteExr(exr, img); }),
           exr + ": cannot write NaN at pixel (1, 1), channel 1");
  QCOMPARE(ErrorOf([&] { WritePng(png, img); }),
           png + ": cannot write NaN at pixel (1, 1), channel 1");
  QVERIFY(!QFile::exists(QString::fromStdString(exr)));
  QVERIFY(!QFile::exists(QString::fromStdString(png)));

  img = FloatImage(4, 3, 3);
  img.height = 4;  // pixel count no longer matches
  QVERIFY(ErrorOf([&] { WriteExr(exr, img); }).find("image has 12 pixels, but 4x4 = 16") !=
          std::string::npos);

  // A missing directory: the error names the file, nothing is left behind.
  const std::string missing = dir_ + "/no/such/dir/out.png";
  const std::string msg = ErrorOf([&] { WritePng(missing, FloatImage(4, 3, 1)); });
  QVERIFY2(msg.rfind(missing + ": cannot create the file: No such file or directory", 0) == 0,
           msg.c_str());
  QVERIFY(ErrorOf([&] {
            WriteExr(dir_ + "/no/x.exr", FloatImage(4, 3, 1));
          }).rfind(dir_ + "/no/x.exr: ", 0) == 0);
  QVERIFY(!QDir(QString::fromStdString(dir_ + "/no")).exists());
  QVERIFY(TempFiles(dir_).isEmpty());
}

SP_TEST_MAIN(TestImageFile)
#include "test_image_file.moc"
