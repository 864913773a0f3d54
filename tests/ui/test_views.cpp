// The live preview, the validation view, the devices panel, and the main window's session kept
// in QSettings (scene, size, method, tolerance, last tensor file).

#include <QDockWidget>
#include <QSettings>
#include <QSignalSpy>

#include "core/io/tensor_file.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/devices/devices_panel.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/main_window.h"
#include "ui/preview/histogram_widget.h"
#include "ui/preview/preview_panel.h"
#include "ui/relight/relight_view.h"
#include "ui/validation/validation_view.h"

using namespace sp::ui;

namespace {

SourceSpec Groove16() {
  SourceSpec s;
  s.scene = "groove-textured";
  s.width = 16;
  s.height = 16;
  return s;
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
    p.setExposure(1000);
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= 2, 10000);
    // A long exposure saturates the bright pixels: the histogram piles up at the top.
    p.setExposure(500000);
    const int shown = p.framesShown();
    QTRY_VERIFY_WITH_TIMEOUT(p.framesShown() >= shown + 3, 10000);
    const auto& bins = p.histogram()->bins();
    QVERIFY(!bins.empty());
    QVERIFY(bins[0].back() > 0);
    // Engine mode shows captures instead of the live camera.
    p.setEngineMode(true);
    auto frame = std::make_shared<CaptureFrame>();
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
  }

  void devicesListTheLabCameraAndTheScreens() {
    DevicesPanel d;
    QVERIFY(d.cameraCount() >= 1);
    QCOMPARE(d.screenCount(), int(QGuiApplication::screens().size()));
    QSignalSpy changed(&d, &DevicesPanel::projectorScreenChanged);
    d.setProjectorScreen(QGuiApplication::primaryScreen()->name());
    QCOMPARE(changed.count(), 1);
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
    QCOMPARE(settings.value("session/scene").toString(), QStringLiteral("groove-white"));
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
