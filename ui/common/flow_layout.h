#pragma once

#include <QLayout>
#include <QList>
#include <QWidget>

namespace sp::ui {

// Lays its items out left to right and starts a new row when the next item would pass the
// right edge, so a tool bar of labelled controls stays whole (no label cut, nothing drawn over
// its neighbour) in a narrow window: it takes as many rows as its width needs. Its minimum width
// is its widest item's; its height follows its width (heightForWidth).
//
//   auto* bar = new FlowLayout;
//   bar->addWidget(FlowGroup(this, {new QLabel(tr("Size")), slider, value}));  // kept together
//   root->addLayout(bar);
class FlowLayout : public QLayout {
 public:
  explicit FlowLayout(QWidget* parent = nullptr, int spacing = 6, int row_spacing = 4);
  ~FlowLayout() override;

  void addItem(QLayoutItem* item) override;
  int count() const override { return int(items_.size()); }
  QLayoutItem* itemAt(int index) const override;
  QLayoutItem* takeAt(int index) override;

  Qt::Orientations expandingDirections() const override { return {}; }
  bool hasHeightForWidth() const override { return true; }
  int heightForWidth(int width) const override;
  QSize minimumSize() const override;
  QSize sizeHint() const override;
  void setGeometry(const QRect& rect) override;

 private:
  // Places the items in `rect` (or only measures, when `apply` is false); returns the height used.
  int Arrange(const QRect& rect, bool apply) const;

  QList<QLayoutItem*> items_;
  int spacing_;
  int row_spacing_;
};

// A row of widgets that a FlowLayout keeps on one line (a label and its control, say): a
// widget of `parent` holding them in a tight horizontal layout.
QWidget* FlowGroup(QWidget* parent, const QList<QWidget*>& widgets);

}  // namespace sp::ui
