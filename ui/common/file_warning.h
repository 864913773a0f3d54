#pragma once

#include <QMessageBox>
#include <QString>
#include <QWidget>

namespace sp::ui {

// The object name of every FileWarning box, for tests: they find it with
// window->findChild<QMessageBox*>(kFileWarningName).
inline constexpr char kFileWarningName[] = "fileWarning";

// Warns that a file the user chose cannot be used: a QMessageBox with the warning icon, `title`
// and `text` (which should name the file, the fault and what is kept instead), shown window
// modal over `parent`'s window without blocking (QMessageBox::open), so that the caller returns
// at once, the GUI keeps running, and a test can read the box offscreen. It deletes itself when
// closed. GUI thread only.
//
//   ShowFileWarning(this, tr("Cannot open the tensor"), tr("%1: not an HDF5 file").arg(path));
inline QMessageBox* ShowFileWarning(QWidget* parent, const QString& title, const QString& text) {
  auto* box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok,
                              parent ? parent->window() : nullptr);
  box->setObjectName(QString::fromLatin1(kFileWarningName));
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->setTextFormat(Qt::PlainText);  // a path or a parser's message is not markup
  box->open();
  return box;
}

}  // namespace sp::ui
