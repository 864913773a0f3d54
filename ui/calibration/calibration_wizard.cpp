#include "ui/calibration/calibration_wizard.h"

#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPointer>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <exception>
#include <functional>

#include "core/calib/calibration_file.h"
#include "ui/calibration/device_setup_dialog.h"
#include "ui/calibration/photon_transfer_chart.h"
#include "ui/devices/rig_measurement.h"
#include "ui/image/image_view.h"
#include "ui/image/tone_map.h"

namespace sp::ui {

namespace {

using core::CalibrationStep;

const char* kWhat[core::kCalibrationSteps] = {
    "Place the white calibration target so that it fills every mirror. The camera is exposed with "
    "the projector off (dark level), showing black (its light leak) and showing white (exposure "
    "set to put white at 60% of the range); the lit regions are the views.",
    "Photon transfer (EMVA 1288): two frames of white and two with the projector off at a series "
    "of exposures, from far below the exposure step's to past saturation. The temporal variance "
    "against the signal is a line while no pixel clips: its slope is the camera's gain, the dark "
    "frames' variance its read noise. Every capture's noise is then computed from this camera's "
    "own figures. Keep the scene and the light still while it runs.",
    "Dots are projected one view at a time and located in the camera image; their offset from "
    "where a coaxial rig puts them is the misalignment. Adjust the camera or the beam splitter "
    "and redo until it passes.",
    "Gray-code stripes and their inverses are projected in each view; every camera pixel decodes "
    "its projector pixel, each bit decided from the pixel's direct and global light (Moreno and "
    "Taubin), so inter-reflection does not flip bits.",
    "Each view's outline is fitted to its region's edges at sub-pixel precision, and its camera-"
    "to-projector homography to its decoded pixels. Edit a corner in the table to correct an "
    "outline; the ray space is then rebuilt.",
    "The ray space: each view's tile of rays is mapped onto the projector and the camera by the "
    "homographies; every ray must own projector pixels and the views must not overlap.",
    "Blocks of rays are lit one at a time through the calibration; by reciprocity the light from "
    "block j into block i equals that from i into j. The residual says how far T is from "
    "symmetric (misalignment and lens flare break it).",
    "Uniform grey levels are projected; the response (light against drive level) is fitted with "
    "a power law, and patterns are linearised with it.",
};

const char* kShortName[core::kCalibrationSteps] = {
    "exposure", "noise", "alignment", "gray-code", "segmentation", "ray-space", "symmetry", "response"};

// The preview of a step as an image: radiance tone-mapped, maps shown as they are.
QImage PreviewImage(const core::StepReport& r) {
  if (r.preview.size() == 0 || r.preview_width < 1) return QImage();
  ToneMapping tm;
  if (r.preview_is_radiance) {
    tm.white = WhiteReference(r.preview, 0.995);
    tm.curve = ToneCurve::kLinear;
  } else {
    tm.white = 1;
    tm.srgb = false;
  }
  return ToQImage(r.preview, r.preview_width, r.preview_height, tm);
}

}  // namespace

CalibrationStepPage::CalibrationStepPage(CalibrationWizard* wizard, CalibrationStep step,
                                         const QString& what)
    : QWizardPage(wizard), wizard_(wizard), step_(step) {
  setTitle(QStringLiteral("%1. %2")
               .arg(int(step) + 1)
               .arg(QString::fromStdString(core::CalibrationSession::StepName(step))));
  auto* layout = new QVBoxLayout(this);
  auto* about = new QLabel(what, this);
  about->setWordWrap(true);
  layout->addWidget(about);
  preview_ = new ImageView(this);
  preview_->setPlaceholder(tr("Run the step to see the camera's view"));
  preview_->setMinimumSize(320, 240);
  layout->addWidget(preview_, 1);
  if (step == CalibrationStep::kNoise) {
    // The photon transfer curve beside the camera's view.
    noise_chart_ = new QChartView(this);
    noise_chart_->setRenderHint(QPainter::Antialiasing);
    noise_chart_->setMinimumSize(320, 240);
    auto* both = new QHBoxLayout;
    layout->removeWidget(preview_);
    both->addWidget(preview_, 1);
    both->addWidget(noise_chart_, 1);
    layout->addLayout(both, 1);
  }
  if (step == CalibrationStep::kSegmentation) {
    outlines_ = new QTableWidget(0, 8, this);
    outlines_->setHorizontalHeaderLabels({tr("TL x"), tr("TL y"), tr("TR x"), tr("TR y"),
                                          tr("BR x"), tr("BR y"), tr("BL x"), tr("BL y")});
    outlines_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    outlines_->setMaximumHeight(180);
    connect(outlines_, &QTableWidget::cellChanged, this, &CalibrationStepPage::outlineEdited);
    layout->addWidget(outlines_);
  }
  auto* row = new QHBoxLayout;
  verdict_ = new QLabel(tr("Not run yet."), this);
  verdict_->setWordWrap(true);
  verdict_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  run_ = new QPushButton(tr("Run"), this);
  connect(run_, &QPushButton::clicked, this, [this] { wizard_->runStep(step_); });
  row->addWidget(verdict_, 1);
  row->addWidget(run_);
  layout->addLayout(row);
}

bool CalibrationStepPage::isComplete() const {
  // While a step runs the session belongs to the worker thread: nothing is read from it.
  if (wizard_->busy()) return false;
  const core::StepReport* r = wizard_->session().report(step_);
  return r && r->passed;
}

void CalibrationStepPage::setBusy(bool busy) {
  run_->setEnabled(!busy && wizard_->session().Ready(step_));
  if (busy && wizard_->currentPage() == this) verdict_->setText(tr("Running\u2026"));
  emit completeChanged();
}

void CalibrationStepPage::refresh() {
  const core::StepReport* r = wizard_->session().report(step_);
  run_->setText(r ? tr("Redo") : tr("Run"));
  run_->setEnabled(!wizard_->busy() && wizard_->session().Ready(step_));
  if (!r) {
    verdict_->setText(wizard_->session().Ready(step_) ? tr("Not run yet.")
                                                      : tr("Run the steps before this one first."));
    preview_->setImage(QImage());
  } else {
    const QString colour = r->passed ? QStringLiteral("#1b7f2a") : QStringLiteral("#b3261e");
    verdict_->setText(QStringLiteral("<b style='color:%1'>%2</b> %3")
                          .arg(colour, r->passed ? tr("PASS") : tr("FAIL"),
                               QString::fromStdString(r->summary).toHtmlEscaped()));
    preview_->setImage(PreviewImage(*r));
    preview_->setCaption(QString::fromStdString(core::CalibrationSession::StepName(step_)));
  }
  if (outlines_) fillOutlines();
  if (noise_chart_) fillNoiseChart();
  emit completeChanged();
}

void CalibrationStepPage::fillNoiseChart() {
  const auto& noise = wizard_->session().noise();
  QChart* old = noise_chart_->chart();
  noise_chart_->setChart(PhotonTransferChart(noise ? &noise->profile : nullptr));
  delete old;
}

void CalibrationStepPage::fillOutlines() {
  filling_ = true;
  const auto& seg = wizard_->session().segmentation();
  outlines_->setRowCount(seg ? int(seg->views.size()) : 0);
  if (seg)
    for (int v = 0; v < int(seg->views.size()); ++v) {
      outlines_->setVerticalHeaderItem(v, new QTableWidgetItem(tr("view %1").arg(v + 1)));
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector2d& p = seg->views[size_t(v)].camera_quad[size_t(c)];
        outlines_->setItem(v, 2 * c, new QTableWidgetItem(QString::number(p.x(), 'f', 2)));
        outlines_->setItem(v, 2 * c + 1, new QTableWidgetItem(QString::number(p.y(), 'f', 2)));
      }
    }
  filling_ = false;
}

void CalibrationStepPage::outlineEdited(int row, int column) {
  if (filling_ || wizard_->busy()) return;
  const auto& seg = wizard_->session().segmentation();
  if (!seg || row >= int(seg->views.size())) return;
  std::array<Eigen::Vector2d, 4> quad = seg->views[size_t(row)].camera_quad;
  bool ok = false;
  const double value = outlines_->item(row, column)->text().toDouble(&ok);
  if (ok) {
    Eigen::Vector2d& p = quad[size_t(column / 2)];
    (column % 2 ? p.y() : p.x()) = value;
    try {
      wizard_->session().AdjustView(row, quad);
      verdict_->setText(tr("View %1 adjusted: redo the ray space.").arg(row + 1));
    } catch (const std::exception& e) {
      verdict_->setText(tr("Not applied: %1").arg(QString::fromUtf8(e.what())));
    }
  } else {
    verdict_->setText(tr("'%1' is not a number").arg(outlines_->item(row, column)->text()));
  }
  for (int k = 0; k < core::kCalibrationSteps; ++k)
    wizard_->stepPage(CalibrationStep(k))->refresh();
}

CalibrationSavePage::CalibrationSavePage(CalibrationWizard* wizard)
    : QWizardPage(wizard), wizard_(wizard) {
  setTitle(tr("8. Calibration file"));
  setSubTitle(
      tr("The calibration (JSON, with the per-ray maps as EXR beside it) that acquisitions on this "
         "rig "
         "load; a calibration of another camera or resolution is refused."));
  auto* layout = new QVBoxLayout(this);
  auto* row = new QHBoxLayout;
  path_ = new QLineEdit(
      QDir(QDir::tempPath()).filePath(QStringLiteral("symphoto-calibration.json")), this);
  write_ = new QPushButton(tr("Write"), this);
  row->addWidget(new QLabel(tr("File:"), this));
  row->addWidget(path_, 1);
  row->addWidget(write_);
  layout->addLayout(row);
  status_ = new QLabel(this);
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(status_);
  layout->addStretch(1);
  connect(write_, &QPushButton::clicked, this, [this] {
    try {
      wizard_->writeCalibration(path_->text());
      written_ = true;
    } catch (const std::exception& e) {
      status_->setText(QStringLiteral("<b style='color:#b3261e'>%1</b> %2")
                           .arg(tr("Not written:"), QString::fromUtf8(e.what()).toHtmlEscaped()));
      written_ = false;
    }
    emit completeChanged();
  });
  connect(path_, &QLineEdit::textChanged, this, [this] {
    written_ = false;
    emit completeChanged();
  });
}

void CalibrationSavePage::initializePage() {
  QStringList lines;
  for (int k = 0; k < core::kCalibrationSteps; ++k) {
    const core::StepReport* r = wizard_->session().report(CalibrationStep(k));
    lines << QStringLiteral("%1. %2: %3")
                 .arg(k + 1)
                 .arg(
                     QString::fromStdString(core::CalibrationSession::StepName(CalibrationStep(k))),
                     r ? (r->passed ? tr("pass") : tr("FAIL")) : tr("not run"));
  }
  status_->setText(lines.join(QStringLiteral("<br>")));
}

bool CalibrationSavePage::isComplete() const { return written_; }

CalibrationWizard::CalibrationWizard(std::shared_ptr<core::RawRig> rig,
                                     core::CalibrationOptions options, QWidget* parent)
    : QWizard(parent), rig_(std::move(rig)) {
  session_ = std::make_unique<core::CalibrationSession>(*rig_, std::move(options));
  setWindowTitle(tr("Calibration wizard"));
  setWizardStyle(QWizard::ModernStyle);
  setOption(QWizard::NoBackButtonOnStartPage, true);
  for (int k = 0; k < core::kCalibrationSteps; ++k) {
    pages_[size_t(k)] = new CalibrationStepPage(this, CalibrationStep(k), tr(kWhat[k]));
    addPage(pages_[size_t(k)]);
  }
  save_ = new CalibrationSavePage(this);
  addPage(save_);
  for (CalibrationStepPage* p : pages_) p->refresh();
  resize(820, 720);
}

CalibrationWizard::~CalibrationWizard() = default;

CalibrationWizard* CalibrationWizard::ForVirtualLab(int rays, QWidget* parent) {
  auto rig = std::make_shared<core::MirrorRig>(core::MakeMirrorArrayTarget(rays, rays, 3),
                                               core::MirrorRigOptions{});
  core::CalibrationOptions o;
  o.ray_width = rays;
  o.ray_height = rays;
  return new CalibrationWizard(rig, o, parent);
}

CalibrationWizard* CalibrationWizard::ForDevices(const DeviceChoice& choice,
                                                 core::CalibrationOptions options,
                                                 bool prompt_projector_off, QWidget* parent) {
  auto prompts = std::make_shared<int>(0);
  std::function<void(bool)> prompt;
  if (prompt_projector_off)
    // On the worker thread: the message box is shown on the GUI thread, which the step waits for.
    prompt = [prompts](bool on) {
      QMetaObject::invokeMethod(
          qApp,
          [prompts, on] {
            QMessageBox box(QMessageBox::Information, CalibrationWizard::tr("Calibration wizard"),
                            on ? CalibrationWizard::tr(
                                     "Switch the projector back on (or uncap its lens), then "
                                     "press OK.")
                               : CalibrationWizard::tr(
                                     "Switch the projector off (or cap its lens) for the dark "
                                     "image, then press OK."),
                            QMessageBox::Ok);
            box.exec();
            ++*prompts;
          },
          Qt::BlockingQueuedConnection);
    };
  std::string label;
  std::shared_ptr<core::RawRig> rig = OpenRawRigFor(choice, std::move(prompt), &label);
  auto* w = new CalibrationWizard(std::move(rig), std::move(options), parent);
  w->prompts_ = prompts;
  w->setWindowTitle(tr("Calibration wizard: %1").arg(QString::fromStdString(label)));
  return w;
}

void CalibrationWizard::runStep(CalibrationStep step) {
  if (busy_ || !session_->Ready(step)) return;
  busy_ = true;
  for (CalibrationStepPage* p : pages_) p->setBusy(true);
  QPointer<CalibrationWizard> self(this);
  core::CalibrationSession* session = session_.get();
  worker_.Submit([self, session, step](uint64_t) {
    QString error;
    try {
      session->Run(step);
    } catch (const std::exception& e) {
      error = QString::fromUtf8(e.what());
    }
    // The wizard may be gone by now; QPointer is checked on the GUI thread.
    QMetaObject::invokeMethod(
        qApp,
        [self, step, error] {
          if (self) self->finished(step, error);
        },
        Qt::QueuedConnection);
  });
}

void CalibrationWizard::runStepHere(CalibrationStep step) {
  if (busy_ || !session_->Ready(step)) return;
  QString error;
  try {
    session_->Run(step);
  } catch (const std::exception& e) {
    error = QString::fromUtf8(e.what());
  }
  finished(step, error);
}

void CalibrationWizard::finished(CalibrationStep step, const QString& error) {
  busy_ = false;
  for (CalibrationStepPage* p : pages_) p->refresh();
  const core::StepReport* r = session_->report(step);
  if (!error.isEmpty())
    stepPage(step)->verdict()->setText(tr("The step failed: %1").arg(error.toHtmlEscaped()));
  emit stepFinished(int(step), r && r->passed && error.isEmpty(),
                    error.isEmpty() ? (r ? QString::fromStdString(r->summary) : QString()) : error);
}

void CalibrationWizard::writeCalibration(const QString& path) {
  const std::string p = path.toStdString();
  core::WriteCalibration(p, session_->Build());
  // Read back: what an acquisition will load.
  const core::Calibration c = core::ReadCalibration(p);
  c.CheckFits(rig_->identity(), p);
  last_written_ = path;
  save_->status()->setText(QStringLiteral("<b style='color:#1b7f2a'>%1</b> %2")
                               .arg(tr("Written:"), tr("%1 (%2 views, %3 x %4 rays, gamma %5)")
                                                        .arg(path.toHtmlEscaped())
                                                        .arg(c.views.size())
                                                        .arg(c.ray_width)
                                                        .arg(c.ray_height)
                                                        .arg(c.response.gamma, 0, 'f', 3)));
  emit calibrationWritten(path);
}

CalibrationWizard* OpenCalibrationWizard(QWidget* parent, const DeviceChoice& choice) {
  CalibrationWizard* w = nullptr;
  if (choice.virtual_lab()) {
    w = CalibrationWizard::ForVirtualLab(48, parent);
  } else {
    // What the devices' calibration is for: the views and the ray space.
    core::CalibrationOptions o;
    bool prompt = false;
    if (!AskDeviceCalibrationSetup(parent, choice, &o, &prompt)) return nullptr;
    try {
      o.Check();
      w = CalibrationWizard::ForDevices(choice, o, prompt, parent);
    } catch (const std::exception& e) {
      QMessageBox::warning(parent, CalibrationWizard::tr("Calibration wizard"),
                           CalibrationWizard::tr("The calibration cannot start: %1")
                               .arg(QString::fromUtf8(e.what())));
      return nullptr;
    }
  }
  w->setAttribute(Qt::WA_DeleteOnClose);
  w->setWindowFlag(Qt::Window, true);
  w->show();
  return w;
}

QStringList WriteCalibrationScreenshots(const QString& dir, QString* error) {
  QStringList written;
  CalibrationWizard w(std::make_shared<core::MirrorRig>(core::MakeMirrorArrayTarget(36, 36, 3),
                                                        core::MirrorRigOptions{}),
                      [] {
                        core::CalibrationOptions o;
                        o.ray_width = 36;
                        o.ray_height = 36;
                        return o;
                      }());
  w.show();
  for (int k = 0; k < core::kCalibrationSteps; ++k) {
    w.runStepHere(CalibrationStep(k));
    while (w.currentId() < k) w.next();
    const QString path =
        QDir(dir).filePath(QStringLiteral("calibration-%1-%2.png").arg(k + 1).arg(kShortName[k]));
    if (!w.grab().save(path)) {
      if (error) *error = QStringLiteral("cannot write %1").arg(path);
      return written;
    }
    written << path;
    const core::StepReport* r = w.session().report(CalibrationStep(k));
    if (!r || !r->passed) {
      if (error)
        *error = QStringLiteral("calibration step %1 failed: %2")
                     .arg(k + 1)
                     .arg(r ? QString::fromStdString(r->summary) : QString());
      return written;
    }
  }
  w.next();
  w.savePage()->path()->setText(QDir(dir).filePath(QStringLiteral("calibration.json")));
  w.savePage()->writeButton()->click();
  const QString path =
      QDir(dir).filePath(QStringLiteral("calibration-%1-save.png").arg(core::kCalibrationSteps + 1));
  if (!w.grab().save(path)) {
    if (error) *error = QStringLiteral("cannot write %1").arg(path);
    return written;
  }
  written << path;
  return written;
}

}  // namespace sp::ui
