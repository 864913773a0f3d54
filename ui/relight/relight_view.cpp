#include "ui/relight/relight_view.h"

#include <QFileDialog>
#include <QFileInfo>
#include <QPainter>
#include <QPainterPath>
#include <QShortcut>
#include <QSplitter>
#include <QVBoxLayout>
#include <algorithm>
#include <exception>

#include "core/io/image_file.h"
#include "ui/common/file_warning.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/relight/pattern_image.h"
#include "ui/relight/relight_bars.h"

namespace sp::ui {

namespace {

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

  brush_bar_ = new BrushBar(this);
  root->addWidget(brush_bar_);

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

  display_bar_ = new DisplayBar(this);
  root->addWidget(display_bar_);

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
  connect(brush_bar_, &BrushBar::brushChanged, this, &RelightView::readBrushControls);
  connect(brush_bar_, &BrushBar::undoClicked, this, &RelightView::undo);
  connect(brush_bar_, &BrushBar::redoClicked, this, &RelightView::redo);
  connect(brush_bar_, &BrushBar::clearClicked, this, &RelightView::clearPattern);
  connect(brush_bar_, &BrushBar::loadClicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Load a pattern"), QString(), tr("Images (*.png *.jpg *.jpeg *.bmp *.exr)"));
    if (!path.isEmpty()) openPattern(path);
  });
  connect(brush_bar_, &BrushBar::paintTileChosen, this, &RelightView::setPaintTile);
  connect(display_bar_, &DisplayBar::viewChosen, this, &RelightView::setViewTile);
  connect(display_bar_, &DisplayBar::exposureChanged, this, &RelightView::setExposure);
  connect(display_bar_, &DisplayBar::toneCurveChosen, this, &RelightView::setToneCurve);
  connect(display_bar_, &DisplayBar::dualToggled, this, &RelightView::setDual);
  connect(display_bar_, &DisplayBar::exportExrClicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export the relit image"), QStringLiteral("relit.exr"), tr("OpenEXR (*.exr)"));
    QString error;
    if (!path.isEmpty())
      display_bar_->setStatus(exportExr(path, &error) ? tr("Wrote %1").arg(path) : error);
  });
  connect(display_bar_, &DisplayBar::exportPngClicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(
        this, tr("Export the relit image"), QStringLiteral("relit.png"), tr("PNG (*.png)"));
    QString error;
    if (!path.isEmpty())
      display_bar_->setStatus(exportPng(path, &error) ? tr("Wrote %1").arg(path) : error);
  });
  auto* undo_key = new QShortcut(QKeySequence::Undo, this);
  undo_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(undo_key, &QShortcut::activated, this, &RelightView::undo);
  auto* redo_key = new QShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), this);
  redo_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(redo_key, &QShortcut::activated, this, &RelightView::redo);
  auto* smaller = new QShortcut(QKeySequence(Qt::Key_BracketLeft), this);
  smaller->setContext(Qt::WidgetWithChildrenShortcut);
  connect(smaller, &QShortcut::activated, this, [this] { brush_bar_->stepRadius(-1); });
  auto* larger = new QShortcut(QKeySequence(Qt::Key_BracketRight), this);
  larger->setContext(Qt::WidgetWithChildrenShortcut);
  connect(larger, &QShortcut::activated, this, [this] { brush_bar_->stepRadius(1); });
  auto* eraser_key = new QShortcut(QKeySequence(Qt::Key_E), this);
  eraser_key->setContext(Qt::WidgetWithChildrenShortcut);
  connect(eraser_key, &QShortcut::activated, brush_bar_, &BrushBar::toggleEraser);
  readBrushControls();
}

void RelightView::readBrushControls() {
  if (pattern_.width() > 0) pattern_.SetBrush(brush_bar_->brush());
  canvas_->update();
}

void RelightView::setBrush(const Brush& brush) {
  brush.Check();
  brush_bar_->setBrush(brush);
  if (pattern_.width() > 0) pattern_.SetBrush(brush);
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
    brush_bar_->setMaxRadius(std::max(8, std::min(pattern_.width(), pattern_.height()) / 2));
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
  display_bar_->setExposure(exposure_stops_);
  refreshRelit();
}

void RelightView::setToneCurve(ToneCurve curve) {
  curve_ = curve;
  display_bar_->setToneCurve(curve);
  refreshRelit();
}

void RelightView::setDual(bool dual) {
  if (dual == dual_) return;
  dual_ = dual;
  display_bar_->setDual(dual);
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
  display_bar_->setStatus(text);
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
  brush_bar_->setHistory(have && pattern_.CanUndo(), have && pattern_.CanRedo());
  brush_bar_->setTiles(layout_, paint_tile_);
  display_bar_->setViews(layout_, view_tile_);
  display_bar_->setExposure(exposure_stops_);
  brush_bar_->setBrushEnabled(have);
  display_bar_->setRenderEnabled(have);
}

bool RelightView::openPattern(const QString& path) {
  QString error;
  if (loadPattern(path, &error)) return true;
  display_bar_->setStatus(error);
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
  const core::Block region = paintRegion();
  core::Image values;
  if (!ReadPatternImage(path, region.w, region.h, &values, error)) return false;
  assignPattern(region, values);
  display_bar_->setStatus(tr("Pattern loaded from %1").arg(QFileInfo(path).fileName()));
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
