#include "ui/image/image_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "ui/image/palette.h"

namespace sp::ui {

ImageView::ImageView(QWidget* parent) : QWidget(parent) {
  setMouseTracking(true);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void ImageView::setImage(const QImage& image) {
  image_ = image;
  update();
}

void ImageView::setCaption(const QString& caption) {
  caption_ = caption;
  update();
}

void ImageView::setPlaceholder(const QString& text) {
  placeholder_ = text;
  update();
}

void ImageView::setOverlay(Overlay overlay) {
  overlay_ = std::move(overlay);
  update();
}

QSize ImageView::sizeHint() const { return QSize(320, 320); }
QSize ImageView::minimumSizeHint() const { return QSize(120, 100); }

QRectF ImageView::imageRect() const {
  if (image_.isNull()) return QRectF();
  const QRectF area = QRectF(rect()).adjusted(4, caption_.isEmpty() ? 4 : 22, -4, -4);
  double scale = std::min(area.width() / image_.width(), area.height() / image_.height());
  // Whole-number zoom keeps the pixels of a small ray image square and crisp.
  if (scale >= 2) scale = std::floor(scale);
  const double w = image_.width() * scale, h = image_.height() * scale;
  return QRectF(area.center().x() - w / 2, area.center().y() - h / 2, w, h);
}

QTransform ImageView::imageToWidget() const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return QTransform();
  return QTransform::fromTranslate(r.x(), r.y())
      .scale(r.width() / image_.width(), r.height() / image_.height());
}

QPointF ImageView::toImage(const QPointF& widget_pos) const {
  return imageToWidget().inverted().map(widget_pos);
}

void ImageView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), ViewBackground());
  if (!caption_.isEmpty()) {
    p.setPen(ViewText());
    QFont f = font();
    f.setBold(true);
    p.setFont(f);
    p.drawText(QRectF(8, 2, width() - 16, 20), Qt::AlignLeft | Qt::AlignVCenter, caption_);
  }
  if (image_.isNull()) {
    p.setPen(ViewText().darker(140));
    p.drawText(rect().adjusted(12, 12, -12, -12), Qt::AlignCenter | Qt::TextWordWrap, placeholder_);
    return;
  }
  const QRectF r = imageRect();
  const bool smooth = r.width() < image_.width() || r.width() / image_.width() < 2;
  p.setRenderHint(QPainter::SmoothPixmapTransform, smooth);
  p.drawImage(r, image_);
  p.setPen(QColor(0, 0, 0, 160));
  p.drawRect(r.adjusted(-0.5, -0.5, 0.5, 0.5));
  if (overlay_) {
    p.save();
    p.setClipRect(r.adjusted(-1, -1, 1, 1));
    p.setTransform(imageToWidget(), true);
    p.setRenderHint(QPainter::Antialiasing);
    overlay_(p);
    p.restore();
  }
}

void ImageView::mousePressEvent(QMouseEvent* e) {
  emit mousePressed(toImage(e->position()), e->buttons());
}
void ImageView::mouseMoveEvent(QMouseEvent* e) {
  emit mouseMoved(toImage(e->position()), e->buttons());
}
void ImageView::mouseReleaseEvent(QMouseEvent* e) { emit mouseReleased(toImage(e->position())); }
void ImageView::leaveEvent(QEvent*) { emit mouseLeft(); }

}  // namespace sp::ui
