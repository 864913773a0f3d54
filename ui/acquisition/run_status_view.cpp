#include "ui/acquisition/run_status_view.h"

#include <QLabel>
#include <QProgressBar>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "core/eval/acquisition_report.h"
#include "ui/validation/validation_text.h"

namespace sp::ui {

namespace {

QString Clock(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return QStringLiteral("\u2013");
  const int64_t t = static_cast<int64_t>(std::lround(s));
  if (t >= 3600)
    return QString::asprintf("%lld:%02lld:%02lld", static_cast<long long>(t / 3600),
                             static_cast<long long>(t / 60 % 60), static_cast<long long>(t % 60));
  return QString::asprintf("%lld:%02lld", static_cast<long long>(t / 60),
                           static_cast<long long>(t % 60));
}

QString RigTime(double s) {
  if (s < 120) return QString::number(s, 'f', 1) + QStringLiteral(" s");
  if (s < 7200) return QString::number(s / 60, 'f', 1) + QStringLiteral(" min");
  return QString::number(s / 3600, 'f', 2) + QStringLiteral(" h");
}

QLabel* TextLabel(QWidget* parent) {
  auto* label = new QLabel(parent);
  label->setWordWrap(true);
  label->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return label;
}

}  // namespace

RunStatusView::RunStatusView(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setTextVisible(true);
  progress_->setFormat(tr("idle"));
  layout->addWidget(progress_);
  progress_label_ = new QLabel(this);
  progress_label_->setWordWrap(true);
  layout->addWidget(progress_label_);
  session_label_ = TextLabel(this);
  session_label_->setObjectName(QStringLiteral("sessionLabel"));
  session_label_->setToolTip(
      tr("Every capture is written to this session directory as it is taken. If symphoto ends "
         "before the run does, the next start offers to resume it from there (Acquisition \u25b8 Resume "
         "an interrupted acquisition). A finished or cancelled run's session is removed."));
  session_label_->hide();
  layout->addWidget(session_label_);
  fault_label_ = TextLabel(this);
  fault_label_->setObjectName(QStringLiteral("faultLabel"));
  fault_label_->setStyleSheet(QStringLiteral("color: #b35c00; font-weight: bold;"));
  fault_label_->hide();
  layout->addWidget(fault_label_);
  summary_label_ = TextLabel(this);
  layout->addWidget(summary_label_);
  validation_label_ = TextLabel(this);
  validation_label_->setToolTip(
      tr("The error estimated from the validation captures (the worst class of light), a 90% "
         "interval, the error a perfect result would show on these noisy captures, and the true "
         "error where the scene has ground truth; per class in the Validation tab"));
  validation_label_->hide();
  layout->addWidget(validation_label_);
}

void RunStatusView::begin(const QString& description) {
  progress_->setRange(0, 0);  // busy until the first pattern reports
  progress_->setFormat(tr("level 0 \u00b7 floodlit image"));
  progress_label_->setText(tr("Running %1").arg(description));
  summary_label_->clear();
  validation_label_->clear();
  validation_label_->hide();
  fault_label_->clear();
  fault_label_->hide();
}

void RunStatusView::showProgress(const core::RunProgress& p, bool holding) {
  if (p.validating) {
    progress_->setRange(0, static_cast<int>(std::max<int64_t>(1, p.level_patterns)));
    progress_->setValue(static_cast<int>(p.pattern));
    progress_->setFormat(tr("validation \u00b7 capture %1 / %2 \u00b7 ETA %3")
                             .arg(p.pattern)
                             .arg(p.level_patterns)
                             .arg(Clock(p.eta_s)));
  } else if (p.level_patterns > 0) {
    progress_->setRange(0, static_cast<int>(std::min<int64_t>(p.level_patterns, 1 << 30)));
    progress_->setValue(static_cast<int>(std::min<int64_t>(p.pattern, 1 << 30)));
    progress_->setFormat(tr("level %1 \u00b7 pattern %2 / %3 \u00b7 ETA %4")
                             .arg(p.level)
                             .arg(p.pattern)
                             .arg(p.level_patterns)
                             .arg(Clock(p.eta_s)));
  }
  if (holding) return;
  if (p.validating)
    progress_label_->setText(
        tr("Validating: capturing patterns the run never used \u00b7 elapsed %1 \u00b7 rig "
           "time %2")
            .arg(Clock(p.elapsed_s))
            .arg(RigTime(p.simulated_s)));
  else
    progress_label_->setText(
        tr("ETA of the level %1 \u00b7 elapsed %2 \u00b7 %3 patterns \u00b7 rig time %4")
            .arg(Clock(p.eta_s))
            .arg(Clock(p.elapsed_s))
            .arg(p.patterns_so_far)
            .arg(RigTime(p.simulated_s)));
}

void RunStatusView::showPaused(bool paused) {
  if (paused) progress_label_->setText(tr("Paused between patterns"));
}

QString RunStatusView::showFinished(const core::RunOutcome& o, const QString& counts) {
  progress_->setRange(0, 1);
  progress_->setValue(o.error.empty() && !o.cancelled ? 1 : 0);
  progress_->setFormat(!o.error.empty() ? tr("failed")
                       : o.cancelled    ? tr("cancelled")
                                        : tr("done"));
  QString text;
  if (!o.error.empty()) {
    text = tr("The acquisition failed: %1").arg(QString::fromStdString(o.error));
  } else {
    text = QString::fromStdString(core::SummaryLine(o.run.result));
    if (o.cancelled && !o.cancelled_waiting.empty())
      text = tr("Cancelled while waiting for a device: %1. The captures of this run are not kept.")
                 .arg(QString::fromStdString(o.cancelled_waiting));
    else if (o.cancelled)
      text = o.run.result.tensor
                 ? tr("Cancelled; kept the progressive result of the last level: %1").arg(text)
                 : tr("Cancelled; this method keeps no partial result.");
    text += tr(" \u00b7 wall %1").arg(Clock(o.wall_s));
    if (o.run.result.suspect)
      text += tr(". SUSPECT TENSOR: %1").arg(QString::fromStdString(o.run.result.suspect_reason));
  }
  summary_label_->setText(text);
  const QString validation = ValidationSummary(o);
  validation_label_->setText(validation);
  validation_label_->setVisible(!validation.isEmpty());
  if (!validation.isEmpty()) text += QStringLiteral(" \u00b7 ") + validation;
  fault_label_->clear();
  fault_label_->hide();
  progress_label_->setText(counts);
  return text;
}

QString RunStatusView::showDeviceFault(core::FaultEvent event, const core::FaultStatus& s,
                                       const core::FaultToleranceOptions& options) {
  const QString device = QString::fromStdString(s.device);
  const QString what = QString::fromStdString(s.message);
  switch (event) {
    case core::FaultEvent::kPaused:
    case core::FaultEvent::kStillWaiting: {
      const QString where =
          s.capture >= 0 ? tr("Paused at capture %1: ").arg(s.capture + 1) : tr("Paused: ");
      const QString limit = options.give_up_after_s >= 0
                                ? tr(" for up to %1 s").arg(options.give_up_after_s)
                                : QString();
      QString text = where + what + QLatin1Char('\n') +
                     tr("Waiting for the %1 to come back, retrying every %2 s%3. Resume tries "
                        "again now; Cancel ends the run.")
                         .arg(device)
                         .arg(options.retry_interval_ms / 1000.0)
                         .arg(limit);
      if (event == core::FaultEvent::kStillWaiting)
        text += QLatin1Char(' ') + tr("Waited %1 s, %2 attempt(s).")
                                       .arg(s.waited_s, 0, 'f', 0)
                                       .arg(s.attempts);
      fault_label_->setText(text);
      fault_label_->show();
      progress_->setFormat(tr("paused: waiting for the %1").arg(device));
      progress_label_->setText(tr("Paused by a device fault"));
      return event == core::FaultEvent::kPaused ? where + what : QString();
    }
    case core::FaultEvent::kResumed:
      return endFault(
          tr("The %1 is back after %2 s; continuing.").arg(device).arg(s.waited_s, 0, 'f', 1));
    case core::FaultEvent::kGaveUp:
    case core::FaultEvent::kCancelled:
      return endFault(QString());
  }
  return QString();
}

QString RunStatusView::endFault(const QString& text) {
  fault_label_->clear();
  fault_label_->hide();
  if (!text.isEmpty()) progress_label_->setText(text);
  return text;
}

QString RunStatusView::showStorageFault(core::FaultEvent event, const core::StorageStatus& s) {
  switch (event) {
    case core::FaultEvent::kPaused:
    case core::FaultEvent::kStillWaiting: {
      const QString text =
          tr("Paused at capture %1: %2\nThe frame is kept in memory and stored as soon as the "
             "session directory takes it again (free some space, or make it writable); it is "
             "tried every second. Cancel ends the run; the frames stored so far stay.")
              .arg(s.capture + 1)
              .arg(QString::fromStdString(s.message));
      fault_label_->setText(text);
      fault_label_->show();
      progress_->setFormat(tr("paused: the session directory refuses frames"));
      progress_label_->setText(tr("Paused by the session directory"));
      return event == core::FaultEvent::kPaused ? QString::fromStdString(s.message) : QString();
    }
    case core::FaultEvent::kResumed:
      return endFault(tr("The session directory takes frames again after %1 s; continuing.")
                          .arg(s.waited_s, 0, 'f', 1));
    case core::FaultEvent::kGaveUp:
    case core::FaultEvent::kCancelled:
      return endFault(QString());
  }
  return QString();
}

void RunStatusView::setSessionText(const QString& text) {
  session_label_->setText(text);
  session_label_->setVisible(!text.isEmpty());
}

QString RunStatusView::sessionText() const {
  return session_label_->isHidden() ? QString() : session_label_->text();
}

void RunStatusView::setSummary(const QString& text) { summary_label_->setText(text); }

QString RunStatusView::faultText() const {
  return fault_label_->isHidden() ? QString() : fault_label_->text();
}

QString RunStatusView::validationText() const {
  return validation_label_->isHidden() ? QString() : validation_label_->text();
}

}  // namespace sp::ui
