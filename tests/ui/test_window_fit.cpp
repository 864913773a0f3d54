// The main window on real X screens of three sizes (an Xvfb the test starts itself, one screen
// each: 1366x768, 1600x1000, 1920x1080): it opens within the screen's available area, no dock
// overlaps another or the central tabs, no label or button is cut, the acquisition form's Start
// button is in view without scrolling, and all of it still holds after an acquisition (whose
// status text is long) and when the saved geometry is that of a larger screen.

#include <QAbstractButton>
#include <QApplication>
#include <QDockWidget>
#include <QLabel>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QSignalSpy>
#include <QStatusBar>
#include <QTabWidget>
#include <memory>
#include <string>
#include <vector>

#include "tests/hw/hw_test_util.h"
#include "tests/ui/ui_test_main.h"
#include "ui/acquisition/acquisition_panel.h"
#include "ui/main_window.h"

using namespace sp::ui;

namespace {

const std::vector<std::string> kScreens = {"1366x768x24", "1600x1000x24", "1920x1080x24"};

QString Rect(const QRect& r) {
  return QStringLiteral("%1,%2 %3x%4").arg(r.x()).arg(r.y()).arg(r.width()).arg(r.height());
}

// Fresh settings of their own (no saved layout), in the scratch directory.
std::unique_ptr<QSettings> FreshSettings(const QString& name) {
  const QString path =
      QString::fromStdString(sp::test::ScratchDir("window_fit")) + "/" + name + ".ini";
  QFile::remove(path);
  return std::make_unique<QSettings>(path, QSettings::IniFormat);
}

// Shows `w` on `screen` and waits until it is drawn there.
bool ShowOn(MainWindow& w, QScreen* screen) {
  w.setScreen(screen);
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) return false;
  QTest::qWait(200);
  return true;
}

// What is wrong with the window on `screen`, in sentences; empty when nothing is.
QStringList Problems(const MainWindow& w, const QScreen* screen) {
  QStringList problems;
  const QRect available = screen->availableGeometry();
  if (!available.contains(w.frameGeometry()))
    problems << "the window " + Rect(w.frameGeometry()) + " is not within the screen's " +
                    Rect(available);
  // The docks and the central tabs, in window coordinates: none overlaps another.
  std::vector<std::pair<QString, QRect>> parts = {
      {"the central tabs", w.centralWidget()->geometry()}};
  // (A dock behind another's tab is "visible" but moved out of the way: it shows nothing.)
  for (const QDockWidget* d : w.findChildren<QDockWidget*>())
    if (d->isVisible() && !d->isFloating() && !d->visibleRegion().isEmpty())
      parts.emplace_back(d->windowTitle(), d->geometry());
  for (size_t i = 0; i < parts.size(); ++i) {
    if (!w.rect().contains(parts[i].second))
      problems << parts[i].first + " " + Rect(parts[i].second) + " is outside the window";
    for (size_t j = i + 1; j < parts.size(); ++j)
      if (parts[i].second.intersects(parts[j].second))
        problems << parts[i].first + " " + Rect(parts[i].second) + " overlaps " + parts[j].first +
                        " " + Rect(parts[j].second);
  }
  // No label or button narrower than its text needs (the status bar's texts are elided).
  auto cut = [&](const QWidget* x, const QString& text, int needs) {
    if (!x->isVisibleTo(&w) || w.statusBar()->isAncestorOf(x) || x->width() >= needs) return;
    problems << QStringLiteral("'%1' is cut: %2 px of %3").arg(text).arg(x->width()).arg(needs);
  };
  for (const QLabel* l : w.findChildren<QLabel*>())
    if (!l->wordWrap() && !l->text().isEmpty()) cut(l, l->text(), l->minimumSizeHint().width());
  for (const QAbstractButton* b : w.findChildren<QAbstractButton*>())
    if (!b->text().isEmpty()) cut(b, b->text(), b->minimumSizeHint().width());
  // The acquisition form needs no scrolling: its Start button is in view.
  const auto* start = w.findChild<QPushButton*>(QStringLiteral("startButton"));
  const auto* form = qobject_cast<QScrollArea*>(
      w.findChild<QDockWidget*>(QStringLiteral("AcquisitionDock"))->widget());
  if (!start || !form) {
    problems << "no Start button in a scrolled acquisition dock";
  } else {
    const QRect in_view = form->viewport()->rect();
    const QRect button(start->mapTo(form->viewport(), QPoint(0, 0)), start->size());
    if (!in_view.contains(button))
      problems << "the Start button " + Rect(button) + " is out of the form's view " +
                      Rect(in_view);
  }
  return problems;
}

}  // namespace

class TestWindowFit : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() {
    if (!sp::test::X11SkipReason().empty()) SP_SKIP_UNLESS_CI(sp::test::X11SkipReason());
    QCOMPARE(QGuiApplication::platformName(), QStringLiteral("xcb"));
    QCOMPARE(int(QGuiApplication::screens().size()), int(kScreens.size()));
  }

  void opensWithinEveryScreen() {
    for (QScreen* screen : QGuiApplication::screens()) {
      auto settings = FreshSettings(screen->name());
      MainWindow w(settings.get());
      QVERIFY(ShowOn(w, screen));
      const QStringList problems = Problems(w, screen);
      QVERIFY2(problems.isEmpty(),
               qPrintable(Rect(screen->geometry()) + ": " + problems.join("; ")));
    }
  }

  void staysWithinAfterAnAcquisition() {
    QScreen* small = QGuiApplication::screens().at(0);
    auto settings = FreshSettings("acquisition");
    MainWindow w(settings.get());
    QVERIFY(ShowOn(w, small));
    const QRect before = w.frameGeometry();
    QSignalSpy finished(w.acquisitionPanel(), &AcquisitionPanel::runFinished);
    w.acquisitionPanel()->setSourceSpec(sp::test::Groove16());
    w.acquisitionPanel()->start();
    QVERIFY(finished.wait(120000));
    QTest::qWait(300);
    QCOMPARE(w.frameGeometry(), before);
    const QStringList problems = Problems(w, small);
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join("; ")));
  }

  void largerSavedGeometryIsFitted() {
    // A layout saved on the 1920x1080 screen, opened on the 1366x768 one.
    auto settings = FreshSettings("saved");
    {
      MainWindow big(settings.get());
      QVERIFY(ShowOn(big, QGuiApplication::screens().at(2)));
      big.resize(1900, 1060);
      QTest::qWait(100);
      big.saveSettings();
    }
    QScreen* small = QGuiApplication::screens().at(0);
    MainWindow w(settings.get());
    QVERIFY(ShowOn(w, small));
    const QStringList problems = Problems(w, small);
    QVERIFY2(problems.isEmpty(), qPrintable(problems.join("; ")));
  }
};

int main(int argc, char** argv) {
  return sp::test::RunX11Test<QApplication, TestWindowFit>(argc, argv, kScreens);
}

#include "test_window_fit.moc"
