#include "ui/validation/validation_text.h"

#include <QCoreApplication>
#include <cmath>

namespace sp::ui {

namespace {

QString Tr(const char* text) { return QCoreApplication::translate("sp::ui::Validation", text); }

}  // namespace

QString PercentText(double relative) {
  if (!(relative >= 0)) return QStringLiteral("\u2013");
  return QString::number(100 * relative, 'f', 2) + QStringLiteral(" %");
}

QString LightClassLabel(core::LightClass c) {
  switch (c) {
    case core::LightClass::kPoint:
      return Tr("point");
    case core::LightClass::kLine:
      return Tr("line");
    case core::LightClass::kEdge:
      return Tr("edge");
    case core::LightClass::kBlock2:
      return Tr("2\u00d72 blocks");
    case core::LightClass::kBlock4:
      return Tr("4\u00d74 blocks");
    case core::LightClass::kBlock8:
      return Tr("8\u00d78 blocks");
    case core::LightClass::kBlock16:
      return Tr("16\u00d716 blocks");
    case core::LightClass::kSmooth:
      return Tr("smooth");
    case core::LightClass::kFloodlit:
      return Tr("floodlit");
  }
  return QString::fromLatin1(core::LightClassName(c));
}

QString ValidationSummary(const core::RunOutcome& o) {
  if (!o.error.empty() || o.cancelled) return {};
  if (!o.validation_error.empty())
    return Tr("Validation failed: %1. The acquisition's result is kept.")
        .arg(QString::fromStdString(o.validation_error));
  const int64_t taken = int64_t(o.validation_samples.size()) + o.validation_samples_dropped;
  if (o.validation_cancelled)
    return Tr("Validation cancelled after %1 captures; the acquisition's result is kept.")
        .arg(taken);
  const core::ValidationReport& v = o.validation;
  if (v.captures == 0) return {};
  if (!v.valid())
    return Tr("Validation: %1 captures (%2 s), none with light above the noise: no estimate.")
        .arg(v.captures)
        .arg(v.capture_s, 0, 'f', 1);
  QString text = Tr("Validation: estimated error %1 [%2, %3], noise floor %4, %5 captures (%6 s)")
                     .arg(PercentText(v.estimate), PercentText(v.low), PercentText(v.high),
                          PercentText(v.noise_floor))
                     .arg(v.captures)
                     .arg(v.capture_s, 0, 'f', 1);
  if (v.truth >= 0) text += Tr(", true %1").arg(PercentText(v.truth));
  if (v.noise_ratio >= 0)
    text += Tr("; a repeated capture differs by %1 times the claimed noise")
                .arg(std::sqrt(v.noise_ratio), 0, 'f', 2);
  if (v.suspect)
    text += Tr(". SUSPECT TENSOR: %1").arg(QString::fromStdString(v.suspect_reason));
  return text;
}

}  // namespace sp::ui
