#include "ui/session/run_record.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QJsonValue>
#include <QObject>
#include <QStandardPaths>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/io/atomic_file.h"

namespace sp::ui {

namespace {

constexpr const char* kFormat = "symphoto-gui-run";
constexpr const char* kRecordFile = "run.json";

}  // namespace

QByteArray WriteRunRecord(const RunRecord& r) {
  const AcquisitionSettings& a = r.settings;
  QJsonObject o;
  o[QStringLiteral("format")] = QLatin1String(kFormat);
  o[QStringLiteral("version")] = 1;
  o[QStringLiteral("label")] = r.label;
  o[QStringLiteral("started")] = r.started.toUTC().toString(Qt::ISODateWithMs);
  QJsonObject source;
  WriteSourceJson(a.source, source);
  o[QStringLiteral("source")] = source;
  QJsonObject method;
  method[QStringLiteral("method")] = QLatin1String(core::MethodName(a.method));
  method[QStringLiteral("tolerance")] = a.tolerance;
  method[QStringLiteral("rms_test")] = a.rms_test;
  method[QStringLiteral("rms_threshold")] = a.rms_threshold;
  method[QStringLiteral("max_levels")] = a.max_levels;
  method[QStringLiteral("budget")] = a.budget;
  method[QStringLiteral("validation_captures")] = a.validation_captures;
  method[QStringLiteral("pace")] = a.pace;
  o[QStringLiteral("method")] = method;
  QJsonObject devices;
  devices[QStringLiteral("camera")] = r.devices.camera;
  devices[QStringLiteral("screen")] = r.devices.screen;
  devices[QStringLiteral("calibration")] = r.devices.calibration;
  devices[QStringLiteral("noise_repeats")] = r.devices.noise_repeats;
  devices[QStringLiteral("exposure_us")] = r.devices.exposure_us;
  o[QStringLiteral("devices")] = devices;
  return QJsonDocument(o).toJson();
}

RunRecord ReadRunRecord(const QByteArray& json, const QString& name) {
  auto fail = [&name](const QString& why) {
    throw std::runtime_error(
        QObject::tr("the run record %1 %2").arg(name, why).toStdString());
  };
  const QJsonObject o = ReadJsonObject(json, fail);
  if (o.value(QStringLiteral("format")).toString() != QLatin1String(kFormat))
    fail(QObject::tr("is not a symphoto run record (its \"format\" is not \"%1\")")
             .arg(QLatin1String(kFormat)));
  auto object = [&](const char* key) {
    const QJsonValue v = o.value(QLatin1String(key));
    if (!v.isObject()) fail(QObject::tr("has no \"%1\" object").arg(QLatin1String(key)));
    return v.toObject();
  };
  auto number = [&](const QJsonObject& in, const char* key, double fallback, bool whole) {
    const QJsonValue v = in.value(QLatin1String(key));
    if (v.isUndefined()) return fallback;
    // Whole numbers are ints: within their range, so that the conversion is defined.
    if (!v.isDouble() || !std::isfinite(v.toDouble()) ||
        (whole && (v.toDouble() != std::floor(v.toDouble()) || std::fabs(v.toDouble()) > 2147483647.0)))
      fail(QObject::tr("has a \"%1\" that is not a %2")
               .arg(QLatin1String(key), whole ? QObject::tr("whole number in the range of an int")
                                              : QObject::tr("finite number")));
    return v.toDouble();
  };
  auto text = [&](const QJsonObject& in, const char* key) {
    const QJsonValue v = in.value(QLatin1String(key));
    if (!v.isUndefined() && !v.isString())
      fail(QObject::tr("has a \"%1\" that is not a text").arg(QLatin1String(key)));
    return v.toString();
  };
  RunRecord r;
  r.label = text(o, "label");
  r.started = QDateTime::fromString(text(o, "started"), Qt::ISODateWithMs);
  AcquisitionSettings& a = r.settings;
  a.source = ReadSourceJson(object("source"), fail);
  const QJsonObject m = object("method");
  try {
    a.method = core::ParseMethod(text(m, "method").toStdString());
  } catch (const std::invalid_argument& e) {
    fail(QObject::tr("names no method: %1").arg(QString::fromStdString(e.what())));
  }
  a.tolerance = number(m, "tolerance", a.tolerance, false);
  if (m.contains(QStringLiteral("rms_test")) && !m.value(QStringLiteral("rms_test")).isBool())
    fail(QObject::tr("has a \"rms_test\" that is not true or false"));
  a.rms_test = m.value(QStringLiteral("rms_test")).toBool(a.rms_test);
  a.rms_threshold = number(m, "rms_threshold", a.rms_threshold, false);
  a.max_levels = int(number(m, "max_levels", a.max_levels, true));
  a.budget = int(number(m, "budget", a.budget, true));
  a.validation_captures = int(number(m, "validation_captures", a.validation_captures, true));
  a.pace = number(m, "pace", a.pace, false);
  const QJsonObject d = object("devices");
  r.devices.camera = text(d, "camera");
  r.devices.screen = text(d, "screen");
  r.devices.calibration = text(d, "calibration");
  r.devices.noise_repeats = int(number(d, "noise_repeats", 0, true));
  r.devices.exposure_us = number(d, "exposure_us", 0, false);
  return r;
}

void WriteRunRecordFile(const QString& dir, const RunRecord& record) {
  if (!QDir().mkpath(dir))
    throw std::runtime_error(
        QObject::tr("cannot create the session directory %1").arg(dir).toStdString());
  const QByteArray json = WriteRunRecord(record);
  core::WriteFileAtomically(QDir(dir).filePath(QLatin1String(kRecordFile)).toStdString(),
                            json.constData(), size_t(json.size()));
}

core::JournalIdentity RunIdentity(const RunRecord& r, int width, int height, int channels) {
  const AcquisitionSettings& a = r.settings;
  const SourceSpec& s = a.source;
  core::JournalIdentity id;
  std::string calibration = s.calibration;
  if (!r.devices.virtual_lab()) {
    id.scene = "rig:" + r.devices.camera.toStdString() + "@screen:" + r.devices.screen.toStdString();
    calibration = r.devices.calibration.toStdString();
  } else {
    id.scene = s.kind == SourceKind::kNpy ? s.npy_path : s.scene;
  }
  if (!calibration.empty()) id.scene += " calibration:" + calibration;
  char setup[512];
  std::snprintf(setup, sizeof setup,
                "method=%s test=%s tolerance=%.12g rms=%.12g max_levels=%d budget=%d validate=%d",
                core::MethodName(a.method), a.rms_test ? "rms" : "noise", a.tolerance,
                a.rms_threshold, a.max_levels, a.budget, a.validation_captures);
  id.setup = setup;
  if (r.devices.virtual_lab() && s.kind == SourceKind::kNpy) {
    std::snprintf(setup, sizeof setup, " noise_relative=%.12g symmetrize=%d", s.npy_noise_relative,
                  s.npy_symmetrize ? 1 : 0);
    id.setup += setup;
  }
  if (!r.devices.virtual_lab()) {
    std::snprintf(setup, sizeof setup, " noise_repeats=%d exposure_us=%.12g",
                  r.devices.noise_repeats, r.devices.exposure_us);
    id.setup += setup;
  }
  id.width = width;
  id.height = height;
  id.channels = channels;
  id.seed = s.seed;
  return id;
}

QString SessionsDirectory() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
      .filePath(QStringLiteral("sessions"));
}

QString NewSessionDirectory(const QString& root) {
  const QString stamp =
      QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyyMMdd-HHmmss-zzz"));
  QString dir = QDir(root).filePath(stamp);
  for (int k = 2; QFileInfo::exists(dir); ++k)
    dir = QDir(root).filePath(stamp + QLatin1Char('-') + QString::number(k));
  return dir;
}

std::vector<InterruptedRun> FindInterruptedRuns(const QString& root, QStringList* problems) {
  std::vector<InterruptedRun> runs;
  const QDir base(root);
  for (const QString& name : base.entryList(QDir::Dirs | QDir::NoDotAndDotDot, QDir::Name)) {
    const QString dir = base.filePath(name);
    QFile file(QDir(dir).filePath(QLatin1String(kRecordFile)));
    if (!file.exists()) continue;
    InterruptedRun run;
    run.directory = dir;
    try {
      if (!file.open(QIODevice::ReadOnly))
        throw std::runtime_error(QObject::tr("the run record %1 cannot be read (%2)")
                                     .arg(file.fileName(), file.errorString())
                                     .toStdString());
      run.record = ReadRunRecord(file.readAll(), file.fileName());
    } catch (const std::exception& e) {
      if (problems) problems->append(QString::fromStdString(e.what()));
      continue;
    }
    // Whole journal lines only: a line cut short by a crash is captured again.
    QFile journal(QDir(dir).filePath(QStringLiteral("journal.jsonl")));
    if (journal.open(QIODevice::ReadOnly)) {
      const QByteArray bytes = journal.readAll();
      run.frames = bytes.count('\n');
    }
    if (run.frames == 0) continue;
    try {
      core::SessionLock probe(dir.toStdString());  // held by a symphoto acquiring into it?
    } catch (const core::SessionInUse&) {
      continue;
    } catch (const std::exception& e) {
      if (problems) problems->append(QString::fromStdString(e.what()));
      continue;
    }
    runs.push_back(std::move(run));
  }
  std::sort(runs.begin(), runs.end(), [](const InterruptedRun& a, const InterruptedRun& b) {
    return a.directory > b.directory;  // named after their start: newest first
  });
  return runs;
}

bool RemoveSession(const QString& directory, QString* error) {
  QDir dir(directory);
  if (!dir.exists()) return true;
  if (dir.removeRecursively()) return true;
  if (error) *error = QObject::tr("cannot remove the session directory %1").arg(directory);
  return false;
}

}  // namespace sp::ui
