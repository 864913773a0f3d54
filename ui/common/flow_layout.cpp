#include "ui/common/flow_layout.h"

#include <QHBoxLayout>
#include <algorithm>
#include <vector>

namespace sp::ui {

FlowLayout::FlowLayout(QWidget* parent, int spacing, int row_spacing)
    : QLayout(parent), spacing_(spacing), row_spacing_(row_spacing) {
  setContentsMargins(0, 0, 0, 0);
}

FlowLayout::~FlowLayout() {
  while (QLayoutItem* item = takeAt(0)) delete item;
}

void FlowLayout::addItem(QLayoutItem* item) { items_.append(item); }

QLayoutItem* FlowLayout::itemAt(int index) const {
  return index >= 0 && index < items_.size() ? items_.at(index) : nullptr;
}

QLayoutItem* FlowLayout::takeAt(int index) {
  return index >= 0 && index < items_.size() ? items_.takeAt(index) : nullptr;
}

int FlowLayout::heightForWidth(int width) const { return Arrange(QRect(0, 0, width, 0), false); }

QSize FlowLayout::minimumSize() const {
  QSize size;
  for (const QLayoutItem* item : items_)
    if (!item->isEmpty()) size = size.expandedTo(item->minimumSize());
  const QMargins m = contentsMargins();
  return size + QSize(m.left() + m.right(), m.top() + m.bottom());
}

QSize FlowLayout::sizeHint() const {
  // One row: the width that needs no wrapping.
  int width = 0, height = 0, visible = 0;
  for (const QLayoutItem* item : items_) {
    if (item->isEmpty()) continue;
    const QSize s = item->sizeHint();
    width += s.width() + (visible++ > 0 ? spacing_ : 0);
    height = std::max(height, s.height());
  }
  const QMargins m = contentsMargins();
  return QSize(width + m.left() + m.right(), height + m.top() + m.bottom());
}

void FlowLayout::setGeometry(const QRect& rect) {
  QLayout::setGeometry(rect);
  Arrange(rect, true);
}

int FlowLayout::Arrange(const QRect& rect, bool apply) const {
  const QRect area = rect.marginsRemoved(contentsMargins());
  // Rows first (which items share a line), so each row's items can be centred on its height.
  struct Row {
    int first = 0, end = 0, height = 0;
  };
  std::vector<Row> rows;
  int x = 0;
  for (int i = 0; i < items_.size(); ++i) {
    const QLayoutItem* item = items_.at(i);
    if (item->isEmpty()) continue;
    const QSize s = item->sizeHint()
                        .boundedTo(QSize(std::max(area.width(), 1), QWIDGETSIZE_MAX))
                        .expandedTo(item->minimumSize());
    if (rows.empty() || (x > 0 && x + spacing_ + s.width() > area.width())) {
      rows.push_back({i, i + 1, s.height()});
      x = s.width();
    } else {
      x += spacing_ + s.width();
      rows.back().end = i + 1;
      rows.back().height = std::max(rows.back().height, s.height());
    }
  }
  int y = area.y();
  for (const Row& row : rows) {
    if (apply) {
      int left = area.x();
      for (int i = row.first; i < row.end; ++i) {
        QLayoutItem* item = items_.at(i);
        if (item->isEmpty()) continue;
        const QSize s = item->sizeHint()
                            .boundedTo(QSize(std::max(area.width(), 1), QWIDGETSIZE_MAX))
                            .expandedTo(item->minimumSize());
        item->setGeometry(QRect(QPoint(left, y + (row.height - s.height()) / 2), s));
        left += s.width() + spacing_;
      }
    }
    y += row.height + row_spacing_;
  }
  if (!rows.empty()) y -= row_spacing_;
  const QMargins m = contentsMargins();
  return y - area.y() + m.top() + m.bottom();
}

QWidget* FlowGroup(QWidget* parent, const QList<QWidget*>& widgets) {
  auto* group = new QWidget(parent);
  auto* row = new QHBoxLayout(group);
  row->setContentsMargins(0, 0, 0, 0);
  row->setSpacing(6);
  for (QWidget* w : widgets) row->addWidget(w);
  return group;
}

}  // namespace sp::ui
