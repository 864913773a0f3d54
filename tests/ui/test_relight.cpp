// Relighting: a brush stroke changes the relit image exactly as a full Render of the painted
// pattern would; undo restores it; deltas merge; stale frames are dropped; the dual image;
// 3 x 3 tiles; the eraser, a loaded image, the display exposure; export.

#include <QFileInfo>
#include <QSignalSpy>

#include "core/io/image_file.h"
#include "tests/ui/ui_test_main.h"
#include "ui/image/image_view.h"
#include "ui/relight/light_pattern.h"
#include "ui/relight/relight_renderer.h"
#include "ui/relight/relight_view.h"

using namespace sp::ui;
using sp::core::Image;

namespace {

// Largest difference relative to the image's largest value.
double RelativeMaxDiff(const Image& a, const Image& b) {
  const double scale = std::max(1e-300, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace

class TestRelight : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { tensor_ = sp::test::SmallTensor(); }

  void strokeDeltasSumToTheChange() {
    LightPattern p(16, 16);
    Brush b;
    b.radius_px = 3;
    p.SetBrush(b);
    const Image before = p.image();
    p.BeginStroke();
    PatternDelta total = p.StrokeTo(3, 3);
    total = MergeDeltas(total, p.StrokeTo(12, 9));
    p.EndStroke();
    QVERIFY(!total.empty());
    const Image change = total.Expand(16, 16);
    QVERIFY((before + change - p.image()).cwiseAbs().maxCoeff() < 1e-12);
    QVERIFY(p.image().maxCoeff() <= 1.0 && p.image().minCoeff() >= 0.0);
    // Clipped to a tile, nothing outside it changes.
    LightPattern q(16, 16);
    q.SetBrush(b);
    q.SetClip({8, 8, 8, 8});
    q.Dab(8, 8);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        if (x < 8 || y < 8) QCOMPARE(q.image().row(y * 16 + x).sum(), 0.0);
    QVERIFY(q.image().sum() > 0);
    // Undo and redo walk whole strokes.
    const PatternDelta u = p.Undo();
    QVERIFY((p.image() - before).cwiseAbs().maxCoeff() < 1e-15);
    QVERIFY(!u.empty());
    p.Redo();
    QVERIFY((p.image() - (before + change)).cwiseAbs().maxCoeff() < 1e-12);
  }

  void rendererMatchesAFullRender() {
    std::vector<RelitFrame> frames;
    std::mutex m;
    RelightRenderer r([&](const RelitFrame& f) {
      std::lock_guard<std::mutex> lock(m);
      frames.push_back(f);
    });
    LightPattern p(16, 16);
    r.SetTensor(tensor_, p.image());
    r.WaitIdle();  // the full render first, so the stroke is incremental
    Brush b;
    b.radius_px = 2.5;
    b.rgb[1] = 0.5;
    p.SetBrush(b);
    p.BeginStroke();
    for (int k = 0; k < 30; ++k) r.SubmitDelta(p.StrokeTo(2 + 0.4 * k, 3 + 0.3 * k));
    p.EndStroke();
    r.WaitIdle();
    std::lock_guard<std::mutex> lock(m);
    QVERIFY(!frames.empty());
    const RelitFrame& last = frames.back();
    QCOMPARE(last.generation, r.latest());
    QVERIFY(last.incremental);
    QVERIFY(RelativeMaxDiff(*last.image, tensor_->Render(p.image())) < 1e-9);
    // Generations only grow; merged deltas mean fewer frames than submissions is allowed.
    for (size_t k = 1; k < frames.size(); ++k)
      QVERIFY(frames[k].generation > frames[k - 1].generation);
    QVERIFY(frames.size() <= 31);
    // Submissions that queue up while the worker is busy are folded into one update.
    int merged = 0;
    for (const RelitFrame& f : frames) merged += f.merged;
    QCOMPARE(merged, 31);
  }

  void viewStrokeEqualsFullRenderAndUndoRestores() {
    RelightView view;
    view.resize(900, 500);
    view.show();
    QSignalSpy updated(&view, &RelightView::relitUpdated);
    QSignalSpy changed(&view, &RelightView::patternChanged);
    view.setTensor(tensor_, ViewLayout::Single(16, 16));
    QTRY_VERIFY(view.upToDate() && view.relitImage());
    const Image initial_pattern = view.lightPattern().image();
    const Image initial = *view.relitImage();
    QVERIFY(RelativeMaxDiff(initial, tensor_->Render(initial_pattern)) < 1e-12);

    // A stroke through the public stroke calls (what the canvas's mouse handlers call).
    Brush b = view.brush();
    b.radius_px = 3;
    b.rgb[0] = 1;
    b.rgb[1] = 0.6;
    b.rgb[2] = 0.2;
    view.setBrush(b);
    view.beginStroke({4, 4});
    for (int k = 1; k <= 10; ++k) view.continueStroke({4.0 + k, 4 + 0.7 * k});
    view.endStroke();
    QTRY_VERIFY(view.upToDate());
    QVERIFY(view.lastFrame().incremental);
    const Image painted = view.lightPattern().image();
    QVERIFY((painted - initial_pattern).cwiseAbs().maxCoeff() > 0.1);
    QVERIFY(RelativeMaxDiff(*view.relitImage(), tensor_->Render(painted)) < 1e-9);
    QVERIFY((*view.relitImage() - initial).cwiseAbs().maxCoeff() > 0);
    QVERIFY(changed.count() >= 2);

    // A stroke with the mouse on the canvas.
    ImageView* canvas = view.canvas();
    const QTransform t = canvas->imageToWidget();
    const QPoint a = t.map(QPointF(12.5, 3.5)).toPoint(), c = t.map(QPointF(12.5, 12.5)).toPoint();
    QTest::mousePress(canvas, Qt::LeftButton, Qt::NoModifier, a);
    for (int k = 1; k <= 6; ++k) {
      QMouseEvent move(QEvent::MouseMove, QPointF(a + (c - a) * k / 6),
                       canvas->mapToGlobal(QPointF(a + (c - a) * k / 6)), Qt::NoButton,
                       Qt::LeftButton, Qt::NoModifier);
      QApplication::sendEvent(canvas, &move);
    }
    QTest::mouseRelease(canvas, Qt::LeftButton, Qt::NoModifier, c);
    QTRY_VERIFY(view.upToDate());
    const Image mouse_painted = view.lightPattern().image();
    QVERIFY((mouse_painted - painted).cwiseAbs().maxCoeff() > 0.1);
    QVERIFY(RelativeMaxDiff(*view.relitImage(), tensor_->Render(mouse_painted)) < 1e-9);

    // Undo both strokes: the pattern and the relit image are as before.
    view.undo();
    QTRY_VERIFY(view.upToDate());
    QVERIFY((view.lightPattern().image() - painted).cwiseAbs().maxCoeff() < 1e-12);
    view.undo();
    QTRY_VERIFY(view.upToDate());
    QVERIFY((view.lightPattern().image() - initial_pattern).cwiseAbs().maxCoeff() < 1e-12);
    QVERIFY(RelativeMaxDiff(*view.relitImage(), initial) < 1e-9);
    view.redo();
    QTRY_VERIFY(view.upToDate());
    QVERIFY(RelativeMaxDiff(*view.relitImage(), tensor_->Render(painted)) < 1e-9);

    // The dual image, from the same storage.
    view.setDual(true);
    QTRY_VERIFY(view.upToDate() && view.lastFrame().dual);
    QVERIFY(RelativeMaxDiff(*view.relitImage(),
                            tensor_->RenderTranspose(view.lightPattern().image())) < 1e-9);
    view.setDual(false);
    QTRY_VERIFY(view.upToDate() && !view.lastFrame().dual);

    // Export: EXR (linear, the relit values) and PNG.
    const std::string dir = sp::test::ScratchDir("ui_relight");
    QString error;
    QVERIFY2(view.exportExr(QString::fromStdString(dir + "/relit.exr"), &error), qPrintable(error));
    QVERIFY2(view.exportPng(QString::fromStdString(dir + "/relit.png"), &error), qPrintable(error));
    const sp::core::ImageFile exr = sp::core::ReadImageFile(dir + "/relit.exr");
    QCOMPARE(exr.width, 16);
    QVERIFY(RelativeMaxDiff(exr.pixels, *view.relitImage()) < 1e-6);
    QVERIFY(QFileInfo(QString::fromStdString(dir + "/relit.png")).size() > 0);
    QVERIFY(updated.count() > 0);
  }

  void eraserLoadedImageAndExposure() {
    RelightView view;
    view.resize(900, 500);
    view.show();
    view.setTensor(tensor_, ViewLayout::Single(16, 16));
    QTRY_VERIFY(view.upToDate() && view.relitImage());
    view.clearPattern();
    Brush b = view.brush();
    b.radius_px = 3;
    b.hardness = 1;
    b.rgb[0] = b.rgb[1] = b.rgb[2] = 1;
    b.eraser = false;
    view.setBrush(b);
    view.beginStroke({8, 8});
    view.endStroke();
    QTRY_VERIFY(view.upToDate());
    const int64_t centre = 8 * 16 + 8;
    QVERIFY(view.lightPattern().image().row(centre).minCoeff() > 0.9);
    // The eraser paints black over the same spot; the relit image follows.
    b.eraser = true;
    view.setBrush(b);
    view.beginStroke({8, 8});
    view.endStroke();
    QTRY_VERIFY(view.upToDate());
    QCOMPARE(view.lightPattern().image().cwiseAbs().maxCoeff(), 0.0);
    QCOMPARE(view.relitImage()->cwiseAbs().maxCoeff(), 0.0);
    view.undo();  // the eraser stroke
    QTRY_VERIFY(view.upToDate());
    QVERIFY(view.lightPattern().image().row(centre).minCoeff() > 0.9);

    // An image loaded as the pattern: left half white, right half black, resampled to 16x16.
    const std::string dir = sp::test::ScratchDir("ui_relight_load");
    QImage half(8, 4, QImage::Format_RGB32);
    half.fill(Qt::black);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) half.setPixel(x, y, qRgb(255, 255, 255));
    const QString png = QString::fromStdString(dir + "/half.png");
    QVERIFY(half.save(png));
    QString error;
    QVERIFY2(view.loadPattern(png, &error), qPrintable(error));
    QTRY_VERIFY(view.upToDate());
    const Image& p = view.lightPattern().image();
    QVERIFY(p.row(5 * 16 + 1).minCoeff() > 0.95);
    QVERIFY(p.row(5 * 16 + 14).maxCoeff() < 0.05);
    QVERIFY(RelativeMaxDiff(*view.relitImage(), tensor_->Render(p)) < 1e-9);
    view.undo();  // loading is one undoable step
    QTRY_VERIFY(view.upToDate());
    QVERIFY(view.lightPattern().image().row(5 * 16 + 1).maxCoeff() < 0.05);
    view.redo();
    QTRY_VERIFY(view.upToDate());
    // A file that is not there is refused with a sentence naming it.
    const QString missing = QString::fromStdString(dir + "/missing.png");
    QVERIFY(!view.loadPattern(missing, &error));
    QVERIFY(error.contains(QStringLiteral("missing.png")));

    // The display exposure brightens the PNG (as shown) but not the EXR (linear values).
    auto mean_png = [&](double stops) {
      view.setExposure(stops);
      const QString path = QString::fromStdString(dir + "/shown.png");
      QString e;
      if (!view.exportPng(path, &e)) return -1.0;
      const QImage img(path);
      double sum = 0;
      for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) sum += qGray(img.pixel(x, y));
      return sum / (double(img.width()) * img.height());
    };
    const double dark = mean_png(-2), bright = mean_png(2);
    QVERIFY(dark >= 0 && bright > dark + 10);
    QVERIFY(view.exportExr(QString::fromStdString(dir + "/relit.exr"), &error));
    const sp::core::ImageFile exr = sp::core::ReadImageFile(dir + "/relit.exr");
    QVERIFY(RelativeMaxDiff(exr.pixels, *view.relitImage()) < 1e-6);
  }

  void tilesOfTheLightField() {
    const auto lf = sp::test::SmallTensor("lightfield-3x3", 24, 24);
    RelightView view;
    const ViewLayout layout = ViewLayout::ForScene("lightfield-3x3", 24, 24);
    QCOMPARE(layout.views(), 9);
    view.setTensor(lf, layout);
    QTRY_VERIFY(view.upToDate() && view.relitImage());
    view.clearPattern();
    view.setPaintTile(4);
    const sp::core::Block t = layout.tiles[4];
    Brush b = view.brush();
    b.radius_px = 30;  // larger than the tile: clipped to it
    view.setBrush(b);
    view.beginStroke({t.x + 4.0, t.y + 4.0});
    view.endStroke();
    QTRY_VERIFY(view.upToDate());
    const Image& p = view.lightPattern().image();
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) {
        const bool inside = t.contains(x, y);
        QCOMPARE(p.row(y * 24 + x).sum() > 0, inside);
      }
    QVERIFY(RelativeMaxDiff(*view.relitImage(), lf->Render(p)) < 1e-9);
    view.setViewTile(4);
    QCOMPARE(view.relitDisplay()->image().width(), t.w);
    QCOMPARE(view.relitDisplay()->image().height(), t.h);
  }

 private:
  std::shared_ptr<const sp::core::HierarchicalTensor> tensor_;
};

SP_UI_TEST_MAIN(TestRelight)
#include "test_relight.moc"
