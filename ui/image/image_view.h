#pragma once

#include <QImage>
#include <QString>
#include <QTransform>
#include <QWidget>
#include <functional>

namespace sp::ui {

// Shows an image scaled to fit (aspect kept; whole-number zoom and crisp pixels for small
// ray images, smooth scaling for large ones) on a dark background, with a caption, an optional
// overlay drawn in image coordinates, and mouse events reported in image pixels.
//
//   ImageView v;
//   v.setImage(ToQImage(relit, w, h, tm));
//   v.setOverlay([](QPainter& p) { p.drawRect(...); });   // painter maps image pixels
//   connect(&v, &ImageView::mouseMoved, ...);              // (x, y) in image pixels
//
// GUI thread only.
class ImageView : public QWidget {
  Q_OBJECT

 public:
  using Overlay = std::function<void(QPainter& painter)>;

  explicit ImageView(QWidget* parent = nullptr);

  void setImage(const QImage& image);
  const QImage& image() const { return image_; }
  void setCaption(const QString& caption);
  // Text shown when there is no image.
  void setPlaceholder(const QString& text);
  // Drawn after the image with a painter whose coordinates are image pixels.
  void setOverlay(Overlay overlay);
  // Where the image is drawn in the widget, and the mapping from image pixels to the widget.
  QRectF imageRect() const;
  QTransform imageToWidget() const;
  QPointF toImage(const QPointF& widget_pos) const;
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 signals:
  void mousePressed(const QPointF& image_pos, Qt::MouseButtons buttons);
  void mouseMoved(const QPointF& image_pos, Qt::MouseButtons buttons);
  void mouseReleased(const QPointF& image_pos);
  void mouseLeft();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  QImage image_;
  QString caption_;
  QString placeholder_;
  Overlay overlay_;
};

}  // namespace sp::ui
