// Bad input through the GUI: File > Open of a truncated tensor or of a good one beside a
// sidecar that is not JSON, "Use calibration…" of a calibration with a misspelt field, and
// "Load image…" of a PNG cut in half. Each opens a warning box (offscreen: found among the
// window's children) that names the file and the fault, and what was in use before stays:
// the tensor in every view, the calibration of the devices, the painted pattern.

#include <QFile>
#include <QMessageBox>
#include <QRandomGenerator>
#include <QSignalSpy>
#include <QLabel>
#include <QStatusBar>
#include <QTimer>

#include "core/calib/calibration_file.h"
#include "core/calib/calibration_session.h"
#include "core/io/tensor_file.h"
#include "core/calib/mirror_rig.h"
#include "tests/ui/ui_test_main.h"
#include "ui/common/file_warning.h"
#include "ui/devices/devices_panel.h"
#include "ui/hierarchy/hierarchy_view.h"
#include "ui/main_window.h"
#include "ui/relight/relight_view.h"

using namespace sp::ui;

namespace {

QString Dir() { return QString::fromStdString(sp::test::ScratchDir("ui_bad_input")); }

QByteArray Read(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

bool Put(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  return f.open(QIODevice::WriteOnly | QIODevice::Truncate) && f.write(bytes) == bytes.size();
}

// The warning boxes open over `w`'s window, newest last.
QList<QMessageBox*> Warnings(QWidget* w) {
  return w->window()->findChildren<QMessageBox*>(QString::fromLatin1(kFileWarningName));
}

// Checks the one warning box over `w`: a visible warning whose text has every one of `parts`;
// then closes it (it deletes itself).
QString CheckAndCloseWarning(QWidget* w, const QStringList& parts) {
  const QList<QMessageBox*> boxes = Warnings(w);
  if (boxes.size() != 1) return QString("%1 warning boxes").arg(boxes.size());
  QMessageBox* box = boxes.front();
  const QString text = box->text();
  qInfo("%s: %s", qPrintable(box->windowTitle()), qPrintable(text));
  if (box->icon() != QMessageBox::Warning) return "not a warning: " + text;
  if (!box->isVisible()) return "not shown: " + text;
  for (const QString& p : parts)
    if (!text.contains(p)) return "the box does not say \"" + p + "\": " + text;
  box->close();
  QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
  return Warnings(w).isEmpty() ? QString() : "the box stayed after closing";
}

// A calibration of the virtual lab's mirror-array rig, small (36 x 36 rays), written to `path`.
void WriteSmallCalibration(const QString& path) {
  sp::core::MirrorRig rig(sp::core::MakeMirrorArrayTarget(36, 36, 3), sp::core::MirrorRigOptions{});
  sp::core::CalibrationOptions o;
  o.ray_width = o.ray_height = 36;
  sp::core::CalibrationSession s(rig, o);
  QVERIFY(s.RunAll());
  sp::core::WriteCalibration(path.toStdString(), s.Build());
}

}  // namespace

class TestBadInput : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    tensor_ = sp::test::SmallTensor();
    QVERIFY(tensor_);
  }

  // A suspect tensor (its file says why): opening it says so in the status bar and the window's
  // tensor line, and saving it again keeps the note.
  void suspectTensorSaysSo() {
    const QString path = Dir() + "/suspect.h5", again = Dir() + "/suspect-again.h5";
    const std::string reason = "the validation's noise check found the claimed noise 100x too large";
    sp::core::WriteTensorFile(path.toStdString(), *tensor_, reason);
    QFile::remove(path + ".session.json");
    MainWindow w(nullptr);
    w.show();
    QSignalSpy loaded(&w, &MainWindow::tensorLoaded);
    QSignalSpy saved(&w, &MainWindow::tensorSaved);
    w.openTensor(path);
    QVERIFY(loaded.wait(30000));
    QCOMPARE(w.session().suspect, reason);
    QVERIFY2(w.statusBar()->currentMessage().contains("SUSPECT tensor: " + QString::fromStdString(reason)),
             qPrintable(w.statusBar()->currentMessage()));
    bool marked = false;
    for (const QLabel* label : w.findChildren<QLabel*>())
      marked = marked || (label->text().contains("SUSPECT") && label->toolTip().contains(QString::fromStdString(reason)));
    QVERIFY(marked);
    w.saveTensor(again);
    QVERIFY(saved.wait(30000));
    QCOMPARE(sp::core::ReadTensorFile(again.toStdString()).suspect(), reason);
  }

  // A truncated HDF5 tensor, then a good tensor whose sidecar is not JSON: the box names the
  // file and the fault, and the tensor opened before stays in the views.
  void damagedTensorKeepsTheTensor() {
    const QString good = Dir() + "/good.h5", cut = Dir() + "/truncated.h5", with_sidecar = Dir() + "/sidecar.h5";
    sp::core::WriteTensorFile(good.toStdString(), *tensor_);
    QFile::remove(good + ".session.json");
    const QByteArray bytes = Read(good);
    QVERIFY(bytes.size() > 1000);
    QVERIFY(Put(cut, bytes.left(bytes.size() / 2)));
    QVERIFY(Put(with_sidecar, bytes));
    QVERIFY(Put(with_sidecar + ".session.json", "{\"format\": \"symphoto-session\", \"width\": 16,"));

    MainWindow w(nullptr);
    w.show();
    QSignalSpy loaded(&w, &MainWindow::tensorLoaded);
    QSignalSpy failed(&w, &MainWindow::tensorFailed);
    w.openTensor(good);
    QVERIFY(loaded.wait(30000));
    const auto before = w.session().tensor;
    QVERIFY(before);
    QVERIFY(Warnings(&w).isEmpty());

    w.openTensor(cut);
    QVERIFY(failed.wait(30000));
    QString bad = CheckAndCloseWarning(&w, {cut, "The tensor shown before (" + good + ") is kept"});
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QCOMPARE(w.session().tensor, before);
    QCOMPARE(w.session().file, good.toStdString());
    QCOMPARE(w.relightView()->tensor(), before);
    QCOMPARE(w.hierarchyView()->tensor(), before);

    w.openTensor(with_sidecar);
    QVERIFY(failed.wait(30000));
    bad = CheckAndCloseWarning(&w, {with_sidecar + ".session.json", "is not JSON", good});
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QCOMPARE(w.session().tensor, before);
    QCOMPARE(w.relightView()->tensor(), before);
    QCOMPARE(loaded.count(), 1);

    // A field of the wrong type is a damaged sidecar too.
    QVERIFY(Put(with_sidecar + ".session.json", "{\"format\": \"symphoto-session\", \"width\": \"16\"}"));
    w.openTensor(with_sidecar);
    QVERIFY(failed.wait(30000));
    bad = CheckAndCloseWarning(&w, {with_sidecar + ".session.json", "\"width\" that is not a whole number"});
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QCOMPARE(w.session().tensor, before);

    // Without the damaged sidecar the same tensor opens, and so it does with a good one (a
    // seed >= 2^63 is written as a negative number).
    QFile::remove(with_sidecar + ".session.json");
    w.openTensor(with_sidecar);
    QVERIFY(loaded.wait(30000));
    QVERIFY(w.session().tensor != before);
    QCOMPARE(w.session().file, with_sidecar.toStdString());
    QVERIFY(Put(with_sidecar + ".session.json",
                "{\"format\": \"symphoto-session\", \"version\": 1, \"source\": \"scene\", \"scene\": "
                "\"groove-textured\", \"npy\": \"\", \"width\": 16, \"height\": 16, \"channels\": 3, "
                "\"seed\": -2, \"method\": \"symmetric\"}"));
    w.openTensor(with_sidecar);
    QVERIFY(loaded.wait(30000));
    QVERIFY(w.session().spec_known);
    QCOMPARE(w.session().method, std::string("symmetric"));
    QVERIFY(Warnings(&w).isEmpty());
  }

  // A calibration whose response lacks "gamma" (misspelt): the box names it and the field, and
  // the devices keep the calibration chosen before.
  void damagedCalibrationKeepsTheCalibration() {
    const QString good = Dir() + "/calib.json", wrong = Dir() + "/wrong.json";
    WriteSmallCalibration(good);
    QVERIFY(QFile::exists(good));
    QByteArray text = Read(good);
    const int at = text.indexOf("\"gamma\"");
    QVERIFY(at >= 0);
    text.replace(at, 7, "\"gamme\"");
    QVERIFY(Put(wrong, text));

    DevicesPanel panel;
    panel.show();
    QVERIFY(panel.useCalibration(good));
    QCOMPARE(panel.calibration(), good);
    QVERIFY(Warnings(&panel).isEmpty());
    QSignalSpy changed(&panel, &DevicesPanel::choiceChanged);
    QVERIFY(!panel.useCalibration(wrong));
    const QString bad = CheckAndCloseWarning(
        &panel, {wrong, "response.gamma", "Acquisitions on the devices keep the calibration " + good});
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QCOMPARE(panel.calibration(), good);
    QCOMPARE(panel.choice().calibration, good);
    QCOMPARE(changed.count(), 0);

    // Uncalibrated before: it stays uncalibrated, and the box says so.
    panel.setCalibration(QString());
    QVERIFY(!panel.useCalibration(wrong));
    const QString bad2 = CheckAndCloseWarning(&panel, {wrong, "stay uncalibrated"});
    QVERIFY2(bad2.isEmpty(), qPrintable(bad2));
    QVERIFY(panel.calibration().isEmpty());
  }

  // A PNG cut in half: the box names it and the reader's fault; the painted pattern stays.
  void unreadablePatternKeepsThePattern() {
    const QString good = Dir() + "/pattern.png", cut = Dir() + "/cut.png";
    QImage img(64, 64, QImage::Format_RGB32);
    QRandomGenerator rng(sp::test::kSeed);
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) img.setPixel(x, y, qRgb(rng.bounded(256), x * 4, y * 4));
    QVERIFY(img.save(good));
    const QByteArray bytes = Read(good);
    QVERIFY(Put(cut, bytes.left(bytes.size() / 2)));

    RelightView view;
    view.resize(900, 600);
    view.show();
    view.setTensor(tensor_, ViewLayout::Single(16, 16));
    QVERIFY(view.openPattern(good));
    QTRY_VERIFY(view.upToDate());
    const sp::core::Image before = view.lightPattern().image();
    QVERIFY(before.maxCoeff() > 0.1);
    QVERIFY(Warnings(&view).isEmpty());

    QVERIFY(!view.openPattern(cut));
    const QString bad = CheckAndCloseWarning(&view, {cut, "The pattern painted before is kept"});
    QVERIFY2(bad.isEmpty(), qPrintable(bad));
    QVERIFY(view.lightPattern().image() == before);
    QTRY_VERIFY(view.upToDate());
    QCOMPARE(view.tensor(), tensor_);

    // A file that is not there: the same box, naming it.
    QVERIFY(!view.openPattern(Dir() + "/none.png"));
    const QString bad2 = CheckAndCloseWarning(&view, {Dir() + "/none.png"});
    QVERIFY2(bad2.isEmpty(), qPrintable(bad2));
    QVERIFY(view.lightPattern().image() == before);
  }

 private:
  std::shared_ptr<const sp::core::HierarchicalTensor> tensor_;
};

SP_UI_TEST_MAIN(TestBadInput)
#include "test_bad_input.moc"
