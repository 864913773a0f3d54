// The live preview, the validation view, the devices panel, and the main window's session kept
// in QSettings (scene, size, method, tolerance, last tensor file).

#include <QAbstractItemModelTester>
#include <QDockWidget>
#include <QSettings>
#include <QSignalSpy>
#include <QStandardItemModel>

#include "core/io/tensor_file.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/devices/devices_panel.h"
#include "ui/hierarchy/hierarchy_analysis.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/hierarchy/level_bars.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/main_window.h"
#include "ui/preview/histogram_widget.h"
#include "ui/preview/preview_panel.h"
#include "ui/relight/relight_view.h"
#include "ui/validation/validation_view.h"

using namespace sp::ui;
using sp::test::Groove16;

namespace {

int SaturatedPixels(const QImage& image) {
  const QRgb red = SaturationColour().rgb();
  int n = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) n += image.pixel(x, y) == red ? 1 : 0;
  return n;
}

double MeanLuminance(const QImage& image) {
  double sum = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) sum += qGray(image.pixel(x, y));
  return image.isNull() ? 0 : sum / (double(image.width()) * image.height());
}

}  // namespace

class TestViews : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    source_ = AcquisitionSource::Build(Groove16());
    tensor_ = sp::test::SmallTensor();
  }

  void previewRunsLiveAndShowsSaturation() {
    PreviewPanel p;
    p.show();
    p.setSource(source_);
    p.setHdr(false);  // single exposures at the chosen exposure and gain
    p.setExposure(1000);
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= 2, 10000);
    // A long exposure saturates the bright pixels: the histogram piles up at the top.
    p.setExposure(500000);
    const int shown = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= shown + 3, 10000);
    const auto& bins = p.histogram()->bins();
    QVERIFY(!bins.empty());
    QVERIFY(bins[0].back() > 0);
    // ... and the overlay marks them in the saturation colour; a short exposure marks none.
    QVERIFY(SaturatedPixels(p.cameraView()->image()) > 0);
    p.setExposure(20);
    const int shown_short = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= shown_short + 3, 10000);
    QCOMPARE(SaturatedPixels(p.cameraView()->image()), 0);
    // The exposure slider is logarithmic (10 us to 1 s); gain is in dB.
    p.setExposure(3000);
    QVERIFY(std::abs(p.exposure() / 3000 - 1) < 0.03);
    p.setGain(4);
    QVERIFY(std::abs(p.gain() / 4 - 1) < 0.07);
    p.setExposure(1000);
    // A higher gain records more DN at the same exposure.
    const int shown_gain = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= shown_gain + 3, 10000);
    const double mean_gain4 = MeanLuminance(p.cameraView()->image());
    p.setGain(1);
    const int shown_gain1 = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= shown_gain1 + 3, 10000);
    QVERIFY(MeanLuminance(p.cameraView()->image()) < mean_gain4);
    // HDR captures of the same pattern: tone-mapped, nothing saturated at a short exposure.
    p.setHdr(true);
    p.setExposure(20);
    const int before_hdr = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= before_hdr + 2, 10000);
    QVERIFY(p.cameraView()->image().width() == 16);
    QCOMPARE(SaturatedPixels(p.cameraView()->image()), 0);
    QVERIFY(MeanLuminance(p.cameraView()->image()) > 0);
    // Engine mode shows captures instead of the live camera.
    p.setEngineMode(true);
    auto frame = std::make_shared<sp::core::CaptureFrame>();
    frame->width = frame->height = 16;
    frame->pattern = sp::core::Image::Ones(256, 1);
    frame->value = source_->Exact(frame->pattern);
    const int before = p.framesShown();
    p.showCapture(frame);
    QCOMPARE(p.framesShown(), before + 1);
    p.setEngineMode(false);
  }

  void validationComparesWithGroundTruth() {
    ValidationView v;
    v.show();
    QSignalSpy done(&v, &ValidationView::validated);
    v.setSource(source_);
    v.setTensor(tensor_, ViewLayout::Single(16, 16));
    v.setPatternChoice(ValidationView::kBar);
    v.validate();
    QVERIFY(done.wait(30000));
    const ValidationResult* r = v.result();
    QVERIFY(r != nullptr);
    const double err = done.first().at(0).toDouble();
    QCOMPARE(err, r->relative_rms);
    QVERIFY(err > 0 && err < 0.1);
    QVERIFY(std::abs(err - std::sqrt((r->prediction - r->truth).squaredNorm() /
                                     r->truth.squaredNorm())) < 1e-12);
    QVERIFY(r->capture_relative_rms > 0);
    QVERIFY((r->truth - source_->Exact(r->pattern)).cwiseAbs().maxCoeff() == 0);
    // A tensor of another size is refused with a sentence.
    QSignalSpy refused(&v, &ValidationView::validationFailed);
    v.setTensor(sp::test::SmallTensor("plane", 8, 8), ViewLayout::Single(8, 8));
    v.validate();
    QCOMPARE(refused.count(), 1);
    QVERIFY(refused.first().at(0).toString().contains(QStringLiteral("8x8")));
    // So is one of the right size with other channels (a grey rig's tensor against RGB).
    sp::core::SceneOptions grey;
    grey.width = grey.height = 16;
    grey.channels = 1;
    sp::core::VirtualLab lab(sp::core::MakeScene("groove-textured", grey),
                             sp::core::CameraModelOptions{}, 1);
    v.setTensor(sp::core::Acquire(lab, sp::core::AcquisitionOptions{}).tensor,
                ViewLayout::Single(16, 16));
    v.validate();
    QCOMPARE(refused.count(), 2);
    QVERIFY(refused.last().at(0).toString().contains(QStringLiteral("1 channel")));
  }

  void devicesListTheLabCameraAndTheScreens() {
    DevicesPanel d;
    QAbstractItemModelTester tester(d.model(),
                                    QAbstractItemModelTester::FailureReportingMode::QtTest);
    // The tree lists the virtual lab's camera (with its sensor) and projector and every screen.
    auto find = [&](const QString& text, Qt::MatchFlags how) {
      return d.model()->match(d.model()->index(0, 0), Qt::DisplayRole, text, -1,
                              how | Qt::MatchRecursive);
    };
    const QModelIndexList lab = find(QStringLiteral("Virtual lab camera"), Qt::MatchExactly);
    QCOMPARE(lab.size(), 1);
    QVERIFY(d.model()->rowCount(lab.first()) >= 5);
    QCOMPARE(d.model()->itemFromIndex(lab.first())->checkState(), Qt::Checked);
    QCOMPARE(find(QStringLiteral("Virtual lab projector"), Qt::MatchExactly).size(), 1);
    QCOMPARE(find(QStringLiteral("Screen "), Qt::MatchStartsWith).size(),
             int(QGuiApplication::screens().size()));
    QVERIFY(d.cameraCount() >= 1);
    QCOMPARE(d.screenCount(), int(QGuiApplication::screens().size()));
    // The hardware scan finishes; the model is rebuilt and stays consistent.
    QTRY_VERIFY_WITH_TIMEOUT(!d.scanning(), 60000);
    QSignalSpy changed(&d, &DevicesPanel::projectorScreenChanged);
    d.setProjectorScreen(QGuiApplication::primaryScreen()->name());
    QCOMPARE(changed.count(), 1);
    const QModelIndexList screen = find(QStringLiteral("Screen 1"), Qt::MatchStartsWith);
    QCOMPARE(d.model()->itemFromIndex(screen.first())->checkState(), Qt::Checked);
    QCOMPARE(
        d.model()
            ->itemFromIndex(find(QStringLiteral("Virtual lab projector"), Qt::MatchExactly).first())
            ->checkState(),
        Qt::Unchecked);
  }

  void viewsFollowTheRunLevelByLevel() {
    MainWindow w(nullptr);
    w.resize(1400, 900);
    w.show();
    AcquisitionPanel* panel = w.acquisitionPanel();
    QSignalSpy finished(panel, &AcquisitionPanel::runFinished);
    SourceSpec s = Groove16();
    s.width = s.height = 32;
    panel->setSourceSpec(s);
    panel->setMethod(sp::core::Method::kSymmetric);
    panel->setPace(0.01);  // ~20 ms per capture: levels take a while
    // The hierarchy's level count each time its bars are redrawn while the run goes on.
    std::vector<int> live_levels;
    std::vector<std::shared_ptr<const sp::core::HierarchicalTensor>> live_tensors;
    connect(w.hierarchyView(), &HierarchyView::countsShown, this, [&] {
      if (!panel->running()) return;
      live_levels.push_back(w.hierarchyView()->levelBars()->levelCount());
      live_tensors.push_back(w.hierarchyView()->tensor());
    });
    panel->start();
    QVERIFY(finished.wait(240000));
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY(outcome->run.result.complete);
    const int final_levels = int(outcome->run.result.levels.size());
    QVERIFY(final_levels >= 4);
    // At least three distinct, growing level counts arrived before the run ended.
    QVERIFY2(live_levels.size() >= 3, qPrintable(QString::number(live_levels.size())));
    for (size_t k = 1; k < live_levels.size(); ++k) QVERIFY(live_levels[k] >= live_levels[k - 1]);
    QVERIFY(live_levels.back() > live_levels.front());
    // They were partial tensors (unresolved nodes left), and the relighting view had them too.
    QVERIFY(live_tensors.front()->counts().unresolved > 0);
    QVERIFY(live_tensors.front() != outcome->run.result.tensor);
    // At the end every view has the final tensor.
    QCOMPARE(w.hierarchyView()->tensor(), outcome->run.result.tensor);
    QCOMPARE(w.relightView()->tensor(), outcome->run.result.tensor);
    QTRY_VERIFY(w.hierarchyView()->countsUpToDate());
    QCOMPARE(w.hierarchyView()->levelBars()->levelCount(),
             int(CountNodesByLevel(*outcome->run.result.tensor).size()));
  }

  void acquisitionRunsOnTheChosenDevices() {
    // The devices panel lists the hardware layer's virtual camera; checking it chooses it.
    DevicesPanel d;
    QAbstractItemModelTester tester(d.model(),
                                    QAbstractItemModelTester::FailureReportingMode::QtTest);
    QSignalSpy chosen(&d, &DevicesPanel::choiceChanged);
    QTRY_VERIFY_WITH_TIMEOUT(!d.scanning(), 60000);
    const QModelIndexList hits =
        d.model()->match(d.model()->index(0, 0), Qt::UserRole, QStringLiteral("virtual"), -1,
                         Qt::MatchExactly | Qt::MatchRecursive);
    QCOMPARE(hits.size(), 2);  // the hardware layer's virtual camera, and the virtual lab's projector
    QStandardItem* camera = nullptr;
    for (const QModelIndex& i : hits)
      if (i.parent() == d.model()->index(0, 0)) camera = d.model()->itemFromIndex(i);
    QVERIFY(camera != nullptr);
    QVERIFY(d.choice().virtual_lab());
    camera->setCheckState(Qt::Checked);
    QTRY_COMPARE(d.cameraId(), QStringLiteral("virtual"));
    QCOMPARE(chosen.count(), 1);
    QVERIFY(!d.choice().virtual_lab());

    // Start goes through hw::Rig on that camera and its simulated projector (explicitly without
    // the set-up checklist, which tests/ui/test_setup_checklist.cpp covers).
    AcquisitionPanel panel;
    QSignalSpy finished(&panel, &AcquisitionPanel::runFinished);
    QSignalSpy status(&panel, &AcquisitionPanel::statusMessage);
    panel.setDevices(d.choice());
    SourceSpec s = Groove16();
    s.width = s.height = 100;  // larger than the camera's 64 x 64: refused, nothing runs
    panel.setSourceSpec(s);
    panel.startAnyway();
    QVERIFY(!panel.running());
    QVERIFY(!status.isEmpty());
    QVERIFY(
        status.last().at(0).toString().startsWith(QStringLiteral("Cannot start on the devices")));
    s.width = s.height = 64;
    panel.setSourceSpec(s);
    panel.setMaxLevels(3);
    panel.startAnyway();
    QVERIFY(panel.running());
    QCOMPARE(panel.session()->source(), nullptr);
    QVERIFY(finished.wait(240000));
    const auto outcome =
        finished.first().at(0).value<std::shared_ptr<const sp::core::RunOutcome>>();
    QVERIFY2(outcome->error.empty(), outcome->error.c_str());
    const auto& t = outcome->run.result.tensor;
    QVERIFY(t != nullptr);
    QCOMPARE(t->width(), 64);
    QCOMPARE(t->channels(), 1);
    QCOMPARE(int(outcome->run.result.levels.size()), 4);
    QCOMPARE(outcome->run.result.levels[0].relit_error, -1.0);  // no ground truth on a rig
    // What the rig measured is the camera's scene: its floodlit image, within noise.
    sp::core::SceneOptions so;
    so.width = so.height = 64;
    so.channels = 1;
    const sp::core::Image ones = sp::core::Image::Ones(64 * 64, 1);
    const sp::core::Image exact = sp::core::MakeScene("groove-textured", so)->Apply(ones);
    const double rel = (t->Render(ones) - exact).norm() / exact.norm();
    QVERIFY2(rel < 0.05, qPrintable(QString::number(rel)));

    // Validation through the same devices: the floodlit pattern captured by the rig against the
    // tensor's prediction (the root's estimate is the floodlit image itself).
    ValidationView v;
    QSignalSpy validated(&v, &ValidationView::validated);
    QSignalSpy refused(&v, &ValidationView::validationFailed);
    v.setTensor(t, ViewLayout::Single(64, 64));
    v.setPatternChoice(ValidationView::kFloodlit);
    v.validate();  // on the virtual lab, which has no source here: refused
    QCOMPARE(refused.count(), 1);
    v.setDevices(d.choice());
    v.setDevicesInUse(true);  // an acquisition on them: refused
    v.validate();
    QCOMPARE(refused.count(), 2);
    QVERIFY(refused.last().at(0).toString().contains(QStringLiteral("acquiring")));
    v.setDevicesInUse(false);
    v.validate();
    QVERIFY(validated.wait(60000));
    QVERIFY(v.result() != nullptr);
    QVERIFY(v.result()->through_rig);
    QCOMPARE(v.result()->truth.rows(), int64_t(64 * 64));
    QVERIFY2(v.result()->relative_rms > 0 && v.result()->relative_rms < 0.05,
             qPrintable(QString::number(v.result()->relative_rms)));
  }

  void mainWindowKeepsTheSession() {
    const std::string dir = sp::test::ScratchDir("ui_main_window");
    const QString ini = QString::fromStdString(dir + "/settings.ini");
    QFile::remove(ini);
    const QString tensor_path = QString::fromStdString(dir + "/groove16.h5");
    {
      QSettings settings(ini, QSettings::IniFormat);
      MainWindow w(&settings);
      QSignalSpy ready(w.acquisitionPanel(), &AcquisitionPanel::sourceReady);
      SourceSpec s = Groove16();
      s.width = 20;
      s.height = 12;
      s.scene = "groove-white";
      w.acquisitionPanel()->setSourceSpec(s);
      w.acquisitionPanel()->setMethod(sp::core::Method::kDual);
      w.acquisitionPanel()->setTolerance(0.07);
      w.acquisitionPanel()->rebuildSource();
      QVERIFY(ready.wait(30000));
      TensorSession ts;
      ts.tensor = tensor_;
      ts.spec = Groove16();
      ts.spec_known = true;
      ts.method = "symmetric";
      w.setTensorSession(ts);
      QCOMPARE(w.relightView()->tensor(), tensor_);
      QCOMPARE(w.hierarchyView()->tensor(), tensor_);
      QSignalSpy saved(&w, &MainWindow::tensorSaved);
      w.saveTensor(tensor_path);
      QVERIFY(saved.wait(30000));
      w.levelsDock()->hide();
      w.saveSettings();
    }
    QSettings settings(ini, QSettings::IniFormat);
    QVERIFY2(settings.value("session/source").toString().contains(QStringLiteral("\"scene\":\"groove-white\"")),
             qPrintable(settings.value("session/source").toString()));
    QCOMPARE(settings.value("session/method").toString(), QStringLiteral("dual"));
    QCOMPARE(settings.value("session/tensor").toString(), tensor_path);
    MainWindow w(&settings);
    QSignalSpy loaded(&w, &MainWindow::tensorLoaded);
    // The last tensor file is reopened; its sidecar restores the scene it was measured from.
    QVERIFY(loaded.wait(30000));
    QVERIFY(w.session().tensor != nullptr);
    QCOMPARE(w.session().tensor->counts().rank1, tensor_->counts().rank1);
    QCOMPARE(w.acquisitionPanel()->sourceSpec().scene, std::string("groove-textured"));
    QCOMPARE(w.acquisitionPanel()->sourceSpec().width, 16);
    QCOMPARE(w.acquisitionPanel()->runOptions().method.method, sp::core::Method::kDual);
    QCOMPARE(w.acquisitionPanel()->runOptions().method.hierarchical.test.tolerance, 0.07);
    QVERIFY(w.levelsDock()->isHidden());
  }

 private:
  std::shared_ptr<const AcquisitionSource> source_;
  std::shared_ptr<const sp::core::HierarchicalTensor> tensor_;
};

SP_UI_TEST_MAIN(TestViews)
#include "test_views.moc"
