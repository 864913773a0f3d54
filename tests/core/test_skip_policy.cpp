// The suite's skip policy, on itself: a missing prerequisite skips (and CTest reports the skip
// as skipped), except under CI=true, where ./symphoto has installed every prerequisite and the
// same skip fails.

#include <QProcess>
#include <memory>

#include "tests/test_main.h"

class TestSkipPolicy : public QObject {
  Q_OBJECT

  // This executable again, running only the probe, with CI set as given (empty: unset).
  static QProcess* RunProbe(const QString& ci) {
    auto* p = new QProcess;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("SP_SKIP_PROBE", "1");
    if (ci.isEmpty()) env.remove("CI");
    else env.insert("CI", ci);
    p->setProcessEnvironment(env);
    p->setProcessChannelMode(QProcess::MergedChannels);
    p->start(QCoreApplication::applicationFilePath(), {"probe"});
    p->waitForFinished(60000);
    return p;
  }

 private slots:
  void probe() {
    if (!qEnvironmentVariableIsSet("SP_SKIP_PROBE")) return;  // only when run by the tests below
    SP_SKIP_UNLESS_CI(std::string("the probe's prerequisite"));
  }

  void skipsOutsideCi() {
    std::unique_ptr<QProcess> p(RunProbe({}));
    const QString out = QString::fromLocal8Bit(p->readAll());
    QCOMPARE(p->exitCode(), 0);
    // The line CTest's SKIP_REGULAR_EXPRESSION ("SKIP   : ") matches.
    QVERIFY2(out.contains("SKIP   : TestSkipPolicy::probe() the probe's prerequisite"), qPrintable(out));
  }

  void failsUnderCi() {
    for (const char* ci : {"true", "1"}) {
      std::unique_ptr<QProcess> p(RunProbe(ci));
      const QString out = QString::fromLocal8Bit(p->readAll());
      QVERIFY2(p->exitCode() != 0, qPrintable(out));
      QVERIFY2(out.contains("prerequisite missing under CI: the probe's prerequisite"), qPrintable(out));
      QVERIFY2(!out.contains("SKIP   :"), qPrintable(out));
    }
  }
};

SP_TEST_MAIN(TestSkipPolicy)
#include "test_skip_policy.moc"
