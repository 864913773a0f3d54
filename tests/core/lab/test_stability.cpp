// The stability suite: every stiff, extreme or invalid case meets its criterion, and no NaN or
// Inf ever enters a tensor.

#include "core/lab/stability_suite.h"
#include "tests/test_main.h"

using namespace sp::core;

class TestStability : public QObject {
  Q_OBJECT
 private slots:
  void everyCaseMeetsItsCriterion() {
    const auto outcomes = RunStabilitySuite(sp::test::ScratchDir("stability"));
    QCOMPARE(int(outcomes.size()), 13);
    for (const auto& o : outcomes) {
      qInfo("%-40s %-8s patterns %6lld  error %8.4f (level 0 %8.4f, largest rise %+.4f, dim %8.4f, bright %8.4f)"
            "  range %.3g  finite %d  %s",
            o.name.c_str(), o.refused ? "refused" : "acquired", static_cast<long long>(o.patterns), o.relit_error,
            o.level0_error, o.largest_rise, o.dim_error, o.bright_error, o.dynamic_range, o.tensor_finite ? 1 : 0,
            o.message.c_str());
      QVERIFY2(o.passed, qPrintable(QString::fromStdString(o.name + ": " + o.criterion + "; got: " + o.message)));
      if (!o.refused) QVERIFY2(o.tensor_finite, o.name.c_str());
    }
    const std::string md = StabilityMarkdown(outcomes);
    QVERIFY(md.find("NaN in an input .npy") != std::string::npos);
    QVERIFY(md.find("| NO |") == std::string::npos);
  }
};

SP_TEST_MAIN(TestStability)
#include "test_stability.moc"
