#include "ui/session/session_settings.h"

#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonParseError>
#include <QJsonValue>
#include <QObject>
#include <QSettings>
#include <QString>
#include <QVariant>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/source/source_spec_json.h"

namespace sp::ui {

namespace {

// The setting as a finite double, or `fallback`.
double FiniteDouble(const QSettings& st, const QString& key, double fallback) {
  bool ok = false;
  const double v = st.value(key, fallback).toDouble(&ok);
  return ok && std::isfinite(v) ? v : fallback;
}

int Int(const QSettings& st, const QString& key, int fallback) {
  bool ok = false;
  const int v = st.value(key, fallback).toInt(&ok);
  return ok ? v : fallback;
}

// The source as settings before it was kept as one JSON text (session/source): a key per field.
SourceSpec ReadLegacySource(const QSettings& st) {
  SourceSpec s;
  s.kind = Int(st, QStringLiteral("session/kind"), 0) == 1 ? SourceKind::kNpy : SourceKind::kScene;
  s.scene = st.value(QStringLiteral("session/scene"), QString::fromStdString(s.scene))
                .toString()
                .toStdString();
  s.npy_path = st.value(QStringLiteral("session/npy"), QString()).toString().toStdString();
  s.width = Int(st, QStringLiteral("session/width"), s.width);
  s.height = Int(st, QStringLiteral("session/height"), s.height);
  s.channels = Int(st, QStringLiteral("session/channels"), s.channels);
  bool ok = false;
  const qulonglong seed = st.value(QStringLiteral("session/seed"), 1).toULongLong(&ok);
  s.seed = ok ? uint64_t(seed) : 1;
  s.npy_noise_relative =
      FiniteDouble(st, QStringLiteral("session/npy_noise"), s.npy_noise_relative);
  s.npy_symmetrize = st.value(QStringLiteral("session/npy_symmetrize"), false).toBool();
  // Within what the source's codec reads back: a negative size or noise is not a setting.
  const SourceSpec defaults;
  if (s.width < 0) s.width = defaults.width;
  if (s.height < 0) s.height = defaults.height;
  if (s.channels < 0) s.channels = defaults.channels;
  if (s.npy_noise_relative < 0) s.npy_noise_relative = defaults.npy_noise_relative;
  return s;
}

}  // namespace

AcquisitionSettings ReadAcquisitionSettings(const QSettings& st) {
  AcquisitionSettings a;
  // The source's JSON (the codec of the sidecar and the run record); a text that is not one
  // gives the defaults, as any bad setting does.
  const QVariant json = st.value(QStringLiteral("session/source"));
  if (json.isValid()) {
    QJsonParseError parse{};
    const QJsonDocument doc = QJsonDocument::fromJson(json.toString().toUtf8(), &parse);
    try {
      if (parse.error == QJsonParseError::NoError && doc.isObject())
        a.source = ReadSourceJson(doc.object(), [](const QString& why) {
          throw std::runtime_error(why.toStdString());
        });
    } catch (const std::runtime_error&) {
      a.source = SourceSpec();
    }
  } else {
    a.source = ReadLegacySource(st);
  }
  a.source.calibration.clear();  // the Devices dock keeps the calibration
  const QString method =
      st.value(QStringLiteral("session/method"), QStringLiteral("symmetric")).toString();
  try {
    a.method = core::ParseMethod(method.toStdString());
  } catch (const std::invalid_argument&) {
    a.method = core::Method::kSymmetric;
  }
  a.tolerance = FiniteDouble(st, QStringLiteral("session/tolerance"), a.tolerance);
  a.rms_test = Int(st, QStringLiteral("session/test"), 0) == 1;
  a.rms_threshold = FiniteDouble(st, QStringLiteral("session/rms_threshold"), a.rms_threshold);
  a.max_levels = Int(st, QStringLiteral("session/max_levels"), a.max_levels);
  a.budget = Int(st, QStringLiteral("session/budget"), a.budget);
  a.validation_captures =
      Int(st, QStringLiteral("session/validation_captures"), a.validation_captures);
  a.pace = FiniteDouble(st, QStringLiteral("session/pace"), a.pace);
  return a;
}

void WriteAcquisitionSettings(const AcquisitionSettings& a, QSettings& st) {
  SourceSpec s = a.source;
  s.calibration.clear();
  QJsonObject source;
  WriteSourceJson(s, source);
  st.setValue(QStringLiteral("session/source"),
              QString::fromUtf8(QJsonDocument(source).toJson(QJsonDocument::Compact)));
  for (const char* key : {"kind", "scene", "npy", "width", "height", "channels", "seed", "npy_noise",
                          "npy_symmetrize"})
    st.remove(QStringLiteral("session/") + QLatin1String(key));  // the form before session/source
  st.setValue(QStringLiteral("session/method"), QString::fromLatin1(core::MethodName(a.method)));
  st.setValue(QStringLiteral("session/tolerance"), a.tolerance);
  st.setValue(QStringLiteral("session/test"), a.rms_test ? 1 : 0);
  st.setValue(QStringLiteral("session/rms_threshold"), a.rms_threshold);
  st.setValue(QStringLiteral("session/max_levels"), a.max_levels);
  st.setValue(QStringLiteral("session/budget"), static_cast<qlonglong>(a.budget));
  st.setValue(QStringLiteral("session/validation_captures"), a.validation_captures);
  st.setValue(QStringLiteral("session/pace"), a.pace);
}

QJsonObject ReadJsonObject(const QByteArray& json, const std::function<void(const QString&)>& fail) {
  QJsonParseError parse{};
  const QJsonDocument doc = QJsonDocument::fromJson(json, &parse);
  if (parse.error != QJsonParseError::NoError)
    fail(QObject::tr("is not JSON (%1 at byte %2)").arg(parse.errorString()).arg(parse.offset));
  if (!doc.isObject()) fail(QObject::tr("is not a JSON object"));
  return doc.object();
}

SourceSpec ReadSourceJson(const QJsonObject& o, const std::function<void(const QString&)>& fail) {
  // core's codec over the same fields (Qt writes its numbers so that they read back exactly).
  const nlohmann::json j =
      nlohmann::json::parse(QJsonDocument(o).toJson(QJsonDocument::Compact).toStdString());
  return core::ReadSourceJson(j, [&fail](const std::string& m) { fail(QString::fromStdString(m)); });
}

void WriteSourceJson(const SourceSpec& s, QJsonObject& o) {
  nlohmann::json j = nlohmann::json::object();
  core::WriteSourceJson(s, j);
  const QJsonObject fields = QJsonDocument::fromJson(QByteArray::fromStdString(j.dump())).object();
  for (auto it = fields.begin(); it != fields.end(); ++it) o[it.key()] = it.value();
}

TensorSidecar ReadTensorSidecar(const QByteArray& json, const QString& name) {
  auto fail = [&name](const QString& why) {
    throw std::runtime_error(
        QObject::tr("the session sidecar %1 %2; repair or remove it to open the tensor without it")
            .arg(name, why)
            .toStdString());
  };
  const QJsonObject o = ReadJsonObject(json, fail);
  if (o.value(QStringLiteral("format")).toString() != QLatin1String("symphoto-session"))
    fail(QObject::tr("is not a symphoto session (its \"format\" is not \"symphoto-session\")"));
  if (o.contains(QStringLiteral("method")) && !o.value(QStringLiteral("method")).isString())
    fail(QObject::tr("has a \"method\" that is not a text"));
  TensorSidecar t;
  t.spec = ReadSourceJson(o, fail);
  t.method = o.value(QStringLiteral("method")).toString().toStdString();
  return t;
}

QByteArray WriteTensorSidecar(const TensorSidecar& t) {
  QJsonObject o;
  o[QStringLiteral("format")] = QStringLiteral("symphoto-session");
  o[QStringLiteral("version")] = 1;
  WriteSourceJson(t.spec, o);
  o[QStringLiteral("method")] = QString::fromStdString(t.method);
  return QJsonDocument(o).toJson();
}

}  // namespace sp::ui
