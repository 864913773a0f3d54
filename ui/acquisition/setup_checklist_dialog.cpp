#include "ui/acquisition/setup_checklist_dialog.h"

#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QVBoxLayout>

namespace sp::ui {

SetupChecklistDialog::SetupChecklistDialog(QWidget* parent) : QDialog(parent) {
  setObjectName(QStringLiteral("setupChecklistDialog"));
  setWindowTitle(tr("Set-up checklist"));
  setModal(false);
  auto* root = new QVBoxLayout(this);
  intro_ = new QLabel(this);
  intro_->setWordWrap(true);
  root->addWidget(intro_);
  // The items scroll when their figures (or a failure's reasons) are longer than the window.
  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  auto* items = new QWidget(scroll);
  auto* grid = new QGridLayout(items);
  grid->setContentsMargins(0, 0, 0, 0);
  grid->setColumnStretch(1, 1);
  for (int i = 0; i < kCheckItems; ++i) {
    Row& row = rows_[size_t(i)];
    auto* title =
        new QLabel(QStringLiteral("<b>%1</b>").arg(tr(CheckItemTitle(CheckItem(i)))), items);
    row.status = new QLabel(items);
    row.status->setObjectName(QStringLiteral("checklistStatus%1").arg(i));
    row.redo = new QPushButton(tr("Redo"), items);
    row.redo->setObjectName(QStringLiteral("checklistRedo%1").arg(i));
    row.redo->setToolTip(tr("Check this item again, on its own"));
    row.summary = new QLabel(items);
    row.summary->setWordWrap(true);
    row.summary->setTextInteractionFlags(Qt::TextSelectableByMouse);
    row.summary->setObjectName(QStringLiteral("checklistSummary%1").arg(i));
    grid->addWidget(title, 2 * i, 0);
    grid->addWidget(row.status, 2 * i, 1);
    grid->addWidget(row.redo, 2 * i, 2);
    grid->addWidget(row.summary, 2 * i + 1, 0, 1, 3);
    connect(row.redo, &QPushButton::clicked, this, [this, i] { emit itemRequested(i); });
  }
  grid->setRowStretch(2 * kCheckItems, 1);
  scroll->setWidget(items);
  root->addWidget(scroll, 1);
  auto* buttons = new QHBoxLayout;
  run_ = new QPushButton(tr("Run"), this);
  run_->setObjectName(QStringLiteral("checklistRunButton"));
  run_->setToolTip(tr("Check every item on the devices"));
  start_ = new QPushButton(tr("Start anyway"), this);
  start_->setObjectName(QStringLiteral("checklistStartButton"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("checklistCancelButton"));
  buttons->addWidget(run_);
  buttons->addStretch(1);
  buttons->addWidget(start_);
  buttons->addWidget(cancel_);
  root->addLayout(buttons);
  connect(run_, &QPushButton::clicked, this, &SetupChecklistDialog::runRequested);
  connect(start_, &QPushButton::clicked, this, &SetupChecklistDialog::startRequested);
  connect(cancel_, &QPushButton::clicked, this, [this] {
    if (running_)
      emit cancelRequested();
    else
      hide();
  });
  setMinimumWidth(520);
  resize(640, 520);
}

void SetupChecklistDialog::showState(const ChecklistResult& r, bool running, const QString& what) {
  running_ = running;
  intro_->setText(tr("Before a capture on the devices (%1), each item below is checked on them. "
                     "Run checks every item; Redo checks one again on its own. The capture "
                     "starts from a passed checklist, or with Start anyway.")
                      .arg(what));
  for (int i = 0; i < kCheckItems; ++i) {
    const CheckResult& c = r.items[size_t(i)];
    Row& row = rows_[size_t(i)];
    QString status, colour;
    if (!c.ran) {
      status = tr("Not checked");
      colour = QStringLiteral("#666666");
    } else if (!c.applies) {
      status = tr("Does not apply (passed)");
      colour = QStringLiteral("#1b7f2a");
    } else if (c.passed) {
      status = tr("Passed");
      colour = QStringLiteral("#1b7f2a");
    } else {
      status = tr("Failed");
      colour = QStringLiteral("#b00020");
    }
    row.status->setText(QStringLiteral("<b style='color:%1'>%2</b>").arg(colour, status));
    row.status->setProperty("verdict", status);
    row.summary->setText(QString::fromStdString(c.summary));
    row.redo->setEnabled(!running);
  }
  run_->setEnabled(!running);
  start_->setEnabled(!running);
  start_->setText(r.passed() ? tr("Start") : tr("Start anyway"));
  start_->setToolTip(r.passed() ? tr("Start the capture: every item passed")
                                : tr("Start the capture without a passed checklist"));
  cancel_->setText(running ? tr("Stop the checklist") : tr("Cancel"));
}

void SetupChecklistDialog::setBusy(CheckItem item) {
  Row& row = rows_[size_t(item)];
  row.status->setText(QStringLiteral("<i>%1</i>").arg(tr("Checking\u2026")));
  row.status->setProperty("verdict", tr("Checking\u2026"));
}

QString SetupChecklistDialog::statusText(CheckItem item) const {
  return rows_[size_t(item)].status->property("verdict").toString();
}

QString SetupChecklistDialog::summaryText(CheckItem item) const {
  return rows_[size_t(item)].summary->text();
}

}  // namespace sp::ui
