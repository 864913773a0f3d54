// Fuzzes the GUI's decoders (ui/session/session_settings.h, run_record.h): the first byte of the
// input chooses the tensor sidecar (0 mod 4: ReadTensorSidecar over the rest, JSON), a run's
// record (2 mod 4: ReadRunRecord, JSON) or the acquisition settings (odd: the rest written as an
// INI file, opened with QSettings and read by ReadAcquisitionSettings). The sidecar's and the
// record's documented refusal is std::runtime_error; the settings refuse nothing. Any other
// exception is a finding, and so is a setting that is not finite. A decoded value is encoded
// again and decoded once more: the second reading must equal the first (and what the writers
// write must never be refused).

#include <QSettings>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "tests/fuzz/fuzz_util.h"
#include "ui/session/run_record.h"
#include "ui/session/session_settings.h"

namespace {

bool Same(const sp::ui::AcquisitionSettings& a, const sp::ui::AcquisitionSettings& b) {
  return a.source == b.source && a.method == b.method && a.tolerance == b.tolerance &&
         a.rms_test == b.rms_test && a.rms_threshold == b.rms_threshold &&
         a.max_levels == b.max_levels && a.budget == b.budget &&
         a.validation_captures == b.validation_captures && a.pace == b.pace;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sp::ui;
  if (size < 1) return 0;
  const QByteArray rest(reinterpret_cast<const char*>(data + 1), qsizetype(size - 1));
  if ((data[0] & 3) == 2) {
    RunRecord r;
    try {
      r = ReadRunRecord(rest, QStringLiteral("input"));
    } catch (const std::runtime_error&) {
      return 0;
    }
    if (!std::isfinite(r.settings.tolerance) || !std::isfinite(r.settings.pace)) __builtin_trap();
    const RunRecord again = ReadRunRecord(WriteRunRecord(r), QStringLiteral("again"));
    if (!Same(again.settings, r.settings) || !(again.devices == r.devices) || again.label != r.label ||
        again.started != r.started)
      __builtin_trap();
    return 0;
  }
  if ((data[0] & 1) == 0) {
    TensorSidecar s;
    try {
      s = ReadTensorSidecar(rest, QStringLiteral("input"));
    } catch (const std::runtime_error&) {
      return 0;
    }
    const TensorSidecar again = ReadTensorSidecar(WriteTensorSidecar(s), QStringLiteral("again"));
    if (again.method != s.method || !(again.spec == s.spec)) __builtin_trap();
    return 0;
  }
  // QSettings keeps a cache of INI files by name: a fresh name per run reads this input.
  static uint64_t run = 0;
  const std::string dir = sp::fuzz::ScratchDir("gui_sidecar");
  const QString path = QString::fromStdString(dir + "/settings-" + std::to_string(run++) + ".ini");
  const QString copy = path + QStringLiteral(".copy.ini");
  sp::fuzz::WriteBytes(path.toStdString(), std::string_view(rest.constData(), size_t(rest.size())));
  AcquisitionSettings first;
  {
    const QSettings st(path, QSettings::IniFormat);
    first = ReadAcquisitionSettings(st);
  }
  if (!std::isfinite(first.tolerance) || !std::isfinite(first.rms_threshold) ||
      !std::isfinite(first.pace) || !std::isfinite(first.source.npy_noise_relative))
    __builtin_trap();
  {
    QSettings out(copy, QSettings::IniFormat);
    WriteAcquisitionSettings(first, out);
    out.sync();
  }
  {
    const QSettings in(copy, QSettings::IniFormat);
    if (!Same(first, ReadAcquisitionSettings(in))) __builtin_trap();
  }
  std::filesystem::remove(path.toStdString());
  std::filesystem::remove(copy.toStdString());
  return 0;
}
