#include "ui/acquisition/acquisition_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <cmath>
#include <exception>

#include "core/eval/acquisition_report.h"
#include "core/lab/scenes.h"
#include "ui/acquisition/error_chart.h"
#include "ui/acquisition/level_table_model.h"
#include "ui/acquisition/levels_view.h"
#include "ui/devices/rig_measurement.h"
#include "ui/session/session_settings.h"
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

}  // namespace

AcquisitionPanel::AcquisitionPanel(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  rig_opener_ = OpenRigForAcquisition;
  session_ = new AcquisitionSession(this);
  levels_ = new LevelsView(this);
  levels_->hide();
  rebuild_timer_ = new QTimer(this);
  rebuild_timer_->setSingleShot(true);
  rebuild_timer_->setInterval(400);
  connect(rebuild_timer_, &QTimer::timeout, this, &AcquisitionPanel::rebuildSource);
  buildUi();
  connect(session_, &AcquisitionSession::started, this, &AcquisitionPanel::onStarted);
  connect(session_, &AcquisitionSession::levelFinished, this, &AcquisitionPanel::onLevel);
  connect(session_, &AcquisitionSession::progressed, this, &AcquisitionPanel::onProgress);
  connect(session_, &AcquisitionSession::finished, this, &AcquisitionPanel::onFinished);
  connect(session_, &AcquisitionSession::deviceFault, this, &AcquisitionPanel::onDeviceFault);
  connect(session_, &AcquisitionSession::pausedChanged, this, [this](bool paused) {
    pause_button_->setText(paused ? tr("Resume") : tr("Pause"));
    progress_label_->setText(paused ? tr("Paused between patterns") : progress_label_->text());
  });
  connect(session_, &AcquisitionSession::failed, this, [this](const QString& m) {
    summary_label_->setText(m);
    emit statusMessage(m);
  });
  updateEnabled();
}

AcquisitionPanel::~AcquisitionPanel() = default;

void AcquisitionPanel::buildUi() {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  root->setSpacing(8);

  auto* source_box = new QGroupBox(tr("Scene"), this);
  auto* sf = new QFormLayout(source_box);
  source_form_ = sf;
  sf->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  kind_combo_ = new QComboBox(source_box);
  kind_combo_->addItem(tr("Virtual lab scene"), int(SourceKind::kScene));
  kind_combo_->addItem(tr("Dense transport (.npy)"), int(SourceKind::kNpy));
  sf->addRow(tr("Source"), kind_combo_);
  scene_combo_ = new QComboBox(source_box);
  for (const core::SceneInfo& s : core::SceneCatalog()) {
    scene_combo_->addItem(QString::fromStdString(s.name), QString::fromStdString(s.name));
    scene_combo_->setItemData(scene_combo_->count() - 1, QString::fromStdString(s.description),
                              Qt::ToolTipRole);
  }
  scene_combo_->setCurrentIndex(
      std::max(0, scene_combo_->findData(QStringLiteral("groove-textured"))));
  sf->addRow(tr("Scene"), scene_combo_);
  auto* npy_row = new QHBoxLayout;
  npy_row_ = npy_row;
  npy_edit_ = new QLineEdit(source_box);
  npy_edit_->setPlaceholderText(tr("transport.npy (n x n or n x n x 3, n = W H)"));
  npy_browse_ = new QToolButton(source_box);
  npy_browse_->setText(tr("\u2026"));
  npy_row->addWidget(npy_edit_, 1);
  npy_row->addWidget(npy_browse_);
  sf->addRow(tr("File"), npy_row);
  npy_noise_ = new QDoubleSpinBox(source_box);
  npy_noise_->setDecimals(5);
  npy_noise_->setRange(0, 0.5);
  npy_noise_->setSingleStep(1e-4);
  npy_noise_->setValue(1e-3);
  npy_noise_->setToolTip(
      tr("Gaussian noise of the dense measurement, as a fraction of the brightest floodlit pixel"));
  sf->addRow(tr("Noise"), npy_noise_);
  npy_symmetrize_ = new QCheckBox(tr("Symmetrize (T + T\u1d40) / 2"), source_box);
  sf->addRow(QString(), npy_symmetrize_);
  auto* size_row = new QHBoxLayout;
  width_spin_ = new QSpinBox(source_box);
  width_spin_->setRange(1, 4096);
  width_spin_->setValue(64);
  height_spin_ = new QSpinBox(source_box);
  height_spin_->setRange(1, 4096);
  height_spin_->setValue(64);
  size_presets_ = new QComboBox(source_box);
  size_presets_->addItem(tr("Presets"), QString());
  for (const char* s : {"16x16", "32x32", "64x64", "96x96", "128x128", "310x350", "390x600"})
    size_presets_->addItem(QString::fromLatin1(s), QString::fromLatin1(s));
  size_presets_->setToolTip(
      tr("310x350: the paper's Fig. 2 scenes; 390x600: 3x3 views of 130x200 (Fig. 7)"));
  size_row->addWidget(width_spin_);
  size_row->addWidget(new QLabel(QStringLiteral("\u00d7"), source_box));
  size_row->addWidget(height_spin_);
  size_row->addWidget(size_presets_, 1);
  sf->addRow(tr("Rays"), size_row);
  channels_combo_ = new QComboBox(source_box);
  channels_combo_->addItem(tr("RGB"), 3);
  channels_combo_->addItem(tr("Grey"), 1);
  sf->addRow(tr("Channels"), channels_combo_);
  seed_spin_ = new QSpinBox(source_box);
  seed_spin_->setRange(0, 1 << 30);
  seed_spin_->setValue(1);
  seed_spin_->setToolTip(tr("Seed of the camera noise: the same seed gives the same captures"));
  sf->addRow(tr("Noise seed"), seed_spin_);
  source_label_ = new QLabel(source_box);
  source_label_->setWordWrap(true);
  source_label_->setStyleSheet(QStringLiteral("color: palette(mid);"));
  sf->addRow(source_label_);
  root->addWidget(source_box);

  auto* method_box = new QGroupBox(tr("Method"), this);
  auto* mf = new QFormLayout(method_box);
  method_form_ = mf;
  mf->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  method_combo_ = new QComboBox(method_box);
  method_combo_->addItem(tr("Symmetric photography"), int(core::Method::kSymmetric));
  method_combo_->addItem(tr("Dual photography"), int(core::Method::kDual));
  method_combo_->addItem(tr("Brute force"), int(core::Method::kBrute));
  method_combo_->addItem(tr("Lanczos (Krylov)"), int(core::Method::kLanczos));
  mf->addRow(tr("Method"), method_combo_);
  test_combo_ = new QComboBox(method_box);
  test_combo_->addItem(tr("Noise-aware"), int(core::Rank1TestKind::kNoiseAware));
  test_combo_->addItem(tr("RMS threshold (paper)"), int(core::Rank1TestKind::kRms));
  mf->addRow(tr("Rank-1 test"), test_combo_);
  tolerance_spin_ = new QDoubleSpinBox(method_box);
  tolerance_spin_->setDecimals(3);
  tolerance_spin_->setRange(0.001, 1);
  tolerance_spin_->setSingleStep(0.01);
  tolerance_spin_->setValue(core::Rank1TestOptions{}.tolerance);
  tolerance_spin_->setToolTip(
      tr("Accepted misfit relative to the measured signal (dimensionless)"));
  mf->addRow(tr("Tolerance"), tolerance_spin_);
  rms_spin_ = new QDoubleSpinBox(method_box);
  rms_spin_->setDecimals(6);
  rms_spin_->setRange(0, 10);
  rms_spin_->setSingleStep(1e-4);
  rms_spin_->setToolTip(tr("RMS test: accepted RMS misfit per pixel and channel, units of T"));
  mf->addRow(tr("RMS threshold"), rms_spin_);
  max_levels_spin_ = new QSpinBox(method_box);
  max_levels_spin_->setRange(-1, 64);
  max_levels_spin_->setValue(-1);
  max_levels_spin_->setSpecialValueText(tr("until resolved"));
  mf->addRow(tr("Levels"), max_levels_spin_);
  guard_combo_ = new QComboBox(method_box);
  guard_combo_->addItem(tr("Measure further"), int(core::GuardAction::kTighten));
  guard_combo_->addItem(tr("Report only"), int(core::GuardAction::kReport));
  guard_combo_->addItem(tr("Stop"), int(core::GuardAction::kStop));
  guard_combo_->setToolTip(
      tr("When the floodlit image varies from pixel to pixel less than its claimed noise would, "
         "or a diagonal block of 64 rays or more passes as rank 1 or empty within that noise "
         "although the floodlit image over it has real structure, the noise is overstated: the "
         "tensor is marked suspect, and the variances are scaled down to what the floodlit image "
         "allows and such blocks measured further, or it is only reported, or the run stops "
         "after the level."));
  mf->addRow(tr("Guard"), guard_combo_);
  unlit_combo_ = new QComboBox(method_box);
  unlit_combo_->setObjectName(QStringLiteral("unlitChildCombo"));
  unlit_combo_->addItem(tr("All lit"), int(core::UnlitChild::kNever));
  unlit_combo_->addItem(tr("One unlit where needed"), int(core::UnlitChild::kWhenNeeded));
  unlit_combo_->addItem(tr("One unlit at every level"), int(core::UnlitChild::kAlways));
  unlit_combo_->setToolTip(
      tr("Which levels leave one child of every block they measure unlit: its image is the "
         "block's image less its lit siblings', with the noise of all of them. All lit, as the "
         "paper; one unlit only at a level that would otherwise cost more patterns than it can "
         "save, so that no acquisition takes more patterns than brute force; or one unlit at "
         "every level, for the fewest patterns where the extra noise is affordable."));
  mf->addRow(tr("Children"), unlit_combo_);
  budget_spin_ = new QSpinBox(method_box);
  budget_spin_->setRange(2, 1000000);
  budget_spin_->setValue(int(core::LanczosOptions{}.pattern_budget));
  budget_spin_->setToolTip(tr("Lanczos: captures allowed"));
  mf->addRow(tr("Budget"), budget_spin_);
  validation_spin_ = new QSpinBox(method_box);
  validation_spin_->setRange(0, 1024);
  validation_spin_->setValue(core::ValidationOptions{}.captures);
  validation_spin_->setSpecialValueText(tr("none"));
  validation_spin_->setToolTip(
      tr("After the run, capture this many patterns it never used (points, lines, edges, block "
         "mosaics, smooth light), predict them from the result and estimate its error with an "
         "interval and the noise floor; works on a rig too. Not for brute force."));
  mf->addRow(tr("Validation captures"), validation_spin_);
  pace_combo_ = new QComboBox(method_box);
  pace_combo_->addItem(tr("As fast as simulated"), 0.0);
  pace_combo_->addItem(tr("1% of the real rig"), 0.01);
  pace_combo_->addItem(tr("10% of the real rig"), 0.1);
  pace_combo_->addItem(tr("Real rig (2 s per HDR image)"), 1.0);
  pace_combo_->setToolTip(
      tr("Wait after each capture for a share of its simulated time, to watch the run"));
  mf->addRow(tr("Pace"), pace_combo_);
  root->addWidget(method_box);

  auto* run_box = new QGroupBox(tr("Run"), this);
  auto* rl = new QVBoxLayout(run_box);
  auto* buttons = new QHBoxLayout;
  start_button_ = new QPushButton(tr("Start"), run_box);
  start_button_->setObjectName(QStringLiteral("startButton"));
  start_button_->setDefault(true);
  pause_button_ = new QPushButton(tr("Pause"), run_box);
  cancel_button_ = new QPushButton(tr("Cancel"), run_box);
  buttons->addWidget(start_button_);
  buttons->addWidget(pause_button_);
  buttons->addWidget(cancel_button_);
  rl->addLayout(buttons);
  progress_ = new QProgressBar(run_box);
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setTextVisible(true);
  progress_->setFormat(tr("idle"));
  rl->addWidget(progress_);
  progress_label_ = new QLabel(run_box);
  progress_label_->setWordWrap(true);
  rl->addWidget(progress_label_);
  fault_label_ = new QLabel(run_box);
  fault_label_->setObjectName(QStringLiteral("faultLabel"));
  fault_label_->setWordWrap(true);
  fault_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  fault_label_->setStyleSheet(QStringLiteral("color: #b35c00; font-weight: bold;"));
  fault_label_->hide();
  rl->addWidget(fault_label_);
  summary_label_ = new QLabel(run_box);
  summary_label_->setWordWrap(true);
  summary_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  rl->addWidget(summary_label_);
  validation_label_ = new QLabel(run_box);
  validation_label_->setWordWrap(true);
  validation_label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  validation_label_->setToolTip(
      tr("The error estimated from the validation captures (the worst class of light), a 90% "
         "interval, the error a perfect result would show on these noisy captures, and the true "
         "error where the scene has ground truth; per class in the Validation tab"));
  validation_label_->hide();
  rl->addWidget(validation_label_);
  root->addWidget(run_box);
  auto* open_session = new QPushButton(tr("Open a saved session\u2026"), this);
  open_session->setToolTip(
      tr("Open a tensor file (.h5) saved earlier, with the scene it was measured from"));
  connect(open_session, &QPushButton::clicked, this, &AcquisitionPanel::openSessionRequested);
  root->addWidget(open_session);
  root->addStretch(1);

  connect(start_button_, &QPushButton::clicked, this, &AcquisitionPanel::start);
  connect(pause_button_, &QPushButton::clicked, this, &AcquisitionPanel::togglePause);
  connect(cancel_button_, &QPushButton::clicked, this, &AcquisitionPanel::cancel);
  connect(npy_browse_, &QToolButton::clicked, this, &AcquisitionPanel::browseNpy);
  connect(size_presets_, &QComboBox::activated, this, [this](int i) {
    const QStringList wh = size_presets_->itemData(i).toString().split(QLatin1Char('x'));
    if (wh.size() == 2) {
      const QSignalBlocker b1(width_spin_), b2(height_spin_);
      width_spin_->setValue(wh[0].toInt());
      height_spin_->setValue(wh[1].toInt());
      formChanged();
    }
    size_presets_->setCurrentIndex(0);
  });
  for (QComboBox* c : {kind_combo_, scene_combo_, channels_combo_})
    connect(c, &QComboBox::currentIndexChanged, this, &AcquisitionPanel::formChanged);
  for (QSpinBox* s : {width_spin_, height_spin_, seed_spin_})
    connect(s, qOverload<int>(&QSpinBox::valueChanged), this, &AcquisitionPanel::formChanged);
  connect(npy_edit_, &QLineEdit::editingFinished, this, &AcquisitionPanel::formChanged);
  connect(npy_noise_, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
          &AcquisitionPanel::formChanged);
  connect(npy_symmetrize_, &QCheckBox::toggled, this, &AcquisitionPanel::formChanged);
  connect(method_combo_, &QComboBox::currentIndexChanged, this, &AcquisitionPanel::updateEnabled);
  connect(test_combo_, &QComboBox::currentIndexChanged, this, &AcquisitionPanel::updateEnabled);
}

SourceSpec AcquisitionPanel::sourceSpec() const {
  SourceSpec s;
  s.kind = static_cast<SourceKind>(kind_combo_->currentData().toInt());
  s.scene = scene_combo_->currentData().toString().toStdString();
  s.npy_path = npy_edit_->text().toStdString();
  s.width = width_spin_->value();
  s.height = height_spin_->value();
  s.channels = channels_combo_->currentData().toInt();
  s.seed = uint64_t(seed_spin_->value());
  s.npy_noise_relative = npy_noise_->value();
  s.npy_symmetrize = npy_symmetrize_->isChecked();
  // The Devices dock's calibration, on the virtual lab: its mirror-array rig sees only the 3 x 3
  // light field.
  if (devices_.virtual_lab() && s.kind == SourceKind::kScene && s.scene == "lightfield-3x3")
    s.calibration = devices_.calibration.toStdString();
  return s;
}

QString AcquisitionPanel::sourceText() const {
  if (!source_) return QString();
  QString text = QString::fromStdString(source_->description());
  if (devices_.virtual_lab() && !devices_.calibration.isEmpty() && !source_->calibrated())
    text += tr(" (the calibration %1 is not used: the virtual lab's mirror-array rig sees only "
               "lightfield-3x3)")
                .arg(QFileInfo(devices_.calibration).fileName());
  return text;
}

void AcquisitionPanel::setSourceSpec(const SourceSpec& s) {
  {
    const QSignalBlocker b1(kind_combo_), b2(scene_combo_), b3(npy_edit_), b4(width_spin_),
        b5(height_spin_), b6(channels_combo_), b7(seed_spin_), b8(npy_noise_), b9(npy_symmetrize_);
    kind_combo_->setCurrentIndex(std::max(0, kind_combo_->findData(int(s.kind))));
    const int scene = scene_combo_->findData(QString::fromStdString(s.scene));
    if (scene >= 0) scene_combo_->setCurrentIndex(scene);
    npy_edit_->setText(QString::fromStdString(s.npy_path));
    width_spin_->setValue(s.width);
    height_spin_->setValue(s.height);
    channels_combo_->setCurrentIndex(std::max(0, channels_combo_->findData(s.channels)));
    seed_spin_->setValue(static_cast<int>(s.seed));
    npy_noise_->setValue(s.npy_noise_relative);
    npy_symmetrize_->setChecked(s.npy_symmetrize);
  }
  formChanged();
}

core::RunOptions AcquisitionPanel::runOptions() const {
  core::RunOptions o;
  o.method.method = static_cast<core::Method>(method_combo_->currentData().toInt());
  o.method.hierarchical.test.kind =
      static_cast<core::Rank1TestKind>(test_combo_->currentData().toInt());
  o.method.hierarchical.test.tolerance = tolerance_spin_->value();
  o.method.hierarchical.test.rms_threshold = rms_spin_->value();
  o.method.hierarchical.max_levels = max_levels_spin_->value();
  o.method.hierarchical.guard = static_cast<core::GuardAction>(guard_combo_->currentData().toInt());
  o.method.hierarchical.unlit_child =
      static_cast<core::UnlitChild>(unlit_combo_->currentData().toInt());
  o.method.lanczos.pattern_budget = budget_spin_->value();
  o.validation.captures = validation_spin_->value();
  o.pace = pace_combo_->currentData().toDouble();
  return o;
}

void AcquisitionPanel::setMethod(core::Method method) {
  method_combo_->setCurrentIndex(std::max(0, method_combo_->findData(int(method))));
}

void AcquisitionPanel::setTolerance(double tolerance) { tolerance_spin_->setValue(tolerance); }

void AcquisitionPanel::setMaxLevels(int levels) {
  max_levels_spin_->setValue(std::max(-1, levels));
}

void AcquisitionPanel::setValidationCaptures(int captures) {
  validation_spin_->setValue(std::max(0, captures));
}

QString AcquisitionPanel::validationText() const {
  return validation_label_->isHidden() ? QString() : validation_label_->text();
}

void AcquisitionPanel::setPace(double pace) {
  int best = 0;
  for (int i = 0; i < pace_combo_->count(); ++i)
    if (std::abs(pace_combo_->itemData(i).toDouble() - pace) <
        std::abs(pace_combo_->itemData(best).toDouble() - pace))
      best = i;
  pace_combo_->setCurrentIndex(best);
}

void AcquisitionPanel::formChanged() {
  updateEnabled();
  if (loading_settings_) return;
  if (source_ && source_->spec() == sourceSpec()) return;
  rebuild_timer_->start();
}

void AcquisitionPanel::rebuildSource() {
  rebuild_timer_->stop();
  const SourceSpec spec = sourceSpec();
  if (source_ && source_->spec() == spec && !building_) {
    emit sourceReady(source_);
    return;
  }
  source_.reset();
  building_ = true;
  source_label_->setText(tr("Building %1\u2026").arg(QString::fromStdString(spec.Label())));
  updateEnabled();
  builder_.Submit([this, spec](uint64_t gen) {
    std::shared_ptr<const AcquisitionSource> s;
    QString error;
    try {
      s = AcquisitionSource::Build(spec);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    PostTo(this, [this, gen, s, error] {
      if (builder_.IsStale(gen)) return;
      building_ = false;
      source_ = s;
      if (!s) {
        source_label_->setText(error);
        start_when_ready_ = false;
        updateEnabled();
        emit sourceFailed(error);
        emit statusMessage(error);
        return;
      }
      source_label_->setText(sourceText());
      updateEnabled();
      emit sourceReady(s);
      if (start_when_ready_) {
        start_when_ready_ = false;
        start();
      }
    });
  });
}

void AcquisitionPanel::updateEnabled() {
  const bool npy = kind_combo_->currentData().toInt() == int(SourceKind::kNpy);
  // Only the rows that apply are shown.
  source_form_->setRowVisible(scene_combo_, !npy);
  source_form_->setRowVisible(channels_combo_, !npy);
  source_form_->setRowVisible(npy_row_, npy);
  source_form_->setRowVisible(npy_noise_, npy);
  source_form_->setRowVisible(npy_symmetrize_, npy);
  const auto m = static_cast<core::Method>(method_combo_->currentData().toInt());
  const bool hier = m == core::Method::kSymmetric || m == core::Method::kDual;
  const bool rms = test_combo_->currentData().toInt() == int(core::Rank1TestKind::kRms);
  method_form_->setRowVisible(test_combo_, m == core::Method::kSymmetric);
  method_form_->setRowVisible(tolerance_spin_, m == core::Method::kSymmetric && !rms);
  method_form_->setRowVisible(rms_spin_, m == core::Method::kSymmetric && rms);
  method_form_->setRowVisible(max_levels_spin_, hier);
  method_form_->setRowVisible(guard_combo_, hier);
  method_form_->setRowVisible(unlit_combo_, hier);
  method_form_->setRowVisible(budget_spin_, m == core::Method::kLanczos);
  method_form_->setRowVisible(validation_spin_, m != core::Method::kBrute);
  const bool run = session_ && session_->running();
  start_button_->setEnabled(!run && !building_);
  pause_button_->setEnabled(run);
  cancel_button_->setEnabled(run);
  // The scene and the method are fixed while a run goes on.
  for (QWidget* w : std::initializer_list<QWidget*>{
           kind_combo_, scene_combo_, npy_edit_, npy_browse_, npy_noise_, npy_symmetrize_,
           width_spin_, height_spin_, size_presets_, channels_combo_, seed_spin_, method_combo_,
           test_combo_, tolerance_spin_, rms_spin_, max_levels_spin_, guard_combo_, unlit_combo_,
           budget_spin_, validation_spin_, pace_combo_})
    w->setEnabled(!run);
}

void AcquisitionPanel::setDevices(const DeviceChoice& devices) {
  devices_ = devices;
  if (devices_.virtual_lab()) {
    source_label_->setText(sourceText());
    formChanged();  // the calibration is part of what to measure
  } else if (devices_.calibration.isEmpty()) {
    source_label_->setText(
        tr("Acquisitions run on the devices (camera %1), at the size above; the scene is what "
           "the camera sees.")
            .arg(devices_.camera));
  } else {
    source_label_->setText(
        tr("Acquisitions run on the devices (camera %1) in the ray space of the calibration %2 "
           "(its size, not the one above); the scene is what the camera sees.")
            .arg(devices_.camera, QFileInfo(devices_.calibration).fileName()));
  }
}

void AcquisitionPanel::startOnRig(const core::RunOptions& o) {
  RigMeasurement rig;
  try {
    rig = rig_opener_(devices_, width_spin_->value(), height_spin_->value());
  } catch (const std::exception& e) {
    const QString m = tr("Cannot start on the devices: %1").arg(QString::fromStdString(e.what()));
    summary_label_->setText(m);
    emit statusMessage(m);
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const std::string label = rig.label;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  if (session_->start(std::move(rig), o, fault_options_))
    levels_->chart()->beginRun(
        QStringLiteral("%1 \u00b7 %2").arg(method, QString::fromStdString(label)), method);
  updateEnabled();
}

void AcquisitionPanel::start() {
  if (session_->running()) return;
  core::RunOptions o = runOptions();
  try {
    o.Check();
  } catch (const std::invalid_argument& e) {
    summary_label_->setText(tr("Bad option: %1").arg(QString::fromStdString(e.what())));
    return;
  }
  if (!devices_.virtual_lab()) {
    startOnRig(o);
    return;
  }
  if (!source_ || source_->spec() != sourceSpec()) {
    start_when_ready_ = true;
    if (!building_ || rebuild_timer_->isActive()) rebuildSource();
    summary_label_->setText(tr("Building the scene; the acquisition starts when it is ready."));
    return;
  }
  levels_->model()->clear();
  run_time_s_ = 0;
  const QString method = QString::fromLatin1(core::MethodName(o.method.method));
  if (session_->start(source_, o)) {
    levels_->chart()->beginRun(
        QStringLiteral("%1 \u00b7 %2").arg(method, QString::fromStdString(source_->spec().Label())),
        method);
  }
  updateEnabled();
}

void AcquisitionPanel::setRigOpener(RigOpener opener) {
  rig_opener_ = opener ? std::move(opener) : RigOpener(OpenRigForAcquisition);
}

QString AcquisitionPanel::faultMessage() const {
  return session_->pausedByFault() ? fault_label_->text() : QString();
}

void AcquisitionPanel::togglePause() {
  if (session_->pausedByFault())
    session_->resume();  // tries the capture again now
  else if (session_->paused())
    session_->resume();
  else
    session_->pause();
}

void AcquisitionPanel::cancel() { session_->cancel(); }

void AcquisitionPanel::onStarted(const QString& description) {
  progress_->setRange(0, 0);  // busy until the first pattern reports
  progress_->setFormat(tr("level 0 \u00b7 floodlit image"));
  progress_label_->setText(tr("Running %1").arg(description));
  summary_label_->clear();
  validation_label_->clear();
  validation_label_->hide();
  fault_label_->clear();
  fault_label_->hide();
  pause_button_->setText(tr("Pause"));
  updateEnabled();
  emit runStarted();
  emit statusMessage(tr("Acquisition started: %1").arg(description));
}

void AcquisitionPanel::onLevel(const core::LevelStats& s) {
  levels_->model()->appendLevel(s);
  run_time_s_ += s.capture_s + s.engine_s;
  levels_->chart()->addLevel(std::max(run_time_s_, 1e-3), s);
}

void AcquisitionPanel::onProgress(const core::RunProgress& p) {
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
  if (!session_->paused() && !session_->pausedByFault() && p.validating)
    progress_label_->setText(
        tr("Validating: capturing patterns the run never used \u00b7 elapsed %1 \u00b7 rig "
           "time %2")
            .arg(Clock(p.elapsed_s))
            .arg(RigTime(p.simulated_s)));
  else if (!session_->paused() && !session_->pausedByFault())
    progress_label_->setText(
        tr("ETA of the level %1 \u00b7 elapsed %2 \u00b7 %3 patterns \u00b7 rig time %4")
            .arg(Clock(p.eta_s))
            .arg(Clock(p.elapsed_s))
            .arg(p.patterns_so_far)
            .arg(RigTime(p.simulated_s)));
}

void AcquisitionPanel::onFinished(std::shared_ptr<const core::RunOutcome> o) {
  progress_->setRange(0, 1);
  progress_->setValue(o->error.empty() && !o->cancelled ? 1 : 0);
  progress_->setFormat(!o->error.empty() ? tr("failed")
                       : o->cancelled    ? tr("cancelled")
                                         : tr("done"));
  QString text;
  if (!o->error.empty()) {
    text = tr("The acquisition failed: %1").arg(QString::fromStdString(o->error));
  } else {
    text = QString::fromStdString(core::SummaryLine(o->run.result));
    if (o->cancelled && !o->cancelled_waiting.empty())
      text = tr("Cancelled while waiting for a device: %1. The captures of this run are not kept.")
                 .arg(QString::fromStdString(o->cancelled_waiting));
    else if (o->cancelled)
      text = o->run.result.tensor
                 ? tr("Cancelled; kept the progressive result of the last level: %1").arg(text)
                 : tr("Cancelled; this method keeps no partial result.");
    text += tr(" \u00b7 wall %1").arg(Clock(o->wall_s));
    if (o->run.result.suspect)
      text += tr(". SUSPECT TENSOR: %1").arg(QString::fromStdString(o->run.result.suspect_reason));
  }
  summary_label_->setText(text);
  const QString validation = ValidationSummary(*o);
  validation_label_->setText(validation);
  validation_label_->setVisible(!validation.isEmpty());
  if (!validation.isEmpty()) text += QStringLiteral(" \u00b7 ") + validation;
  fault_label_->clear();
  fault_label_->hide();
  pause_button_->setText(tr("Pause"));
  QString counts = tr("%1 patterns in %2 levels")
                       .arg(levels_->model()->totalPatterns())
                       .arg(levels_->model()->rowCount());
  if (o->validation.captures > 0)
    counts += tr(", then %1 validation captures").arg(o->validation.captures);
  progress_label_->setText(counts);
  updateEnabled();
  emit runFinished(o);
  emit statusMessage(text);
}

void AcquisitionPanel::onDeviceFault(core::FaultEvent event, const core::FaultStatus& s) {
  const QString device = QString::fromStdString(s.device);
  const QString what = QString::fromStdString(s.message);
  switch (event) {
    case core::FaultEvent::kPaused:
    case core::FaultEvent::kStillWaiting: {
      const QString where =
          s.capture >= 0 ? tr("Paused at capture %1: ").arg(s.capture + 1) : tr("Paused: ");
      const QString limit =
          fault_options_.give_up_after_s >= 0
              ? tr(" for up to %1 s").arg(fault_options_.give_up_after_s)
              : QString();
      QString text = where + what + QLatin1Char('\n') +
                     tr("Waiting for the %1 to come back, retrying every %2 s%3. Resume tries "
                        "again now; Cancel ends the run.")
                         .arg(device)
                         .arg(fault_options_.retry_interval_ms / 1000.0)
                         .arg(limit);
      if (event == core::FaultEvent::kStillWaiting)
        text += QLatin1Char(' ') + tr("Waited %1 s, %2 attempt(s).")
                                       .arg(s.waited_s, 0, 'f', 0)
                                       .arg(s.attempts);
      fault_label_->setText(text);
      fault_label_->show();
      pause_button_->setText(tr("Resume"));
      progress_->setFormat(tr("paused: waiting for the %1").arg(device));
      progress_label_->setText(tr("Paused by a device fault"));
      if (event == core::FaultEvent::kPaused) emit statusMessage(where + what);
      break;
    }
    case core::FaultEvent::kResumed: {
      const QString text =
          tr("The %1 is back after %2 s; continuing.").arg(device).arg(s.waited_s, 0, 'f', 1);
      fault_label_->clear();
      fault_label_->hide();
      pause_button_->setText(session_->paused() ? tr("Resume") : tr("Pause"));
      progress_label_->setText(text);
      emit statusMessage(text);
      break;
    }
    case core::FaultEvent::kGaveUp:
    case core::FaultEvent::kCancelled:
      fault_label_->clear();
      fault_label_->hide();
      break;
  }
}

void AcquisitionPanel::browseNpy() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Dense transport"), npy_edit_->text(),
                                                    tr("NumPy (*.npy)"));
  if (path.isEmpty()) return;
  npy_edit_->setText(path);
  kind_combo_->setCurrentIndex(kind_combo_->findData(int(SourceKind::kNpy)));
  formChanged();
}

void AcquisitionPanel::loadSettings(QSettings& st) {
  loading_settings_ = true;
  const AcquisitionSettings a = ReadAcquisitionSettings(st);
  setSourceSpec(a.source);
  setMethod(a.method);
  setTolerance(a.tolerance);
  test_combo_->setCurrentIndex(a.rms_test ? 1 : 0);
  rms_spin_->setValue(a.rms_threshold);
  max_levels_spin_->setValue(a.max_levels);
  budget_spin_->setValue(a.budget);
  setValidationCaptures(a.validation_captures);
  setPace(a.pace);
  loading_settings_ = false;
  rebuildSource();
}

void AcquisitionPanel::saveSettings(QSettings& st) const {
  AcquisitionSettings a;
  a.source = sourceSpec();
  const core::RunOptions o = runOptions();
  a.method = o.method.method;
  a.tolerance = o.method.hierarchical.test.tolerance;
  a.rms_test = o.method.hierarchical.test.kind == core::Rank1TestKind::kRms;
  a.rms_threshold = o.method.hierarchical.test.rms_threshold;
  a.max_levels = o.method.hierarchical.max_levels;
  a.budget = int(o.method.lanczos.pattern_budget);
  a.validation_captures = o.validation.captures;
  a.pace = o.pace;
  WriteAcquisitionSettings(a, st);
}

}  // namespace sp::ui
