#include "ui/hierarchy/hierarchy_view.h"

#include <QCheckBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QSpinBox>
#include <QSplitter>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "ui/hierarchy/level_bars.h"
#include "ui/image/image_view.h"
#include "ui/image/palette.h"
#include "ui/image/tone_map.h"

namespace sp::ui {

struct HierarchyView::TensorSummary {
  std::shared_ptr<const core::HierarchicalTensor> tensor;
  std::vector<LevelCounts> counts;
  core::Image flood;  // T 1
  double white = 1;
};

namespace {

// A factor over its block (block-local, row-major), scaled so its largest magnitude is white.
QImage FactorImage(const core::Image& factor, const core::Block& block) {
  ToneMapping tm;
  tm.white = std::max(1e-300, factor.cwiseAbs().maxCoeff());
  tm.curve = ToneCurve::kLinear;
  return ToQImage(factor.cwiseAbs(), block.w, block.h, tm);
}

QColor Mix(const QColor& a, const QColor& b, double t) {
  auto mix = [t](float x, float y) { return float(double(x) * (1 - t) + double(y) * t); };
  return QColor::fromRgbF(mix(a.redF(), b.redF()), mix(a.greenF(), b.greenF()),
                          mix(a.blueF(), b.blueF()));
}

}  // namespace

HierarchyView::HierarchyView(QWidget* parent) : QWidget(parent) {
  RegisterMetaTypes();
  buildUi();
}

HierarchyView::~HierarchyView() = default;

void HierarchyView::buildUi() {
  auto* root = new QVBoxLayout(this);
  root->setContentsMargins(6, 6, 6, 6);
  auto* vsplit = new QSplitter(Qt::Vertical, this);
  root->addWidget(vsplit);

  // Row 1: Fig. 9 bars and the scanline picker.
  auto* top = new QSplitter(Qt::Horizontal, vsplit);
  auto* bars_box = new QWidget(top);
  auto* bars_layout = new QVBoxLayout(bars_box);
  bars_layout->setContentsMargins(0, 0, 0, 0);
  bars_ = new LevelBars(bars_box);
  bars_layout->addWidget(bars_, 1);
  percent_check_ = new QCheckBox(tr("Share of each level (as in the paper's Fig. 9)"), bars_box);
  percent_check_->setChecked(true);
  bars_layout->addWidget(percent_check_);
  auto* picker_box = new QWidget(top);
  auto* picker_layout = new QVBoxLayout(picker_box);
  picker_layout->setContentsMargins(0, 0, 0, 0);
  picker_ = new ImageView(picker_box);
  picker_->setCaption(tr("Floodlit image T 1 \u00b7 click to choose the scanline"));
  picker_->setPlaceholder(tr("No tensor yet.\nRun an acquisition or open a tensor file."));
  picker_->setCursor(Qt::CrossCursor);
  picker_->setOverlay([this](QPainter& p) { drawPickerOverlay(p); });
  picker_layout->addWidget(picker_, 1);
  auto* line_row = new QHBoxLayout;
  line_row->addWidget(new QLabel(tr("Scanline y"), picker_box));
  line_spin_ = new QSpinBox(picker_box);
  line_spin_->setRange(0, 0);
  line_row->addWidget(line_spin_);
  line_row->addStretch(1);
  picker_layout->addLayout(line_row);
  top->addWidget(bars_box);
  top->addWidget(picker_box);
  top->setStretchFactor(0, 3);
  top->setStretchFactor(1, 2);

  // Row 2: the slice of T and the leaf-level map.
  auto* maps = new QSplitter(Qt::Horizontal, vsplit);
  value_map_ = new ImageView(maps);
  value_map_->setCaption(tr("T on the scanline (log scale): rows camera x, columns projector x"));
  value_map_->setOverlay([this](QPainter& p) { drawMapOverlay(p, false); });
  auto* level_box = new QWidget(maps);
  auto* level_layout = new QVBoxLayout(level_box);
  level_layout->setContentsMargins(0, 0, 0, 0);
  level_map_ = new ImageView(level_box);
  level_map_->setCaption(tr("Level at which each block became a leaf \u00b7 click a block"));
  level_map_->setCursor(Qt::PointingHandCursor);
  level_map_->setOverlay([this](QPainter& p) { drawMapOverlay(p, true); });
  level_layout->addWidget(level_map_, 1);
  legend_ = new QLabel(level_box);
  legend_->setTextFormat(Qt::RichText);
  legend_->setWordWrap(true);
  level_layout->addWidget(legend_);
  maps->addWidget(value_map_);
  maps->addWidget(level_box);

  // Row 3: the node inspector.
  auto* inspector = new QWidget(vsplit);
  auto* ins = new QHBoxLayout(inspector);
  ins->setContentsMargins(0, 0, 0, 0);
  info_ = new QLabel(tr("Click a block of the level map to inspect its node."), inspector);
  info_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  info_->setWordWrap(true);
  info_->setMinimumWidth(240);
  info_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  u_view_ = new ImageView(inspector);
  u_view_->setCaption(tr("c = u over camera block a"));
  v_view_ = new ImageView(inspector);
  v_view_->setCaption(tr("r = v over projector block b"));
  ins->addWidget(info_);
  ins->addWidget(u_view_, 1);
  ins->addWidget(v_view_, 1);
  vsplit->addWidget(top);
  vsplit->addWidget(maps);
  vsplit->addWidget(inspector);
  vsplit->setStretchFactor(0, 3);
  vsplit->setStretchFactor(1, 4);
  vsplit->setStretchFactor(2, 2);

  connect(percent_check_, &QCheckBox::toggled, bars_, &LevelBars::setPercent);
  connect(line_spin_, qOverload<int>(&QSpinBox::valueChanged), this, &HierarchyView::setScanline);
  auto pick = [this](const QPointF& p, Qt::MouseButtons b) {
    if ((b & Qt::LeftButton) && tensor_)
      setScanline(std::clamp(static_cast<int>(std::floor(p.y())), 0, tensor_->height() - 1));
  };
  connect(picker_, &ImageView::mousePressed, this, pick);
  connect(picker_, &ImageView::mouseMoved, this, pick);
  auto click = [this](const QPointF& p, Qt::MouseButtons b) {
    if (!(b & Qt::LeftButton) || !slice_) return;
    selectNode(
        slice_->NodeAt(static_cast<int>(std::floor(p.y())), static_cast<int>(std::floor(p.x()))));
  };
  connect(level_map_, &ImageView::mousePressed, this, click);
  connect(value_map_, &ImageView::mousePressed, this, click);
}

void HierarchyView::setTensor(std::shared_ptr<const core::HierarchicalTensor> tensor) {
  // A later tensor of the same run (a live level snapshot) numbers the nodes it shares with
  // the earlier one alike: keep the inspected node.
  const int32_t keep = tensor && tensor_ && tensor->width() == tensor_->width() &&
                               tensor->height() == tensor_->height()
                           ? selected_
                           : -1;
  tensor_ = std::move(tensor);
  selected_ = -1;
  counts_ready_ = false;
  slice_.reset();
  info_->setText(tr("Click a block of the level map to inspect its node."));
  u_view_->setImage(QImage());
  v_view_->setImage(QImage());
  if (!tensor_) {
    bars_->setCounts({});
    picker_->setImage(QImage());
    value_map_->setImage(QImage());
    level_map_->setImage(QImage());
    return;
  }
  {
    const QSignalBlocker block(line_spin_);
    line_spin_->setRange(0, tensor_->height() - 1);
    scanline_ =
        std::clamp(scanline_ > 0 ? scanline_ : tensor_->height() / 2, 0, tensor_->height() - 1);
    line_spin_->setValue(scanline_);
  }
  if (keep >= 0) selectNode(keep);
  auto t = tensor_;
  summary_worker_.Submit([this, t](uint64_t gen) {
    auto s = std::make_shared<TensorSummary>();
    s->tensor = t;
    s->counts = CountNodesByLevel(*t);
    s->flood = t->Render(core::Image::Ones(t->rays(), 1));
    s->white = WhiteReference(s->flood);
    PostTo(this, [this, gen, s] {
      if (!summary_worker_.IsStale(gen) && s->tensor == tensor_) showSummary(s);
    });
  });
  requestSlice();
}

void HierarchyView::showSummary(std::shared_ptr<const TensorSummary> s) {
  bars_->setCounts(s->counts);
  // Leaf colours span the levels that hold leaves: the deepest level of a running
  // acquisition's tensor holds only unresolved nodes, which have a colour of their own.
  max_level_ = 0;
  for (const LevelCounts& c : s->counts)
    if (c.rank1 + c.empty + c.pixel > 0) max_level_ = std::max(max_level_, c.level);
  ToneMapping tm;
  tm.white = s->white;
  tm.curve = ToneCurve::kReinhard;
  picker_->setImage(ToQImage(s->flood, s->tensor->width(), s->tensor->height(), tm));
  counts_ready_ = true;
  updateLegend();
  if (slice_) showSlice(slice_);  // recolour with the final level range
  emit countsShown();
}

void HierarchyView::setScanline(int y) {
  if (!tensor_) return;
  y = std::clamp(y, 0, tensor_->height() - 1);
  if (y == scanline_ && slice_ && slice_->y == y) return;
  scanline_ = y;
  {
    const QSignalBlocker block(line_spin_);
    line_spin_->setValue(y);
  }
  picker_->update();
  requestSlice();
}

bool HierarchyView::sliceUpToDate() const {
  return slice_ && tensor_ && slice_->y == scanline_ && !slice_worker_.busy();
}

void HierarchyView::requestSlice() {
  if (!tensor_) return;
  auto t = tensor_;
  const int y = scanline_;
  slice_worker_.Submit([this, t, y](uint64_t gen) {
    auto s = std::make_shared<const ScanlineSlice>(SliceScanline(*t, y));
    PostTo(this, [this, gen, t, s] {
      if (!slice_worker_.IsStale(gen) && t == tensor_) showSlice(s);
    });
  });
}

void HierarchyView::showSlice(std::shared_ptr<const ScanlineSlice> s) {
  slice_ = std::move(s);
  const int W = slice_->width;
  // Row (c): the slice's values on a log scale.
  ToneMapping tm;
  tm.white = std::max(1e-300, slice_->value.maxCoeff());
  tm.curve = ToneCurve::kLog;
  value_map_->setImage(ToQImage(slice_->value, W, W, tm));
  // Row (d): the level of each entry's leaf; empty leaves greyed, unresolved rose.
  int max_level = max_level_;
  for (const SliceRect& r : slice_->rects)
    if (tensor_->node(r.node).kind != core::NodeKind::kUnresolved)
      max_level = std::max(max_level, tensor_->node(r.node).level);
  QImage levels(W, W, QImage::Format_RGB32);
  levels.fill(ViewBackground());
  QPainter p(&levels);
  for (const SliceRect& r : slice_->rects) {
    const core::Node& n = tensor_->node(r.node);
    QColor c = LevelColour(n.level, max_level + 1);
    if (n.kind == core::NodeKind::kEmpty) c = Mix(c, QColor(0x50, 0x52, 0x58), 0.75);
    if (n.kind == core::NodeKind::kUnresolved) c = NodeKindColour(core::NodeKind::kUnresolved);
    p.fillRect(QRect(r.proj_x, r.cam_x, r.proj_w, r.cam_w), c);
  }
  p.end();
  level_map_->setImage(levels);
  level_map_->setCaption(
      tr("Level at which each block became a leaf \u00b7 scanline y = %1 \u00b7 click a block")
          .arg(slice_->y));
  value_map_->setCaption(
      tr("T on scanline y = %1 (log scale): rows camera x, columns projector x").arg(slice_->y));
  updateLegend();
  emit sliceShown(slice_->y);
}

void HierarchyView::updateLegend() {
  QString html = tr("<span style='color:#888'>leaf level:</span> ");
  const int levels = max_level_ + 1;
  for (int l = 0; l <= max_level_; ++l)
    html +=
        QStringLiteral("<span style='background-color:%1'>&nbsp;&nbsp;&nbsp;</span>&nbsp;%2&nbsp; ")
            .arg(LevelColour(l, levels).name())
            .arg(l);
  html +=
      tr("&nbsp; <span style='background-color:%1'>&nbsp;&nbsp;&nbsp;</span>&nbsp;empty (greyed)")
          .arg(Mix(LevelColour(levels / 2, levels), QColor(0x50, 0x52, 0x58), 0.75).name());
  html += tr("&nbsp; <span style='background-color:%1'>&nbsp;&nbsp;&nbsp;</span>&nbsp;unresolved")
              .arg(NodeKindColour(core::NodeKind::kUnresolved).name());
  legend_->setText(html);
}

void HierarchyView::drawPickerOverlay(QPainter& p) const {
  if (!tensor_) return;
  QPen pen(Accent(), 0);
  pen.setCosmetic(true);
  pen.setWidthF(2);
  p.setPen(pen);
  p.drawLine(QPointF(0, scanline_ + 0.5), QPointF(tensor_->width(), scanline_ + 0.5));
}

void HierarchyView::drawMapOverlay(QPainter& p, bool level_map) const {
  if (!slice_ || !tensor_) return;
  const int W = slice_->width;
  // Block outlines, thin; the selected node's blocks in the accent colour.
  if (level_map) {
    QPen pen(QColor(0, 0, 0, W > 96 ? 60 : 110), 0);
    pen.setCosmetic(true);
    p.setPen(pen);
    p.setBrush(Qt::NoBrush);
    for (const SliceRect& r : slice_->rects)
      if (r.cam_w * r.proj_w > 1) p.drawRect(QRectF(r.proj_x, r.cam_x, r.proj_w, r.cam_w));
  }
  if (selected_ >= 0) {
    QPen pen(level_map ? QColor(255, 255, 255) : Accent(), 0);
    pen.setCosmetic(true);
    pen.setWidthF(2);
    p.setPen(pen);
    for (const SliceRect& r : slice_->rects)
      if (r.node == selected_) p.drawRect(QRectF(r.proj_x, r.cam_x, r.proj_w, r.cam_w));
  }
}

void HierarchyView::selectNode(int32_t node) {
  if (!tensor_ || node < 0 || size_t(node) >= tensor_->nodes().size()) return;
  selected_ = node;
  const core::Node& n = tensor_->node(node);
  const core::Block& a = tensor_->tree().block(n.a);
  const core::Block& b = tensor_->tree().block(n.b);
  info_->setText(QString::fromStdString(DescribeNode(*tensor_, node)));
  const bool factored =
      (n.kind == core::NodeKind::kRank1 || n.kind == core::NodeKind::kUnresolved) && n.factor >= 0;
  if (factored) {
    u_view_->setImage(FactorImage(tensor_->U(node), a));
    v_view_->setImage(FactorImage(tensor_->V(node), b));
  } else {
    u_view_->setImage(QImage());
    v_view_->setImage(QImage());
  }
  const QString none = n.kind == core::NodeKind::kEmpty   ? tr("empty leaf: no factors")
                       : n.kind == core::NodeKind::kPixel ? tr("pixel leaf: one value")
                                                          : tr("no factors");
  u_view_->setPlaceholder(none);
  v_view_->setPlaceholder(none);
  u_view_->setCaption(
      tr("c = u over camera block a: %1\u00d7%2 at (%3, %4)").arg(a.w).arg(a.h).arg(a.x).arg(a.y));
  v_view_->setCaption(tr("r = v over projector block b: %1\u00d7%2 at (%3, %4)")
                          .arg(b.w)
                          .arg(b.h)
                          .arg(b.x)
                          .arg(b.y));
  value_map_->update();
  level_map_->update();
  emit nodeSelected(node);
}

}  // namespace sp::ui
