#include "ui/relight/relight_view.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QImageReader>
#include <QLabel>
#include <QPainter>
#include <QPainterPath>
#include <QShortcut>
#include <QSlider>
#include <QSplitter>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <exception>

#include "core/io/image_file.h"
#include "ui/common/file_warning.h"
#include "ui/common/flow_layout.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"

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

// The ambient light a new pattern starts with: dim floodlight, so the scene is visible and
// painted light stands out.
constexpr double kAmbient = 0.15;

}  // namespace

RelightView::RelightView(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  buildUi();
  renderer_ = std::make_unique<RelightRenderer>([this](const RelitFrame& f) {
    if (frame_slot_.Put(f)) PostTo(this, [this] { deliverFrame(); });
  });
  updateControls();
}

RelightView::~RelightView() { renderer_.reset(); }

void RelightView::buildUi() {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  root->setSpacing(6);

  // Brush bar: groups of a label and its control, wrapped onto more rows in a narrow window.
  auto* brush = new FlowLayout(nullptr, 12);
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
  root->addLayout(brush);

  // The two images.
  auto* split = new QSplitter(Qt::Horizontal, this);
  canvas_ = new ImageView(split);
  canvas_->setCaption(tr("Incident light \u00b7 projector pattern p (paint here)"));
  canvas_->setPlaceholder(tr("No tensor yet.\nRun an acquisition or open a tensor file."));
  canvas_->setCursor(Qt::CrossCursor);
  canvas_->setOverlay([this](QPainter& p) { drawCanvasOverlay(p); });
  relit_view_ = new ImageView(split);
  relit_view_->setPlaceholder(tr("The relit image appears here."));
  split->addWidget(canvas_);
  split->addWidget(relit_view_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  root->addWidget(split, 1);

  // Display bar, wrapped as the brush bar.
  auto* display = new FlowLayout(nullptr, 12);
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
  root->addLayout(display);

  // Wiring.
  connect(canvas_, &ImageView::mousePressed, this, [this](const QPointF& p, Qt::MouseButtons b) {
    if (b & Qt::LeftButton) beginStroke(p);
  });
  connect(canvas_, &ImageView::mouseMoved, this, [this](const QPointF& p, Qt::MouseButtons b) {
    hover_ = true;
    hover_pos_ = p;
    if ((b & Qt::LeftButton) && pattern_.stroking()) continueStroke(p);
    canvas_->update();
  });
  connect(canvas_, &ImageView::mouseReleased, this, [this](const QPointF&) { endStroke(); });
  connect(canvas_, &ImageView::mouseLeft, this, [this] {
    hover_ = false;
    canvas_->update();
  });
  for (QSlider* s : {size_slider_, hardness_slider_, intensity_slider_})
    connect(s, &QSlider::valueChanged, this, [this] { readBrushControls(); });
  connect(eraser_button_, &QToolButton::toggled, this, [this] { readBrushControls(); });
  connect(colour_button_, &QToolButton::clicked, this, [this] {
    const QColor c = QColorDialog::getColor(colour_, this, tr("Colour of the painted light"));
    if (!c.isValid()) return;
    colour_ = c;
    colour_button_->setIcon(Swatch(c));
    readBrushControls();
  });
  connect(undo_button_, &QToolButton::clicked, this, &RelightView::undo);
  connect(redo_button_, &QToolButton::clicked, this, &RelightView::redo);
  connect(clear_button, &QToolButton::clicked, this, &RelightView::clearPattern);
  connect(load_button, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Load a pattern"), QString(), tr("Images (*.png *.jpg *.jpeg *.bmp *.exr)"));
    if (!path.isEmpty()) openPattern(path);
  });
  connect(paint_tile_combo_, &QComboBox::activated, this,
          [this](int i) { setPaintTile(paint_tile_combo_->itemData(i).toInt()); });
  connect(view_combo_, &QComboBox::activated, this,
          [this](int i) { setViewTile(view_combo_->itemData(i).toInt()); });
  connect(exposure_slider_, &QSlider::valueChanged, this, [this](int v) { setExposure(v / 10.0); });
  connect(curve_combo_, &QComboBox::activated, this, [this](int i) {
    setToneCurve(static_cast<ToneCurve>(curve_combo_->itemData(i).toInt()));
  });
  connect(dual_check_, &QCheckBox::toggled, this, &RelightView::setDual);
  connect(exr_button, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export the relit image"), QStringLiteral("relit.exr"), tr("OpenEXR (*.exr)"));
    QString error;
    if (!path.isEmpty())
      status_->setText(exportExr(path, &error) ? tr("Wrote %1").arg(path) : error);
  });
  connect(png_button, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export the relit image"), QStringLiteral("relit.png"), tr("PNG (*.png)"));
    QString error;
    if (!path.isEmpty())
      status_->setText(exportPng(path, &error) ? tr("Wrote %1").arg(path) : error);
  });
  auto* undo_key = new QShortcut(QKeySequence::Undo, this);
  undo_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(undo_key, &QShortcut::activated, this, &RelightView::undo);
  auto* redo_key = new QShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), this);
  redo_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(redo_key, &QShortcut::activated, this, &RelightView::redo);
  auto* smaller = new QShortcut(QKeySequence(Qt::Key_BracketLeft), this);
  smaller->setContext(Qt::WidgetWithChildrenShortcut);
  connect(smaller, &QShortcut::activated, this,
          [this] { size_slider_->setValue(size_slider_->value() - 1); });
  auto* larger = new QShortcut(QKeySequence(Qt::Key_BracketRight), this);
  larger->setContext(Qt::WidgetWithChildrenShortcut);
  connect(larger, &QShortcut::activated, this,
          [this] { size_slider_->setValue(size_slider_->value() + 1); });
  auto* eraser_key = new QShortcut(QKeySequence(Qt::Key_E), this);
  eraser_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(eraser_key, &QShortcut::activated, eraser_button_, &QToolButton::toggle);
  readBrushControls();
}

void RelightView::readBrushControls() {
  Brush b;
  b.radius_px = size_slider_->value();
  b.hardness = hardness_slider_->value() / 100.0;
  b.intensity = intensity_slider_->value() / 100.0;
  b.rgb[0] = colour_.redF();
  b.rgb[1] = colour_.greenF();
  b.rgb[2] = colour_.blueF();
  b.eraser = eraser_button_->isChecked();
  if (pattern_.width() > 0) pattern_.SetBrush(b);
  size_label_->setText(tr("%1 px").arg(size_slider_->value()));
  intensity_label_->setText(tr("%1 %").arg(intensity_slider_->value()));
  canvas_->update();
}

void RelightView::setBrush(const Brush& brush) {
  brush.Check();
  const QSignalBlocker b1(size_slider_), b2(hardness_slider_), b3(intensity_slider_),
      b4(eraser_button_);
  size_slider_->setValue(static_cast<int>(std::lround(brush.radius_px)));
  hardness_slider_->setValue(static_cast<int>(std::lround(brush.hardness * 100)));
  intensity_slider_->setValue(static_cast<int>(std::lround(brush.intensity * 100)));
  eraser_button_->setChecked(brush.eraser);
  colour_ = QColor::fromRgbF(float(brush.rgb[0]), float(brush.rgb[1]), float(brush.rgb[2]));
  colour_button_->setIcon(Swatch(colour_));
  if (pattern_.width() > 0) pattern_.SetBrush(brush);
  size_label_->setText(tr("%1 px").arg(size_slider_->value()));
  intensity_label_->setText(tr("%1 %").arg(intensity_slider_->value()));
}

void RelightView::setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor,
                            const ViewLayout& layout) {
  tensor_ = std::move(tensor);
  if (tensor_ && (layout.width != tensor_->width() || layout.height != tensor_->height()))
    layout_ = ViewLayout::Single(tensor_->width(), tensor_->height());
  else
    layout_ = layout;
  const bool new_pattern =
      tensor_ && (pattern_.width() != tensor_->width() || pattern_.height() != tensor_->height());
  if (new_pattern) {
    const Brush b = pattern_.width() > 0 ? pattern_.brush() : Brush{};
    pattern_ = LightPattern(tensor_->width(), tensor_->height());
    const core::Block all{0, 0, pattern_.width(), pattern_.height()};
    pattern_.Assign(all, core::Image::Constant(all.size(), 3, kAmbient));
    pattern_.ClearHistory();
    // A brush of about a twentieth of the image by default.
    size_slider_->setMaximum(std::max(8, std::min(pattern_.width(), pattern_.height()) / 2));
    Brush nb = b;
    nb.radius_px = std::max(1.5, std::min(pattern_.width(), pattern_.height()) / 16.0);
    setBrush(nb);
  }
  if (paint_tile_ >= layout_.views() || !layout_.tiled()) paint_tile_ = -1;
  if (view_tile_ >= layout_.views() || !layout_.tiled()) view_tile_ = -1;
  pattern_.SetClip(paintRegion());
  frame_ = RelitFrame{};
  renderer_->SetTensor(tensor_, pattern_.image());
  refreshCanvas(core::Block{0, 0, pattern_.width(), pattern_.height()});
  refreshRelit();
  updateControls();
  // Only a new pattern is news: a later tensor of the same size (a running acquisition's next
  // level) relights the pattern already announced.
  if (new_pattern) emit patternChanged(std::make_shared<const core::Image>(pattern_.image()));
}

core::Block RelightView::paintRegion() const {
  if (paint_tile_ >= 0 && paint_tile_ < layout_.views()) return layout_.tiles[size_t(paint_tile_)];
  return core::Block{0, 0, pattern_.width(), pattern_.height()};
}

core::Block RelightView::viewRegion() const {
  if (view_tile_ >= 0 && view_tile_ < layout_.views()) return layout_.tiles[size_t(view_tile_)];
  return core::Block{0, 0, layout_.width, layout_.height};
}

void RelightView::beginStroke(const QPointF& p) {
  if (!tensor_) return;
  pattern_.BeginStroke();
  submit(pattern_.StrokeTo(p.x(), p.y()));
}

void RelightView::continueStroke(const QPointF& p) {
  if (!tensor_ || !pattern_.stroking()) return;
  submit(pattern_.StrokeTo(p.x(), p.y()));
}

void RelightView::endStroke() {
  if (!pattern_.stroking()) return;
  pattern_.EndStroke();
  editFinished();
}

void RelightView::undo() {
  if (!tensor_) return;
  submit(pattern_.Undo());
  editFinished();
}

void RelightView::redo() {
  if (!tensor_) return;
  submit(pattern_.Redo());
  editFinished();
}

void RelightView::clearPattern() {
  if (!tensor_) return;
  submit(pattern_.Clear());
  editFinished();
}

void RelightView::assignPattern(const core::Block& region, const core::Image& values) {
  if (!tensor_) return;
  submit(pattern_.Assign(region, values));
  editFinished();
}

void RelightView::submit(const PatternDelta& d) {
  if (d.empty()) return;
  renderer_->SubmitDelta(d);
  refreshCanvas(d.block);
}

void RelightView::editFinished() {
  updateControls();
  emit patternChanged(std::make_shared<const core::Image>(pattern_.image()));
}

void RelightView::setPaintTile(int tile) {
  paint_tile_ = layout_.tiled() && tile >= 0 && tile < layout_.views() ? tile : -1;
  if (pattern_.width() > 0) pattern_.SetClip(paintRegion());
  updateControls();
  canvas_->update();
}

void RelightView::setViewTile(int tile) {
  view_tile_ = layout_.tiled() && tile >= 0 && tile < layout_.views() ? tile : -1;
  updateControls();
  refreshRelit();
}

void RelightView::setExposure(double stops) {
  exposure_stops_ = std::clamp(stops, -8.0, 8.0);
  const QSignalBlocker block(exposure_slider_);
  exposure_slider_->setValue(static_cast<int>(std::lround(exposure_stops_ * 10)));
  exposure_label_->setText(QString::asprintf("%+.1f EV", exposure_stops_));
  refreshRelit();
}

void RelightView::setToneCurve(ToneCurve curve) {
  curve_ = curve;
  const QSignalBlocker block(curve_combo_);
  curve_combo_->setCurrentIndex(curve_combo_->findData(int(curve)));
  refreshRelit();
}

void RelightView::setDual(bool dual) {
  if (dual == dual_) return;
  dual_ = dual;
  const QSignalBlocker block(dual_check_);
  dual_check_->setChecked(dual);
  renderer_->SetDual(dual);
}

ToneMapping RelightView::toneMapping() const {
  ToneMapping tm;
  tm.white = frame_.white;
  tm.exposure_stops = exposure_stops_;
  tm.curve = curve_;
  tm.srgb = true;
  return tm;
}

bool RelightView::upToDate() const { return frame_.generation >= renderer_->latest(); }

void RelightView::deliverFrame() {
  std::optional<RelitFrame> f = frame_slot_.Take();
  if (!f || f->generation < frame_.generation) return;  // stale
  frame_ = std::move(*f);
  refreshRelit();
  QString text =
      frame_.image ? tr("update %1 ms \u00b7 %2")
                         .arg(frame_.update_ms, 0, 'f', 1)
                         .arg(frame_.incremental ? tr("incremental (%1 merged)").arg(frame_.merged)
                                                 : tr("full render"))
                   : QString();
  status_->setText(text);
  emit relitUpdated(frame_.generation, frame_.update_ms, frame_.incremental);
}

void RelightView::refreshCanvas(const core::Block& region) {
  if (pattern_.width() <= 0 || !tensor_) {
    canvas_image_ = QImage();
    canvas_->setImage(canvas_image_);
    return;
  }
  ToneMapping drive;  // pattern values are projector drive levels: shown as they are
  drive.curve = ToneCurve::kLinear;
  drive.srgb = false;
  if (canvas_image_.width() != pattern_.width() || canvas_image_.height() != pattern_.height() ||
      region.size() == int64_t(pattern_.width()) * pattern_.height()) {
    canvas_image_ = ToQImage(pattern_.image(), pattern_.width(), pattern_.height(), drive);
  } else {
    const QImage patch =
        ToQImage(pattern_.image(), pattern_.width(), pattern_.height(), drive, region);
    QPainter p(&canvas_image_);
    p.drawImage(region.x, region.y, patch);
  }
  canvas_->setImage(canvas_image_);
}

void RelightView::refreshRelit() {
  if (!frame_.image || !tensor_) {
    relit_view_->setImage(QImage());
    relit_view_->setCaption(tr("Relit image"));
    return;
  }
  const core::Block view = viewRegion();
  relit_view_->setImage(
      ToQImage(*frame_.image, tensor_->width(), tensor_->height(), toneMapping(), view));
  const QString what = frame_.dual ? tr("Dual image p\u1d40T") : tr("Relit image T p");
  relit_view_->setCaption(what + QStringLiteral(" \u00b7 ") +
                          QString::fromStdString(layout_.ViewName(view_tile_)));
  if (layout_.tiled() && view_tile_ < 0) {
    const ViewLayout l = layout_;
    relit_view_->setOverlay([l](QPainter& p) {
      p.setPen(QPen(QColor(255, 255, 255, 70), 0));
      for (const core::Block& t : l.tiles) p.drawRect(QRectF(t.x, t.y, t.w, t.h));
    });
  } else {
    relit_view_->setOverlay(nullptr);
  }
}

void RelightView::drawCanvasOverlay(QPainter& p) const {
  if (pattern_.width() <= 0) return;
  if (layout_.tiled()) {
    p.setPen(QPen(QColor(255, 255, 255, 90), 0));
    for (const core::Block& t : layout_.tiles) p.drawRect(QRectF(t.x, t.y, t.w, t.h));
    if (paint_tile_ >= 0) {
      const core::Block t = layout_.tiles[size_t(paint_tile_)];
      QPainterPath outside;
      outside.addRect(QRectF(0, 0, pattern_.width(), pattern_.height()));
      QPainterPath inside;
      inside.addRect(QRectF(t.x, t.y, t.w, t.h));
      p.fillPath(outside.subtracted(inside), QColor(0, 0, 0, 110));
      QPen accent(Accent(), 0);
      accent.setCosmetic(true);
      accent.setWidthF(2);
      p.setPen(accent);
      p.drawRect(QRectF(t.x, t.y, t.w, t.h));
    }
  }
  if (hover_) {
    const double r = pattern_.brush().radius_px;
    QPen pen(pattern_.brush().eraser ? QColor(255, 120, 120) : QColor(255, 255, 255, 220));
    pen.setCosmetic(true);
    pen.setWidthF(1.5);
    p.setPen(pen);
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(hover_pos_, r, r);
    p.setPen(QPen(QColor(0, 0, 0, 160), 0));
    p.drawEllipse(hover_pos_, r + 0.6, r + 0.6);
  }
}

void RelightView::updateControls() {
  const bool have = tensor_ != nullptr;
  undo_button_->setEnabled(have && pattern_.CanUndo());
  redo_button_->setEnabled(have && pattern_.CanRedo());
  {
    const QSignalBlocker b1(paint_tile_combo_), b2(view_combo_);
    paint_tile_combo_->clear();
    view_combo_->clear();
    paint_tile_combo_->addItem(layout_.tiled() ? tr("All tiles") : tr("Whole image"), -1);
    view_combo_->addItem(layout_.tiled() ? tr("All 9 views") : tr("The camera view"), -1);
    if (layout_.tiled()) {
      for (int k = 0; k < layout_.views(); ++k) {
        paint_tile_combo_->addItem(tr("Projector tile %1").arg(k + 1), k);
        view_combo_->addItem(tr("View %1 (row %2, col %3)")
                                 .arg(k + 1)
                                 .arg(k / layout_.cols + 1)
                                 .arg(k % layout_.cols + 1),
                             k);
      }
    }
    paint_tile_combo_->setCurrentIndex(paint_tile_combo_->findData(paint_tile_));
    view_combo_->setCurrentIndex(view_combo_->findData(view_tile_));
  }
  paint_tile_combo_->setEnabled(layout_.tiled());
  view_combo_->setEnabled(layout_.tiled());
  exposure_label_->setText(QString::asprintf("%+.1f EV", exposure_stops_));
  for (QWidget* w : std::initializer_list<QWidget*>{
           size_slider_, hardness_slider_, intensity_slider_, colour_button_, eraser_button_,
           exposure_slider_, curve_combo_, dual_check_})
    w->setEnabled(have);
}

bool RelightView::openPattern(const QString& path) {
  QString error;
  if (loadPattern(path, &error)) return true;
  status_->setText(error);
  ShowFileWarning(this, tr("Cannot load the pattern"),
                  tr("Cannot load %1 as the light pattern:\n\n%2\n\nThe pattern painted before is kept.")
                      .arg(path, error));
  return false;
}

bool RelightView::loadPattern(const QString& path, QString* error) {
  if (!tensor_) {
    if (error) *error = tr("There is no tensor to relight yet.");
    return false;
  }
  QImage img;
  QString reason;  // the image reader's, when it fails
  try {
    if (path.endsWith(QStringLiteral(".exr"), Qt::CaseInsensitive)) {
      const core::ImageFile f = core::ReadImageFile(path.toStdString());
      ToneMapping drive;
      drive.srgb = false;
      img = ToQImage(f.pixels, f.width, f.height, drive);
    } else {
      QImageReader reader(path);
      img = reader.read();
      if (img.isNull()) reason = reader.errorString();
    }
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  if (img.isNull()) {
    if (error)
      *error = reason.isEmpty() ? tr("Cannot read %1 as an image (PNG, JPEG, BMP or EXR).").arg(path)
                                : tr("Cannot read %1 as an image (PNG, JPEG, BMP or EXR): %2.").arg(path, reason);
    return false;
  }
  const core::Block region = paintRegion();
  const QImage scaled =
      img.convertToFormat(QImage::Format_RGB32)
          .scaled(region.w, region.h, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
  core::Image values(region.size(), 3);
  for (int y = 0; y < region.h; ++y) {
    const auto* line = reinterpret_cast<const QRgb*>(scaled.constScanLine(y));
    for (int x = 0; x < region.w; ++x) {
      const int64_t q = int64_t(y) * region.w + x;
      values(q, 0) = qRed(line[x]) / 255.0;
      values(q, 1) = qGreen(line[x]) / 255.0;
      values(q, 2) = qBlue(line[x]) / 255.0;
    }
  }
  assignPattern(region, values);
  status_->setText(tr("Pattern loaded from %1").arg(QFileInfo(path).fileName()));
  return true;
}

bool RelightView::exportExr(const QString& path, QString* error) const {
  if (!frame_.image || !tensor_) {
    if (error) *error = tr("There is no relit image to export.");
    return false;
  }
  const core::Block view = viewRegion();
  core::ImageFile f;
  f.width = view.w;
  f.height = view.h;
  f.pixels = CropImage(*frame_.image, tensor_->width(), view);
  try {
    core::WriteExr(path.toStdString(), f);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  return true;
}

bool RelightView::exportPng(const QString& path, QString* error) const {
  if (!frame_.image || !tensor_) {
    if (error) *error = tr("There is no relit image to export.");
    return false;
  }
  const core::Block view = viewRegion();
  core::ImageFile f;
  f.width = view.w;
  f.height = view.h;
  f.pixels = ToneMapped(CropImage(*frame_.image, tensor_->width(), view), toneMapping());
  try {
    core::WritePng(path.toStdString(), f);
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  return true;
}

}  // namespace sp::ui
