// Tests of the .npy reader and writer (core/io/npy.h) and of the atomic file replacement they
// use (core/io/atomic_file.h).

#include <QDir>
#include <QFile>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/io/npy.h"
#include "tests/test_main.h"

using sp::core::DenseTransport;
using sp::core::ReadNpyTransport;
using sp::core::WriteFileAtomically;
using sp::core::WriteNpyTransport;

namespace {

DenseTransport RandomTransport(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(-2.0f, 2.0f);
  DenseTransport t;
  t.width = w;
  t.height = h;
  const int64_t n = t.rays();
  for (int c = 0; c < channels; ++c) {
    Eigen::MatrixXf m(n, n);
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) m(i, j) = uni(rng);
    t.channel.push_back(m);
  }
  t.channel[0](0, 0) = 1e-30f;  // values far from 1 keep all their bits
  t.channel[0](0, 1) = 3.0e30f;
  return t;
}

std::string ReadBytes(const std::string& path) {
  QFile f(QString::fromStdString(path));
  if (!f.open(QIODevice::ReadOnly)) return "";
  const QByteArray data = f.readAll();
  return std::string(data.constData(), size_t(data.size()));
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A .npy file of the given header dict (padded as NumPy pads) and payload.
std::string Npy(const std::string& dict, const std::string& payload, int major = 1) {
  const size_t pre = major == 1 ? 10 : 12;
  std::string header = dict;
  while ((pre + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY", 6);
  out += char(major);
  out += '\0';
  const uint32_t len = uint32_t(header.size());
  for (size_t k = 0; k < (major == 1 ? 2u : 4u); ++k) out += char((len >> (8 * k)) & 0xff);
  return out + header + payload;
}

template <typename T>
std::string Payload(const std::vector<T>& values) {
  std::string s(values.size() * sizeof(T), '\0');
  std::memcpy(&s[0], values.data(), s.size());  // the test host is little-endian (x86, ARM)
  return s;
}

std::vector<float> Ramp(size_t count) {
  std::vector<float> v(count);
  for (size_t k = 0; k < count; ++k) v[k] = 0.25f * float(k) - 3.0f;
  return v;
}

QStringList TempFiles(const std::string& dir) {
  return QDir(QString::fromStdString(dir)).entryList({"*.tmp-*"}, QDir::Files | QDir::Hidden);
}

// The message of the std::runtime_error `f` throws ("" if it throws nothing).
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

class TestNpy : public QObject {
  Q_OBJECT

 private slots:
  void roundTrip_data();
  void roundTrip();
  void headerVariants_data();
  void headerVariants();
  void float64();
  void refusals_data();
  void refusals();
  void refusesToWriteNonFinite();
  void failedWriteLeavesNothing();
  void atomicReplacement();

 private:
  const std::string dir_ = sp::test::ScratchDir("core_npy");
};

void TestNpy::roundTrip_data() {
  QTest::addColumn<int>("width");
  QTest::addColumn<int>("height");
  QTest::addColumn<int>("channels");
  QTest::newRow("grey 3x2") << 3 << 2 << 1;
  QTest::newRow("rgb 3x2") << 3 << 2 << 3;
  QTest::newRow("rgb 5x4") << 5 << 4 << 3;
}

void TestNpy::roundTrip() {
  QFETCH(int, width);
  QFETCH(int, height);
  QFETCH(int, channels);
  const DenseTransport t = RandomTransport(width, height, channels, sp::test::kSeed);
  const std::string path = dir_ + "/round_trip.npy";
  WriteNpyTransport(path, t);

  // The file is what NumPy writes: magic, version 1.0, header padded to 64 bytes, float32 data.
  const std::string bytes = ReadBytes(path);
  QCOMPARE(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const size_t header_len = uint8_t(bytes[8]) | (size_t(uint8_t(bytes[9])) << 8);
  QCOMPARE((10 + header_len) % 64, size_t(0));
  const int64_t n = t.rays();
  QCOMPARE(int64_t(bytes.size()), int64_t(10 + header_len) + n * n * channels * 4);
  const std::string dict = bytes.substr(10, header_len);
  QVERIFY(dict.find("'descr': '<f4'") != std::string::npos);
  const std::string shape = channels == 3
                                ? "(" + std::to_string(n) + ", " + std::to_string(n) + ", 3)"
                                : "(" + std::to_string(n) + ", " + std::to_string(n) + ")";
  QVERIFY2(dict.find(shape) != std::string::npos, dict.c_str());
  // Element (i, j, k) sits at (i * n + j) * channels + k.
  float v;
  std::memcpy(&v, &bytes[10 + header_len + size_t(((1 * n + 2) * channels + (channels - 1)) * 4)],
              4);
  QCOMPARE(v, t.channel[size_t(channels - 1)](1, 2));

  const DenseTransport r = ReadNpyTransport(path, width, height);
  QCOMPARE(r.width, width);
  QCOMPARE(r.height, height);
  QCOMPARE(r.channels(), channels);
  for (int c = 0; c < channels; ++c) QVERIFY(r.channel[size_t(c)] == t.channel[size_t(c)]);
  QVERIFY(TempFiles(dir_).isEmpty());
}

void TestNpy::headerVariants_data() {
  QTest::addColumn<QString>("dict");
  QTest::addColumn<int>("major");
  QTest::newRow("numpy 1.0") << "{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6), }" << 1;
  QTest::newRow("version 2.0") << "{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6), }"
                               << 2;
  QTest::newRow("version 3.0") << "{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6), }"
                               << 3;
  QTest::newRow("double quotes, no trailing comma")
      << "{\"descr\": \"<f4\", \"fortran_order\": False, \"shape\": (6, 6)}" << 1;
  QTest::newRow("keys reordered, spacing")
      << "{ 'shape':(6,6) ,'fortran_order':False,'descr':'<f4' }" << 1;
  QTest::newRow("python 2 longs") << "{'descr': '<f4', 'fortran_order': False, 'shape': (6L, 6L), }"
                                  << 1;
  QTest::newRow("native order") << "{'descr': '=f4', 'fortran_order': False, 'shape': (6, 6,), }"
                                << 1;
}

void TestNpy::headerVariants() {
  QFETCH(QString, dict);
  QFETCH(int, major);
  const std::vector<float> values = Ramp(36);
  const std::string path = dir_ + "/variant.npy";
  WriteBytes(path, Npy(dict.toStdString(), Payload(values), major));
  const DenseTransport t = ReadNpyTransport(path, 3, 2);
  QCOMPARE(t.channels(), 1);
  for (int64_t i = 0; i < 6; ++i)
    for (int64_t j = 0; j < 6; ++j) QCOMPARE(t.channel[0](i, j), values[size_t(i * 6 + j)]);
}

void TestNpy::float64() {
  // (6, 6, 3) float64, written by hand; channel k of entry (i, j) at (i * 6 + j) * 3 + k.
  std::vector<double> values(6 * 6 * 3);
  for (size_t e = 0; e < values.size(); ++e) values[e] = 0.1 * double(e) - 5.0 + 1e-9;
  const std::string path = dir_ + "/f8.npy";
  WriteBytes(
      path, Npy("{'descr': '<f8', 'fortran_order': False, 'shape': (6, 6, 3), }", Payload(values)));
  const DenseTransport t = ReadNpyTransport(path, 2, 3);
  QCOMPARE(t.channels(), 3);
  QCOMPARE(t.rays(), int64_t(6));
  for (int64_t i = 0; i < 6; ++i)
    for (int64_t j = 0; j < 6; ++j)
      for (int k = 0; k < 3; ++k)
        QCOMPARE(t.channel[size_t(k)](i, j),
                 static_cast<float>(values[size_t((i * 6 + j) * 3 + k)]));
}

void TestNpy::refusals_data() {
  QTest::addColumn<QByteArray>("bytes");  // empty: no file at all
  QTest::addColumn<QString>("fault");     // what the message must say
  const std::string ok = "{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6), }";
  auto row = [](const char* name, const std::string& bytes, const std::string& fault) {
    QTest::newRow(name) << QByteArray(bytes.data(), int(bytes.size()))
                        << QString::fromStdString(fault);
  };
  row("missing file", "", "cannot open: No such file or directory");
  row("bad magic", "\x93NUMPZ\x01\x00" + Npy(ok, Payload(Ramp(36))).substr(8), "bad magic");
  row("empty file", std::string("\x93", 1), "bad magic");
  row("version 4", Npy(ok, Payload(Ramp(36)), 4), "unsupported .npy format version 4.0");
  row("int32 dtype",
      Npy("{'descr': '<i4', 'fortran_order': False, 'shape': (6, 6), }", Payload(Ramp(36))),
      "dtype '<i4' is not float32 or float64");
  row("float16 dtype",
      Npy("{'descr': '<f2', 'fortran_order': False, 'shape': (6, 6), }", std::string(72, '\0')),
      "dtype '<f2' is not float32 or float64");
  row("'|' on a float",
      Npy("{'descr': '|f4', 'fortran_order': False, 'shape': (6, 6), }", Payload(Ramp(36))),
      "dtype '|f4' is not float32 or float64");
  row("big-endian",
      Npy("{'descr': '>f4', 'fortran_order': False, 'shape': (6, 6), }", Payload(Ramp(36))),
      "dtype '>f4' is big-endian");
  row("structured dtype",
      Npy("{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (6, 6), }",
          Payload(Ramp(36))),
      "structured type");
  row("fortran order",
      Npy("{'descr': '<f4', 'fortran_order': True, 'shape': (6, 6), }", Payload(Ramp(36))),
      "fortran_order is True");
  row("shape mismatch",
      Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (16, 16), }", Payload(Ramp(256))),
      "shape (16, 16) does not match --width 3 --height 2 (n = 6)");
  row("not square",
      Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (6, 3), }", Payload(Ramp(18))),
      "shape (6, 3) does not match --width 3 --height 2 (n = 6)");
  row("four channels",
      Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6, 4), }", Payload(Ramp(144))),
      "shape (6, 6, 4) is not (n, n) or (n, n, 3)");
  row("one dimension",
      Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (36,), }", Payload(Ramp(36))),
      "shape (36,) is not (n, n) or (n, n, 3)");
  row("missing key", Npy("{'descr': '<f4', 'fortran_order': False, }", Payload(Ramp(36))),
      "header has no 'shape'");
  row("unknown key",
      Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6), 'x': 1}", Payload(Ramp(36))),
      "unexpected key 'x'");
  row("malformed header",
      Npy("{'descr': '<f4' 'fortran_order': False, 'shape': (6, 6)}", Payload(Ramp(36))),
      "malformed header");
  row("truncated header", Npy(ok, "").substr(0, 40), "header truncated");
  row("truncated payload", Npy(ok, Payload(Ramp(36)).substr(0, 100)),
      "payload truncated: 100 of 144 bytes");
  row("trailing bytes", Npy(ok, Payload(Ramp(37))), "4 bytes after the payload of 144 bytes");
  std::vector<float> nan = Ramp(36);
  nan[1 * 6 + 4] = std::numeric_limits<float>::quiet_NaN();
  row("NaN", Npy(ok, Payload(nan)),
      "NaN at entry (1, 4), channel 0 (ray 1 = pixel (1, 0), ray 4 = pixel (1, 1))");
  std::vector<float> inf = Ramp(108);
  inf[size_t((5 * 6 + 2) * 3 + 2)] = std::numeric_limits<float>::infinity();
  row("Inf", Npy("{'descr': '<f4', 'fortran_order': False, 'shape': (6, 6, 3), }", Payload(inf)),
      "+Inf at entry (5, 2), channel 2 (ray 5 = pixel (2, 1), ray 2 = pixel (2, 0))");
  std::vector<double> ninf(36, 1.0);
  ninf[3 * 6 + 0] = -std::numeric_limits<double>::infinity();
  row("-Inf in float64",
      Npy("{'descr': '<f8', 'fortran_order': False, 'shape': (6, 6), }", Payload(ninf)),
      "-Inf at entry (3, 0), channel 0");
  std::vector<double> big(36, 1.0);
  big[7] = 1e300;
  row("float64 beyond float32",
      Npy("{'descr': '<f8', 'fortran_order': False, 'shape': (6, 6), }", Payload(big)),
      "at entry (1, 1), channel 0 (ray 1 = pixel (1, 0), ray 1 = pixel (1, 0)) is out of float32 "
      "range");
}

void TestNpy::refusals() {
  QFETCH(QByteArray, bytes);
  QFETCH(QString, fault);
  const std::string path = dir_ + "/bad.npy";
  QFile::remove(QString::fromStdString(path));
  if (!bytes.isEmpty()) WriteBytes(path, std::string(bytes.constData(), size_t(bytes.size())));
  const std::string msg = ErrorOf([&] { ReadNpyTransport(path, 3, 2); });
  QVERIFY2(msg.rfind(path + ": ", 0) == 0, msg.c_str());  // names the file first
  QVERIFY2(msg.find(fault.toStdString()) != std::string::npos, msg.c_str());
}

void TestNpy::refusesToWriteNonFinite() {
  DenseTransport t = RandomTransport(3, 2, 3, 7);
  t.channel[1](4, 2) = std::numeric_limits<float>::quiet_NaN();
  const std::string path = dir_ + "/nan_out.npy";
  QFile::remove(QString::fromStdString(path));
  const std::string msg = ErrorOf([&] { WriteNpyTransport(path, t); });
  QVERIFY2(msg.find(path + ": cannot write NaN at entry (4, 2), channel 1") == 0, msg.c_str());
  QVERIFY(!QFile::exists(QString::fromStdString(path)));

  t = RandomTransport(3, 2, 1, 7);
  t.channel[0].resize(5, 6);
  QVERIFY(ErrorOf([&] { WriteNpyTransport(path, t); }).find("not n x n") != std::string::npos);
  QVERIFY(!QFile::exists(QString::fromStdString(path)));
}

void TestNpy::failedWriteLeavesNothing() {
  const std::string missing_dir = dir_ + "/no/such/dir";
  const std::string path = missing_dir + "/T.npy";
  const std::string msg = ErrorOf([&] { WriteNpyTransport(path, RandomTransport(3, 2, 1, 1)); });
  QVERIFY2(msg.rfind(path + ": cannot create the file: No such file or directory", 0) == 0,
           msg.c_str());
  QVERIFY(!QDir(QString::fromStdString(missing_dir)).exists());
  QVERIFY(TempFiles(dir_).isEmpty());

  // Overwriting an existing file replaces it completely.
  const std::string target = dir_ + "/replace.npy";
  WriteNpyTransport(target, RandomTransport(5, 4, 3, 2));
  const DenseTransport small = RandomTransport(3, 2, 1, 3);
  WriteNpyTransport(target, small);
  QVERIFY(ReadNpyTransport(target, 3, 2).channel[0] == small.channel[0]);
  QVERIFY(TempFiles(dir_).isEmpty());
}

void TestNpy::atomicReplacement() {
  const std::string path = dir_ + "/atomic.txt";
  WriteFileAtomically(path, "old", 3);
  QCOMPARE(ReadBytes(path), std::string("old"));

  // A writer that fails half-way leaves the old content and no temporary file.
  std::string seen_temp;
  const std::string msg = ErrorOf([&] {
    WriteFileAtomically(path, [&](const std::string& temp) {
      seen_temp = temp;
      WriteBytes(temp, "partial");
      throw std::runtime_error("disk on fire");
    });
  });
  QCOMPARE(msg, path + ": disk on fire");
  QVERIFY(seen_temp.rfind(path + ".tmp-", 0) == 0);  // beside the target, same directory
  QVERIFY(!QFile::exists(QString::fromStdString(seen_temp)));
  QCOMPARE(ReadBytes(path), std::string("old"));
  QVERIFY(TempFiles(dir_).isEmpty());

  // A writer that never creates the file is a failure too.
  QVERIFY(ErrorOf([&] {
            WriteFileAtomically(path, [](const std::string&) {});
          }).rfind(path + ": cannot reopen the temporary file", 0) == 0);
  QCOMPARE(ReadBytes(path), std::string("old"));

  WriteFileAtomically(path, "new content", 11);
  QCOMPARE(ReadBytes(path), std::string("new content"));
  QVERIFY(TempFiles(dir_).isEmpty());
}

SP_TEST_MAIN(TestNpy)
#include "test_npy.moc"
