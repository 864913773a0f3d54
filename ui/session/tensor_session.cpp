#include "ui/session/tensor_session.h"

#include <QFile>
#include <QObject>
#include <stdexcept>

#include "core/io/atomic_file.h"
#include "core/io/tensor_file.h"
#include "ui/session/session_settings.h"

namespace sp::ui {

namespace {

// Reads a sidecar into `s`; false when there is none.
bool ReadSidecar(const QString& path, TensorSession* s) {
  QFile f(path);
  if (!f.exists()) return false;
  auto fail = [&path](const QString& why) {
    throw std::runtime_error(
        QObject::tr("the session sidecar %1 %2; repair or remove it to open the tensor without it")
            .arg(path, why)
            .toStdString());
  };
  if (!f.open(QIODevice::ReadOnly)) fail(QObject::tr("cannot be read (%1)").arg(f.errorString()));
  const TensorSidecar t = ReadTensorSidecar(f.readAll(), path);
  s->spec = t.spec;
  s->method = t.method;
  s->spec_known = true;
  return true;
}

}  // namespace

QString SidecarPath(const QString& tensor_path) {
  return tensor_path + QStringLiteral(".session.json");
}

TensorSession ReadTensorSession(const QString& path) {
  TensorSession s;
  s.tensor =
      std::make_shared<const core::HierarchicalTensor>(core::ReadTensorFile(path.toStdString()));
  s.file = path.toStdString();
  s.suspect = s.tensor->suspect();
  ReadSidecar(SidecarPath(path), &s);
  return s;
}

void WriteTensorSession(const QString& path, const TensorSession& s) {
  core::WriteTensorFile(path.toStdString(), *s.tensor, s.suspect);
  if (!s.spec_known) return;
  const QByteArray json = WriteTensorSidecar({s.spec, s.method});
  core::WriteFileAtomically(SidecarPath(path).toStdString(), json.constData(), size_t(json.size()));
}

}  // namespace sp::ui
