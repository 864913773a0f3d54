#include "ui/relight/relight_bars.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QLabel>
#include <QPainter>
#include <QSignalBlocker>
#include <QSlider>
#include <QToolButton>
#include <cmath>

#include "ui/common/flow_layout.h"

namespace sp::ui {

namespace {

QToolButton* Button(const QString& text, const QString& tip, QWidget* parent) {
  auto* b = new QToolButton(parent);
  b->setText(text);
  b->setToolTip(tip);
  b->setToolButtonStyle(Qt::ToolButtonTextOnly);
  b->setAutoRaise(false);
  return b;
}

QSlider* Slider(int lo, int hi, int value, int width, QWidget* parent) {
  auto* s = new QSlider(Qt::Horizontal, parent);
  s->setRange(lo, hi);
  s->setValue(value);
  s->setFixedWidth(width);
  return s;
}

QIcon Swatch(const QColor& c) {
  QPixmap pm(16, 16);
  pm.fill(c);
  QPainter p(&pm);
  p.setPen(QColor(0, 0, 0, 140));
  p.drawRect(0, 0, 15, 15);
  return QIcon(pm);
}

}  // namespace

BrushBar::BrushBar(QWidget* parent) : QWidget(parent) {
  // Groups of a label and its control, wrapped onto more rows in a narrow window.
  auto* brush = new FlowLayout(this, 12);
  auto* brush_title = new QLabel(tr("<b>Brush</b>"), this);
  size_slider_ = Slider(1, 64, 6, 110, this);
  size_slider_->setToolTip(tr("Brush radius in ray pixels ([ and ] change it)"));
  size_label_ = new QLabel(this);
  size_label_->setMinimumWidth(44);
  brush->addWidget(
      FlowGroup(this, {brush_title, new QLabel(tr("Size"), this), size_slider_, size_label_}));
  hardness_slider_ = Slider(0, 100, 60, 80, this);
  hardness_slider_->setToolTip(tr("Edge of the brush: 100% hard, 0% soft"));
  brush->addWidget(FlowGroup(this, {new QLabel(tr("Hardness"), this), hardness_slider_}));
  intensity_slider_ = Slider(0, 100, 100, 100, this);
  intensity_slider_->setToolTip(tr("Projector drive level painted"));
  intensity_label_ = new QLabel(this);
  intensity_label_->setMinimumWidth(36);
  brush->addWidget(
      FlowGroup(this, {new QLabel(tr("Intensity"), this), intensity_slider_, intensity_label_}));
  colour_button_ = Button(tr("Colour"), tr("Colour of the painted light"), this);
  colour_button_->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
  colour_button_->setIcon(Swatch(colour_));
  eraser_button_ = Button(tr("Eraser"), tr("Paint black (E)"), this);
  eraser_button_->setCheckable(true);
  brush->addWidget(FlowGroup(this, {colour_button_, eraser_button_}));
  paint_tile_combo_ = new QComboBox(this);
  paint_tile_combo_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  paint_tile_combo_->setToolTip(
      tr("Confine painting to one projector tile of the 3 x 3 light field"));
  brush->addWidget(FlowGroup(this, {new QLabel(tr("Paint in"), this), paint_tile_combo_}));
  undo_button_ = Button(tr("Undo"), tr("Undo the last stroke (Ctrl+Z)"), this);
  redo_button_ = Button(tr("Redo"), tr("Redo (Ctrl+Shift+Z)"), this);
  auto* clear_button = Button(tr("Clear"), tr("Black pattern"), this);
  auto* load_button =
      Button(tr("Load image\u2026"), tr("Load a PNG, JPEG or EXR image as the pattern"), this);
  brush->addWidget(FlowGroup(this, {undo_button_, redo_button_, clear_button, load_button}));

  for (QSlider* s : {size_slider_, hardness_slider_, intensity_slider_})
    connect(s, &QSlider::valueChanged, this, [this] {
      updateLabels();
      emit brushChanged();
    });
  connect(eraser_button_, &QToolButton::toggled, this, [this] { emit brushChanged(); });
  connect(colour_button_, &QToolButton::clicked, this, [this] {
    const QColor c = QColorDialog::getColor(colour_, this, tr("Colour of the painted light"));
    if (!c.isValid()) return;
    colour_ = c;
    colour_button_->setIcon(Swatch(c));
    emit brushChanged();
  });
  connect(paint_tile_combo_, &QComboBox::activated, this,
          [this](int i) { emit paintTileChosen(paint_tile_combo_->itemData(i).toInt()); });
  connect(undo_button_, &QToolButton::clicked, this, &BrushBar::undoClicked);
  connect(redo_button_, &QToolButton::clicked, this, &BrushBar::redoClicked);
  connect(clear_button, &QToolButton::clicked, this, &BrushBar::clearClicked);
  connect(load_button, &QToolButton::clicked, this, &BrushBar::loadClicked);
  updateLabels();
}

Brush BrushBar::brush() const {
  Brush b;
  b.radius_px = size_slider_->value();
  b.hardness = hardness_slider_->value() / 100.0;
  b.intensity = intensity_slider_->value() / 100.0;
  b.rgb[0] = colour_.redF();
  b.rgb[1] = colour_.greenF();
  b.rgb[2] = colour_.blueF();
  b.eraser = eraser_button_->isChecked();
  return b;
}

void BrushBar::setBrush(const Brush& brush) {
  const QSignalBlocker b1(size_slider_), b2(hardness_slider_), b3(intensity_slider_),
      b4(eraser_button_);
  size_slider_->setValue(static_cast<int>(std::lround(brush.radius_px)));
  hardness_slider_->setValue(static_cast<int>(std::lround(brush.hardness * 100)));
  intensity_slider_->setValue(static_cast<int>(std::lround(brush.intensity * 100)));
  eraser_button_->setChecked(brush.eraser);
  colour_ = QColor::fromRgbF(float(brush.rgb[0]), float(brush.rgb[1]), float(brush.rgb[2]));
  colour_button_->setIcon(Swatch(colour_));
  updateLabels();
}

void BrushBar::setMaxRadius(int px) { size_slider_->setMaximum(px); }

void BrushBar::stepRadius(int px) { size_slider_->setValue(size_slider_->value() + px); }

void BrushBar::toggleEraser() { eraser_button_->toggle(); }

void BrushBar::setTiles(const ViewLayout& layout, int tile) {
  {
    const QSignalBlocker block(paint_tile_combo_);
    paint_tile_combo_->clear();
    paint_tile_combo_->addItem(layout.tiled() ? tr("All tiles") : tr("Whole image"), -1);
    for (int k = 0; layout.tiled() && k < layout.views(); ++k)
      paint_tile_combo_->addItem(tr("Projector tile %1").arg(k + 1), k);
    paint_tile_combo_->setCurrentIndex(paint_tile_combo_->findData(tile));
  }
  paint_tile_combo_->setEnabled(layout.tiled());
}

void BrushBar::setHistory(bool can_undo, bool can_redo) {
  undo_button_->setEnabled(can_undo);
  redo_button_->setEnabled(can_redo);
}

void BrushBar::setBrushEnabled(bool enabled) {
  for (QWidget* w : std::initializer_list<QWidget*>{
           size_slider_, hardness_slider_, intensity_slider_, colour_button_, eraser_button_})
    w->setEnabled(enabled);
}

void BrushBar::updateLabels() {
  size_label_->setText(tr("%1 px").arg(size_slider_->value()));
  intensity_label_->setText(tr("%1 %").arg(intensity_slider_->value()));
}

DisplayBar::DisplayBar(QWidget* parent) : QWidget(parent) {
  auto* display = new FlowLayout(this, 12);
  view_combo_ = new QComboBox(this);
  view_combo_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  view_combo_->setToolTip(tr("Show all views or one camera tile"));
  display->addWidget(FlowGroup(this, {new QLabel(tr("<b>View</b>"), this), view_combo_}));
  exposure_slider_ = Slider(-80, 80, 0, 150, this);
  exposure_slider_->setToolTip(tr("Display exposure in stops, relative to the floodlit image"));
  exposure_label_ = new QLabel(this);
  exposure_label_->setMinimumWidth(56);
  display->addWidget(
      FlowGroup(this, {new QLabel(tr("Exposure"), this), exposure_slider_, exposure_label_}));
  curve_combo_ = new QComboBox(this);
  curve_combo_->addItem(tr("Linear"), int(ToneCurve::kLinear));
  curve_combo_->addItem(tr("Reinhard (HDR)"), int(ToneCurve::kReinhard));
  curve_combo_->addItem(tr("Logarithmic"), int(ToneCurve::kLog));
  curve_combo_->setCurrentIndex(1);
  display->addWidget(FlowGroup(this, {new QLabel(tr("Tone"), this), curve_combo_}));
  dual_check_ = new QCheckBox(tr("Dual image p\u1d40T"), this);
  dual_check_->setToolTip(
      tr("Render the dual image (the view from the projector, lit from the camera) from the same "
         "tensor"));
  display->addWidget(dual_check_);
  auto* exr_button = Button(tr("Export EXR\u2026"),
                            tr("Write the relit image (linear) of the current view"), this);
  auto* png_button = Button(tr("Export PNG\u2026"), tr("Write the relit image as shown"), this);
  display->addWidget(FlowGroup(this, {exr_button, png_button}));
  status_ = new QLabel(this);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  display->addWidget(status_);

  connect(view_combo_, &QComboBox::activated, this,
          [this](int i) { emit viewChosen(view_combo_->itemData(i).toInt()); });
  connect(exposure_slider_, &QSlider::valueChanged, this,
          [this](int v) { emit exposureChanged(v / 10.0); });
  connect(curve_combo_, &QComboBox::activated, this, [this](int i) {
    emit toneCurveChosen(static_cast<ToneCurve>(curve_combo_->itemData(i).toInt()));
  });
  connect(dual_check_, &QCheckBox::toggled, this, &DisplayBar::dualToggled);
  connect(exr_button, &QToolButton::clicked, this, &DisplayBar::exportExrClicked);
  connect(png_button, &QToolButton::clicked, this, &DisplayBar::exportPngClicked);
}

void DisplayBar::setViews(const ViewLayout& layout, int tile) {
  {
    const QSignalBlocker block(view_combo_);
    view_combo_->clear();
    view_combo_->addItem(layout.tiled() ? tr("All 9 views") : tr("The camera view"), -1);
    for (int k = 0; layout.tiled() && k < layout.views(); ++k)
      view_combo_->addItem(tr("View %1 (row %2, col %3)")
                               .arg(k + 1)
                               .arg(k / layout.cols + 1)
                               .arg(k % layout.cols + 1),
                           k);
    view_combo_->setCurrentIndex(view_combo_->findData(tile));
  }
  view_combo_->setEnabled(layout.tiled());
}

void DisplayBar::setExposure(double stops) {
  const QSignalBlocker block(exposure_slider_);
  exposure_slider_->setValue(static_cast<int>(std::lround(stops * 10)));
  exposure_label_->setText(QString::asprintf("%+.1f EV", stops));
}

void DisplayBar::setToneCurve(ToneCurve curve) {
  const QSignalBlocker block(curve_combo_);
  curve_combo_->setCurrentIndex(curve_combo_->findData(int(curve)));
}

void DisplayBar::setDual(bool dual) {
  const QSignalBlocker block(dual_check_);
  dual_check_->setChecked(dual);
}

void DisplayBar::setStatus(const QString& text) { status_->setText(text); }

void DisplayBar::setRenderEnabled(bool enabled) {
  for (QWidget* w : std::initializer_list<QWidget*>{exposure_slider_, curve_combo_, dual_check_})
    w->setEnabled(enabled);
}

}  // namespace sp::ui
