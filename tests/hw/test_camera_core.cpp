// The camera plumbing without devices: raw pixel formats to linear frames, demosaicing (against
// the virtual lab's), latest-frame-wins delivery, the rig's pixel map, and the messages of
// OpenCamera for an unknown camera.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sensor/camera_model.h"
#include "hw/camera/camera.h"
#include "hw/camera/demosaic.h"
#include "hw/camera/frame_stream.h"
#include "hw/camera/raw_conversion.h"
#include "hw/rig/pixel_map.h"
#include "tests/test_main.h"

using namespace sp;
using namespace sp::hw;

Q_DECLARE_METATYPE(sp::hw::PixelFormat)

namespace {

std::vector<uint8_t> Words(const std::vector<uint16_t>& v) {
  std::vector<uint8_t> out(v.size() * 2);
  std::memcpy(out.data(), v.data(), out.size());
  return out;
}

Frame Convert(const std::vector<uint8_t>& bytes, int w, int h, PixelFormat f, bool demosaic = false,
              size_t row_bytes = 0) {
  RawImage raw;
  raw.data = bytes.data();
  raw.size = bytes.size();
  raw.width = w;
  raw.height = h;
  raw.format = f;
  raw.row_bytes = row_bytes;
  return ConvertRaw(raw, demosaic);
}

}  // namespace

class TestCameraCore : public QObject {
  Q_OBJECT

 private slots:
  void formatNames() {
    for (PixelFormat f : SupportedPixelFormats()) {
      QCOMPARE(ParsePixelFormat(PixelFormatName(f)), f);
      QVERIFY(PixelFormatBits(f) >= 8);
    }
    QCOMPARE(ParsePixelFormat("YUV422_8"), PixelFormat::kUnknown);
    QCOMPARE(PixelFormatColourChannels(PixelFormat::kBayerGB12), 3);
    QCOMPARE(PixelFormatCfa(PixelFormat::kBayerGB12), Cfa::kGBRG);
    QCOMPARE(PixelFormatRowBytes(PixelFormat::kMono12Packed, 5), size_t(8));
  }

  // Each format's raw values come back as value * full scale, and full scale counts saturated.
  void linearValues_data() {
    QTest::addColumn<PixelFormat>("format");
    QTest::addColumn<int>("full");
    QTest::newRow("Mono8") << PixelFormat::kMono8 << 255;
    QTest::newRow("Mono10") << PixelFormat::kMono10 << 1023;
    QTest::newRow("Mono12") << PixelFormat::kMono12 << 4095;
    QTest::newRow("Mono16") << PixelFormat::kMono16 << 65535;
  }
  void linearValues() {
    QFETCH(PixelFormat, format);
    QFETCH(int, full);
    const int w = 7, h = 3;
    std::vector<uint16_t> dn(size_t(w * h));
    for (size_t i = 0; i < dn.size(); ++i) dn[i] = uint16_t((i * 97) % size_t(full + 1));
    dn[4] = uint16_t(full);
    dn[5] = uint16_t(full);
    std::vector<uint8_t> bytes;
    if (PixelFormatBits(format) == 8)
      for (uint16_t v : dn) bytes.push_back(uint8_t(v));
    else
      bytes = Words(dn);
    const Frame f = Convert(bytes, w, h, format);
    QCOMPARE(f.width, w);
    QCOMPARE(f.channels, 1);
    QCOMPARE(f.full_scale(), full);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) QCOMPARE(f.raw(x, y), int(dn[size_t(y * w + x)]));
    QVERIFY(f.saturated >= 2);
    int64_t at_full = 0;
    for (uint16_t v : dn) at_full += v == full;
    QCOMPARE(f.saturated, at_full);
  }

  void packed12() {
    // Two pixels 0xABC and 0x123 in each packing.
    const std::vector<uint8_t> gige = {0xAB, 0x3C, 0x12};  // Mono12Packed: hi bytes, nibbles
    const Frame a = Convert(gige, 2, 1, PixelFormat::kMono12Packed);
    QCOMPARE(a.raw(0, 0), 0xABC);
    QCOMPARE(a.raw(1, 0), 0x123);
    const std::vector<uint8_t> pfnc = {0xBC, 0x3A, 0x12};  // Mono12p: little-endian stream
    const Frame b = Convert(pfnc, 2, 1, PixelFormat::kMono12p);
    QCOMPARE(b.raw(0, 0), 0xABC);
    QCOMPARE(b.raw(1, 0), 0x123);
  }

  void rgbOrderAndStride() {
    // Two BGR8 pixels per row, rows padded to 8 bytes.
    const std::vector<uint8_t> bgr = {10, 20, 30, 40, 50, 60, 0, 0, 1, 2, 3, 4, 5, 6, 0, 0};
    const Frame f = Convert(bgr, 2, 2, PixelFormat::kBGR8, false, 8);
    QCOMPARE(f.channels, 3);
    QCOMPARE(f.raw(0, 0, 0), 30);  // R
    QCOMPARE(f.raw(0, 0, 2), 10);  // B
    QCOMPARE(f.raw(1, 1, 0), 6);
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                             Convert(std::vector<uint8_t>(5), 2, 2, PixelFormat::kRGB8));
  }

  // The hw demosaic is the virtual lab's for RGGB, and the other layouts are the same image
  // seen from a shifted origin.
  void demosaicMatchesCore() {
    const int w = 9, h = 6;
    std::mt19937_64 rng(sp::test::kSeed);
    std::uniform_real_distribution<double> u(0, 1);
    core::Image mosaic(w * h, 1), var(w * h, 1);
    for (int i = 0; i < w * h; ++i) {
      mosaic(i, 0) = u(rng);
      var(i, 0) = u(rng);
    }
    core::Image a, av, b, bv;
    DemosaicImage(mosaic, &var, w, h, Cfa::kRGGB, &a, &av);
    core::BayerDemosaic(mosaic, var, w, h, &b, &bv);
    QVERIFY((a - b).cwiseAbs().maxCoeff() < 1e-12);
    QVERIFY((av - bv).cwiseAbs().maxCoeff() < 1e-12);
    // GRBG at (x, y) is RGGB at (x + 1, y): the demosaic of the cropped image agrees inside.
    core::Image cropped((w - 1) * h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w - 1; ++x) cropped(y * (w - 1) + x, 0) = mosaic(y * w + x + 1, 0);
    core::Image c;
    DemosaicImage(cropped, nullptr, w - 1, h, Cfa::kGRBG, &c, nullptr);
    for (int y = 1; y < h - 1; ++y)
      for (int x = 1; x < w - 2; ++x)
        for (int ch = 0; ch < 3; ++ch)
          QVERIFY(std::abs(c(y * (w - 1) + x, ch) - a(y * w + x + 1, ch)) < 1e-12);
  }

  void bayerFrameDemosaiced() {
    // A flat grey mosaic demosaics to flat grey; the raw frame keeps its layout.
    const int w = 4, h = 4;
    const std::vector<uint8_t> flat(size_t(w * h), 200);
    const Frame raw = Convert(flat, w, h, PixelFormat::kBayerBG8, false);
    QCOMPARE(raw.channels, 1);
    QCOMPARE(raw.cfa, Cfa::kBGGR);
    const Frame rgb = Convert(flat, w, h, PixelFormat::kBayerBG8, true);
    QCOMPARE(rgb.channels, 3);
    QCOMPARE(rgb.cfa, Cfa::kNone);
    for (float v : rgb.pixels) QCOMPARE(std::lround(v * 255.0f), 200L);
  }

  // While the consumer is busy, newer frames replace the waiting one: it gets the newest.
  void frameStreamLatestWins() {
    FrameStream stream;
    std::mutex m;
    std::condition_variable cv;
    bool release = false;
    std::vector<uint64_t> seen;
    const uint64_t gen = stream.Start([&](std::shared_ptr<const Frame> f) {
      std::unique_lock<std::mutex> lock(m);
      seen.push_back(f->sequence);
      cv.notify_all();
      cv.wait(lock, [&] { return release; });
    });
    auto frame = [](uint64_t k) {
      Frame f;
      f.sequence = k;
      return f;
    };
    stream.Offer(frame(1), gen);
    {
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [&] { return seen.size() == 1; });  // the consumer holds frame 1
    }
    for (uint64_t k = 2; k <= 10; ++k) stream.Offer(frame(k), gen);
    stream.Offer(frame(99), gen - 1);  // a late frame of an older generation
    {
      std::lock_guard<std::mutex> lock(m);
      release = true;
    }
    cv.notify_all();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (seen.size() >= 2 || std::chrono::steady_clock::now() > deadline) break;
      }
      QThread::msleep(5);
    }
    stream.Stop();
    QCOMPARE(seen.size(), size_t(2));
    QCOMPARE(seen[1], uint64_t(10));
    const FrameStream::Stats s = stream.stats();
    QCOMPARE(s.delivered, uint64_t(2));
    QCOMPARE(s.replaced, uint64_t(8));
    QCOMPARE(s.stale, uint64_t(1));
    // After Stop, offers of the old generation are stale and nothing is delivered.
    stream.Offer(frame(11), gen);
    QCOMPARE(stream.stats().delivered, uint64_t(2));
  }

  void pixelMap() {
    // Identity: the projector image is the pattern placed at the top left.
    const PixelMap id = PixelMap().Resolved(3, 2);
    QCOMPARE(id.width, 3);
    QVERIFY(id.identity());
    PixelMap small = PixelMap::Identity(2, 2);
    core::Image p(4, 1);
    p << 1, 2, 3, 4;
    const core::Image img = small.ToProjector(p, 3, 2);
    QCOMPARE(img(0, 0), 1.0);
    QCOMPARE(img(1, 0), 2.0);
    QCOMPARE(img(2, 0), 0.0);
    QCOMPARE(img(3, 0), 3.0);
    // Bilinear camera positions: value and variance.
    PixelMap m = PixelMap::Identity(1, 1);
    m.camera_x = {0.5f};
    m.camera_y = {0.25f};
    m.Check(1, 1, 2, 2);
    core::Image cam(4, 1), var = core::Image::Ones(4, 1);
    cam << 0, 4, 8, 12;
    core::Image v, vv;
    m.ToRays(cam, var, 2, 2, &v, &vv);
    QCOMPARE(v(0, 0), 0.75 * 2 + 0.25 * 10);
    const double w2 = 2 * (0.375 * 0.375) + 2 * (0.125 * 0.125);
    QVERIFY(std::abs(vv(0, 0) - w2) < 1e-12);
    m.camera_x = {1.5f};
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, m.Check(1, 1, 2, 2));
  }

  void unknownCameraIsNamed() {
    try {
      OpenCamera("no-such-camera-42");
      QFAIL("OpenCamera accepted a camera that is not there");
    } catch (const DeviceError& e) {
      const std::string msg = e.what();
      QVERIFY2(msg.rfind("camera 'no-such-camera-42' not found; available: ", 0) == 0, msg.c_str());
      QVERIFY2(msg.find("virtual") != std::string::npos, msg.c_str());
    }
    try {
      OpenCamera("virtual:no-such-scene");
      QFAIL("OpenCamera accepted an unknown scene");
    } catch (const DeviceError& e) {
      QVERIFY2(std::string(e.what()).find("there is no scene 'no-such-scene'") != std::string::npos,
               e.what());
    }
    bool virtual_listed = false;
    for (const CameraInfo& c : ListCameras()) virtual_listed = virtual_listed || c.id == "virtual";
    QVERIFY(virtual_listed);
  }
};

SP_TEST_MAIN(TestCameraCore)
#include "test_camera_core.moc"
