// The simulated scenes of the virtual lab: symmetry, energy, dense export, determinism, the
// stiff scenes' figures, odd sizes and refused options.

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <thread>

#include "core/lab/scenes.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

constexpr double kPi = 3.14159265358979323846;

SceneOptions Small(int w = 24, int h = 20) {
  SceneOptions o;
  o.width = w;
  o.height = h;
  return o;
}

Image Unit(int64_t n, int64_t j) {
  Image e = Image::Zero(n, 1);
  e(j, 0) = 1;
  return e;
}

// sum_c T_c p_c from a dense export, p rays x 1 or rays x channels.
Image DenseApply(const DenseTransport& t, const Image& p) {
  Image out(t.rays(), t.channels());
  for (int c = 0; c < t.channels(); ++c)
    out.col(c) = t.channel[size_t(c)].cast<double>() * p.col(p.cols() == 1 ? 0 : c);
  return out;
}

void AllScenes() {
  QTest::addColumn<QString>("scene");
  for (const SceneInfo& s : SceneCatalog())
    QTest::newRow(s.name.c_str()) << QString::fromStdString(s.name);
}

}  // namespace

class TestScenes : public QObject {
  Q_OBJECT

 private slots:
  void catalogNamesTheScenes() {
    std::set<std::string> names;
    for (const SceneInfo& s : SceneCatalog()) {
      QVERIFY2(!s.description.empty(), s.name.c_str());
      names.insert(s.name);
    }
    for (const char* want :
         {"plane", "groove-white", "groove-mixed", "groove-textured", "book", "blocker",
          "subsurface", "mirror", "lightfield-3x3", "hdr-extreme", "dark", "asymmetric"})
      QVERIFY2(names.count(want), want);
    QCOMPARE(names.size(), SceneCatalog().size());
    try {
      MakeScene("teapot", Small());
      QFAIL("an unknown scene was accepted");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(std::string(e.what()).find("teapot") != std::string::npos, e.what());
      QVERIFY2(std::string(e.what()).find("groove-white") != std::string::npos, e.what());
    }
  }

  // T_ij against T_ji, both from Apply() on unit vectors, on pairs that include each sampled
  // ray's strongest partners (so the off-diagonal terms are tested, not only zeros).
  void symmetricToFloatPrecision_data() { AllScenes(); }
  void symmetricToFloatPrecision() {
    QFETCH(QString, scene);
    const auto s = MakeSurfaceScene(scene.toStdString(), Small());
    const int64_t n = s->rays();
    std::mt19937_64 rng(sp::test::kSeed);
    std::set<int64_t> rays;
    std::uniform_int_distribution<int64_t> pick(0, n - 1);
    for (int k = 0; k < 8; ++k) {
      const int64_t j = pick(rng);
      rays.insert(j);
      const Image col = s->Apply(Unit(n, j));
      std::vector<std::pair<double, int64_t>> partners;
      for (int64_t i = 0; i < n; ++i)
        if (i != j) partners.push_back({col.row(i).maxCoeff(), i});
      std::partial_sort(partners.begin(), partners.begin() + 3, partners.end(), std::greater<>());
      for (int m = 0; m < 3; ++m) rays.insert(partners[size_t(m)].second);
    }
    // A far pair too: the mirror and the 3x3 views couple distant rays.
    std::vector<int64_t> list(rays.begin(), rays.end());
    std::vector<Image> cols;
    for (int64_t j : list) cols.push_back(s->Apply(Unit(n, j)));
    double scale = 0, worst = 0, offdiag = 0;
    for (const Image& c : cols)
      for (int64_t k = 0; k < c.size(); ++k) scale = std::max(scale, std::abs(c.data()[k]));
    for (size_t a = 0; a < list.size(); ++a)
      for (size_t b = 0; b < list.size(); ++b) {
        for (int64_t c = 0; c < cols[b].cols(); ++c) {
          const double tij = cols[b](list[a], c), tji = cols[a](list[b], c);
          worst = std::max(worst, std::abs(tij - tji));
          if (a != b) offdiag = std::max(offdiag, std::abs(tij));
        }
      }
    QVERIFY2(scale > 0, "the scene returns no light");
    QVERIFY2(offdiag > 0, "no off-diagonal transport among the sampled pairs");
    if (s->symmetric()) {
      QVERIFY2(worst <= 1e-6 * scale,
               qPrintable(QString("|T_ij - T_ji| = %1, max |T| = %2").arg(worst).arg(scale)));
    } else {
      // The lens ghost: light at x lands also at centre - (x - centre)/2, so T_ij != T_ji for
      // pairs related by the ghost mapping. Whole dense matrix at this size.
      const DenseTransport::Asymmetry a = ToDense(*s).MeasureAsymmetry();
      QVERIFY2(a.worst > 1e-3 * a.max_abs,
               qPrintable(QString("asymmetry only %1 of %2").arg(a.worst).arg(a.max_abs)));
    }
  }

  // Energy: for every projector ray j, the light that all camera rays receive, sum_i T_ij, is at
  // most what the model lets one unit of flux return (TransportSummary::ColumnSumBound):
  //  - the direct bounce returns at most albedo (+ retro gain) x q / pi in the ray's own view,
  //    and at most albedo x q / pi in each other view that sees the same surface cell
  //    (q = a_ref / beam area, the inverse-square gain of a pinhole; 1 for orthographic rigs);
  //  - a diffuse bounce sends a share rho_j of the flux on; the kernel V cos cos / (pi r^2)
  //    integrated over what the camera covers bounds what reaches it, times rho_i;
  //  - subsurface scattering returns at most its albedo alpha, spread by Gaussians summing to 1;
  //  - the optics blur has non-negative taps summing to at most 1, so it cannot add light.
  // Separately, the form factors of every patch sum to at most 1 (light is not created in a
  // bounce), and the floodlit image is finite and non-negative.
  void energyIsConserved_data() { AllScenes(); }
  void energyIsConserved() {
    QFETCH(QString, scene);
    const auto s = MakeSurfaceScene(scene.toStdString(), Small());
    const DenseTransport t = ToDense(*s);
    const double bound = s->summary().ColumnSumBound();
    QVERIFY(std::isfinite(bound));
    double worst = 0, min_entry = 0, max_entry = 0;
    for (const Eigen::MatrixXf& m : t.channel) {
      worst = std::max(worst, double(m.colwise().sum().maxCoeff()));
      min_entry = std::min(min_entry, double(m.minCoeff()));
      max_entry = std::max(max_entry, double(m.maxCoeff()));
    }
    QVERIFY2(worst <= bound * (1 + 1e-5),
             qPrintable(QString("a ray returns %1, more than the bound %2").arg(worst).arg(bound)));
    QVERIFY2(min_entry >= -1e-6 * max_entry,
             qPrintable(QString("negative transport %1").arg(min_entry)));
    QVERIFY2(
        s->summary().form_factor_max <= 1.0,
        qPrintable(QString("form factors of a patch sum to %1").arg(s->summary().form_factor_max)));
    const Image flood = s->Apply(Image::Ones(s->rays(), 1));
    QVERIFY(AllFinite(flood));
    QVERIFY2(flood.minCoeff() >= 0,
             qPrintable(QString("floodlit minimum %1").arg(flood.minCoeff())));
    QVERIFY(flood.maxCoeff() > 0);
  }

  void denseExportMatchesApply_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("channels");
    for (const SceneInfo& s : SceneCatalog()) {
      QTest::newRow((s.name + " rgb").c_str()) << QString::fromStdString(s.name) << 3;
      QTest::newRow((s.name + " grey").c_str()) << QString::fromStdString(s.name) << 1;
    }
  }
  void denseExportMatchesApply() {
    QFETCH(QString, scene);
    QFETCH(int, channels);
    SceneOptions o = Small(17, 13);
    o.channels = channels;
    const auto s = MakeScene(scene.toStdString(), o);
    const DenseTransport t = ToDense(*s);
    QCOMPARE(t.channels(), channels);
    QCOMPARE(t.rays(), s->rays());
    std::mt19937_64 rng(sp::test::kSeed);
    std::uniform_real_distribution<double> uni(0, 1);
    for (int cols : {1, channels}) {
      Image p(s->rays(), cols);
      for (int64_t k = 0; k < p.size(); ++k) p.data()[k] = uni(rng);
      const Image implicit = s->Apply(p), dense = DenseApply(t, p);
      const double rel = (implicit - dense).norm() / implicit.norm();
      QVERIFY2(rel < 1e-5, qPrintable(QString("relative difference %1").arg(rel)));
    }
  }

  void deterministicForASeed() {
    SceneOptions o = Small(31, 29);
    for (const char* name : {"groove-textured", "subsurface", "lightfield-3x3"}) {
      const auto a = MakeScene(name, o), b = MakeScene(name, o);
      const Image p = Image::Ones(a->rays(), 1);
      QVERIFY2(a->Apply(p) == b->Apply(p), name);
    }
    SceneOptions other = o;
    other.seed = o.seed + 1;
    const Image p = Image::Ones(o.width * o.height, 1);
    QVERIFY(MakeScene("groove-textured", o)->Apply(p) !=
            MakeScene("groove-textured", other)->Apply(p));
  }

  void applyIsThreadSafe() {
    const auto s = MakeScene("lightfield-3x3", Small(40, 40));
    std::mt19937_64 rng(sp::test::kSeed);
    std::uniform_real_distribution<double> uni(0, 1);
    Image p(s->rays(), 3);
    for (int64_t k = 0; k < p.size(); ++k) p.data()[k] = uni(rng);
    const Image serial = s->Apply(p);
    std::vector<Image> results(4);
    std::vector<std::thread> pool;
    for (size_t k = 0; k < results.size(); ++k)
      pool.emplace_back([&, k] {
        for (int r = 0; r < 5; ++r) results[k] = s->Apply(p);
      });
    for (std::thread& t : pool) t.join();
    for (const Image& r : results) QVERIFY(r == serial);
  }

  void whitePlaneReturnsOneOverPi() {
    const auto s = MakeScene("white", Small(32, 32));
    const Image flood = s->Apply(Image::Ones(s->rays(), 1));
    // Away from the border (where the zero-padded blur loses light) every ray returns 1/pi.
    for (int y = 4; y < 28; ++y)
      for (int x = 4; x < 28; ++x)
        for (int c = 0; c < 3; ++c) QVERIFY(std::abs(flood(y * 32 + x, c) - 1 / kPi) < 1e-12);
  }

  void hdrExtremeSpansAMillion() {
    for (int size : {24, 64, 128}) {
      const auto s = MakeScene("hdr-extreme", Small(size, size));
      const Image flood = s->Apply(Image::Ones(s->rays(), 1));
      QVERIFY(flood.minCoeff() > 0);
      const double range = flood.maxCoeff() / flood.minCoeff();
      QVERIFY2(range >= 1e6, qPrintable(QString("%1x%1: floodlit range %2").arg(size).arg(range)));
    }
  }

  void darkSceneIsAtTheNoiseFloor() {
    const Image p = Image::Ones(24 * 20, 1);
    const double bright = MakeScene("groove-textured", Small())->Apply(p).maxCoeff();
    const double dark = MakeScene("dark", Small())->Apply(p).maxCoeff();
    QVERIFY(std::abs(dark / bright - 1e-4) < 1e-9);
  }

  // The structure each scene is there for.
  void mirrorCouplesDistantRays() {
    const SceneOptions o = Small(40, 40);
    const auto s = MakeScene("mirror", o);
    // A floor ray at x = -0.5 (pixel 10) is seen again through the mirror, far to the right.
    const Image col = s->Apply(Unit(s->rays(), 20 * 40 + 10));
    double far = 0;
    for (int x = 25; x < 40; ++x) far = std::max(far, col.row(20 * 40 + x).maxCoeff());
    QVERIFY2(far > 0.05 * col.maxCoeff(),
             qPrintable(QString("mirror image %1 of %2").arg(far).arg(col.maxCoeff())));
  }

  void lightfieldViewsShareTheScene() {
    const SceneOptions o = Small(60, 60);
    const auto s = MakeScene("lightfield-3x3", o);
    // The centre ray of the centre tile lights the same floor point in the other tiles.
    const Image col = s->Apply(Unit(s->rays(), 30 * 60 + 30));
    int tiles = 0;
    for (int ty = 0; ty < 3; ++ty)
      for (int tx = 0; tx < 3; ++tx) {
        if (tx == 1 && ty == 1) continue;
        double m = 0;
        for (int y = ty * 20; y < ty * 20 + 20; ++y)
          for (int x = tx * 20; x < tx * 20 + 20; ++x)
            m = std::max(m, col.row(y * 60 + x).maxCoeff());
        if (m > 0.01 * col.maxCoeff()) ++tiles;
      }
    QVERIFY2(tiles >= 6, qPrintable(QString("only %1 other views see the lit point").arg(tiles)));
  }

  void subsurfaceSpreadsWithinABlob() {
    const SceneOptions o = Small(64, 64);
    const auto s = MakeScene("subsurface", o);
    const Image flood = s->Apply(Image::Ones(s->rays(), 1));
    // The brightest floodlit ray is on a blob; light entering there leaves 4+ pixels away.
    Image::Index best, c;
    flood.maxCoeff(&best, &c);
    const Image col = s->Apply(Unit(s->rays(), best));
    const int bx = int(best % 64), by = int(best / 64);
    double ring = 0;
    for (int dy = -6; dy <= 6; ++dy)
      for (int dx = -6; dx <= 6; ++dx) {
        const int x = bx + dx, y = by + dy;
        if (x < 0 || y < 0 || x >= 64 || y >= 64 || dx * dx + dy * dy < 16) continue;
        ring = std::max(ring, col.row(y * 64 + x).maxCoeff());
      }
    QVERIFY2(ring > 1e-3 * col.maxCoeff(),
             qPrintable(QString("subsurface glow %1 of %2").arg(ring).arg(col.maxCoeff())));
  }

  void blockerCastsInterreflectionShadows() {
    const auto s = MakeScene("blocker", Small(48, 48));
    // Light on the left face reaching the right face (x > 0), for a ray behind the slab (y = 0)
    // and one beyond its end (y = 0.9).
    auto across = [&](int row) {
      const Image col = s->Apply(Unit(s->rays(), row * 48 + 19));
      double sum = 0;
      for (int y = 0; y < 48; ++y)
        for (int x = 27; x < 48; ++x) sum += col.row(y * 48 + x).sum();
      return sum;
    };
    const double shadowed = across(24), open = across(2);
    QVERIFY2(open > 0 && shadowed < 0.2 * open,
             qPrintable(QString("behind the slab %1, beyond it %2").arg(shadowed).arg(open)));
  }

  // Curved surfaces and occluders take part in the bounce (a regression: sphere patches once
  // hid themselves from every other patch at some sizes).
  void interreflectionReachesEverySurface_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("width");
    QTest::addColumn<int>("height");
    for (const char* name :
         {"groove-white", "book", "blocker", "subsurface", "mirror", "lightfield-3x3"})
      QTest::newRow(name) << QString(name) << 24 << 20;
    QTest::newRow("subsurface 310x350") << "subsurface" << 310 << 350;
  }
  void interreflectionReachesEverySurface() {
    QFETCH(QString, scene);
    QFETCH(int, width);
    QFETCH(int, height);
    const auto s = MakeSurfaceScene(scene.toStdString(), Small(width, height));
    QVERIFY2(s->summary().patches > 0, "no inter-reflection");
    QVERIFY(s->summary().form_factor_max > 0.1);
  }

  void oddSizesBuildAndApply_data() {
    QTest::addColumn<QString>("scene");
    QTest::addColumn<int>("width");
    QTest::addColumn<int>("height");
    for (const SceneInfo& s : SceneCatalog())
      for (auto [w, h] : {std::pair{1, 1}, std::pair{7, 5}, std::pair{13, 11}})
        QTest::newRow(QString("%1 %2x%3").arg(s.name.c_str()).arg(w).arg(h).toUtf8())
            << QString::fromStdString(s.name) << w << h;
  }
  void oddSizesBuildAndApply() {
    QFETCH(QString, scene);
    QFETCH(int, width);
    QFETCH(int, height);
    const auto s = MakeScene(scene.toStdString(), Small(width, height));
    QCOMPARE(s->width(), width);
    QCOMPARE(s->height(), height);
    const Image out = s->Apply(Image::Ones(s->rays(), 3));
    QCOMPARE(out.rows(), s->rays());
    QCOMPARE(out.cols(), Image::Index(3));
    QVERIFY(AllFinite(out));
    QVERIFY(out.minCoeff() >= 0);
  }

  void badOptionsAreRefused_data() {
    QTest::addColumn<QString>("field");
    QTest::addColumn<int>("which");
    const char* fields[] = {
        "width",       "height",    "channels",   "psf_sigma_px", "supersampling",
        "max_patches", "asymmetry", "dark_scale", "retro_gain",   "mirror_reflectance"};
    for (int k = 0; k < 10; ++k) QTest::newRow(fields[k]) << QString(fields[k]) << k;
  }
  void badOptionsAreRefused() {
    QFETCH(QString, field);
    QFETCH(int, which);
    SceneOptions o = Small();
    switch (which) {
      case 0:
        o.width = 0;
        break;
      case 1:
        o.height = -3;
        break;
      case 2:
        o.channels = 2;
        break;
      case 3:
        o.psf_sigma_px = std::nan("");
        break;
      case 4:
        o.supersampling = 0;
        break;
      case 5:
        o.max_patches = 1;
        break;
      case 6:
        o.asymmetry = 0.9;
        break;
      case 7:
        o.dark_scale = 0;
        break;
      case 8:
        o.retro_gain = -1;
        break;
      default:
        o.mirror_reflectance = 1.5;
        break;
    }
    try {
      MakeScene("plane", o);
      QFAIL("bad options were accepted");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(std::string(e.what()).find(field.toStdString()) != std::string::npos, e.what());
    }
  }

  void badPatternsAndHugeDenseExportsAreRefused() {
    const auto s = MakeScene("plane", Small());
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, s->Apply(Image::Ones(s->rays() + 1, 1)));
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, s->Apply(Image::Ones(s->rays(), 2)));
    Image nan = Image::Ones(s->rays(), 1);
    nan(3, 0) = std::nan("");
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, s->Apply(nan));
    const auto big = MakeScene("plane", Small(130, 130));
    try {
      ToDense(*big);
      QFAIL("a dense export of 16900 rays was accepted");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(std::string(e.what()).find("16384") != std::string::npos, e.what());
    }
  }
};

SP_TEST_MAIN(TestScenes)
#include "test_scenes.moc"
