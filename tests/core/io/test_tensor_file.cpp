// Tests of the HDF5 tensor file (core/io/tensor_file.h): exact round trips, compaction of the
// factor pool, and refusal of damaged or foreign files.

#include <hdf5.h>
#include <zlib.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QThread>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/tensor_file.h"
#include "tests/test_main.h"

using namespace sp::core;

namespace {

Image Random(int64_t rows, int cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Image m(rows, cols);
  for (int64_t k = 0; k < m.size(); ++k) m.data()[k] = uni(rng);
  return m;
}

void RandomRank1(HierarchicalTensor& t, int32_t node, NodeKind kind, std::mt19937& rng) {
  const Node n = t.node(node);
  const int64_t na = t.tree().block(n.a).size(), nb = t.tree().block(n.b).size();
  t.SetRank1(node, Random(na, t.channels(), rng), Random(nb, t.channels(), rng), kind);
}

// The block pairs a node splits into (mirrors once on the diagonal), as the engine makes them.
std::vector<std::pair<BlockId, BlockId>> ChildPairs(const HierarchicalTensor& t, int32_t node) {
  const Node n = t.node(node);
  const auto ca = t.tree().children(n.a), cb = t.tree().children(n.b);
  std::vector<std::pair<BlockId, BlockId>> pairs;
  for (size_t i = 0; i < ca.size(); ++i)
    for (size_t j = n.diagonal() ? i : 0; j < cb.size(); ++j) pairs.emplace_back(ca[i], cb[j]);
  return pairs;
}

// A tensor built by hand with every kind of node, two levels below the root, and garbage in
// its factor pool (estimates of nodes that were since subdivided, overwritten factors).
HierarchicalTensor HandTensor(int w, int h, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  HierarchicalTensor t(w, h, channels);
  RandomRank1(t, 0, NodeKind::kUnresolved, rng);  // the root's estimate, garbage once subdivided
  const auto pairs = ChildPairs(t, 0);
  const int32_t first = t.Subdivide(0, pairs);
  for (int32_t k = 0; k < int32_t(pairs.size()); ++k) {
    const int32_t i = first + k;
    switch (k) {
      case 2:
        t.SetEmpty(i);
        break;
      case 3:
        RandomRank1(t, i, NodeKind::kUnresolved, rng);
        break;  // an estimate under test
      case 4:
        RandomRank1(t, i, NodeKind::kRank1, rng);
        RandomRank1(t, i, NodeKind::kRank1, rng);  // replaces the first factors (garbage)
        break;
      case 5:
        t.SetPixel(i, Random(1, channels, rng));
        break;  // not a pixel block: stays rank1
      default:
        RandomRank1(t, i, NodeKind::kRank1, rng);
    }
    if (k == 5) RandomRank1(t, i, NodeKind::kRank1, rng);
  }
  // Subdivide a diagonal and an off-diagonal child again, with all leaf kinds below them.
  for (int32_t parent : {first, first + 1}) {
    RandomRank1(t, parent, NodeKind::kUnresolved, rng);
    const auto sub = ChildPairs(t, parent);
    const int32_t f2 = t.Subdivide(parent, sub);
    for (int32_t k = 0; k < int32_t(sub.size()); ++k) {
      const int32_t i = f2 + k;
      const Node n = t.node(i);
      const bool pixel = t.tree().block(n.a).is_pixel() && t.tree().block(n.b).is_pixel();
      switch (k % 5) {
        case 0:
          if (pixel)
            t.SetPixel(i, Random(1, channels, rng));
          else
            RandomRank1(t, i, NodeKind::kRank1, rng);
          break;
        case 1:
          t.SetEmpty(i);
          break;
        case 2:
          RandomRank1(t, i, NodeKind::kUnresolved, rng);
          break;
        case 3:
          break;  // unresolved, not yet estimated (no factors)
        default:
          RandomRank1(t, i, NodeKind::kRank1, rng);
      }
    }
  }
  t.Validate();
  return t;
}

// A tensor whose factor data dominates the file: random (incompressible) factors on all the
// root's children of a 64x64, 3-channel ray image, plus the root's estimate as garbage.
HierarchicalTensor BigTensor() {
  std::mt19937 rng(11);
  HierarchicalTensor t(64, 64, 3);
  RandomRank1(t, 0, NodeKind::kUnresolved, rng);
  const auto pairs = ChildPairs(t, 0);
  const int32_t first = t.Subdivide(0, pairs);
  for (int32_t k = 0; k < int32_t(pairs.size()); ++k)
    RandomRank1(t, first + k, NodeKind::kRank1, rng);
  return t;
}

int64_t NeededFactors(const HierarchicalTensor& t) {
  int64_t total = 0;
  for (const Node& n : t.nodes()) {
    if (n.kind == NodeKind::kPixel) total += t.channels();
    if ((n.kind == NodeKind::kRank1 || n.kind == NodeKind::kUnresolved) && n.factor >= 0)
      total += (t.tree().block(n.a).size() + t.tree().block(n.b).size()) * t.channels();
  }
  return total;
}

// Compares two tensors node by node (factor offsets may differ) and by what they render.
void CompareTensors(const HierarchicalTensor& x, const HierarchicalTensor& y) {
  QCOMPARE(y.width(), x.width());
  QCOMPARE(y.height(), x.height());
  QCOMPARE(y.channels(), x.channels());
  QCOMPARE(y.nodes().size(), x.nodes().size());
  for (int32_t i = 0; i < int32_t(x.nodes().size()); ++i) {
    const Node &a = x.node(i), &b = y.node(i);
    QCOMPARE(b.a, a.a);
    QCOMPARE(b.b, a.b);
    QCOMPARE(b.level, a.level);
    QCOMPARE(int(b.kind), int(a.kind));
    QCOMPARE(b.parent, a.parent);
    if (a.kind == NodeKind::kSubdivided) {
      QCOMPARE(b.first_child, a.first_child);
      QCOMPARE(b.child_count, a.child_count);
    }
    const bool has_uv =
        (a.kind == NodeKind::kRank1 || a.kind == NodeKind::kUnresolved) && a.factor >= 0;
    QCOMPARE(b.factor >= 0, has_uv || a.kind == NodeKind::kPixel);
    if (has_uv) {
      QVERIFY(y.U(i) == x.U(i));
      QVERIFY(y.V(i) == x.V(i));
    }
    if (a.kind == NodeKind::kPixel) QVERIFY(y.PixelValue(i) == x.PixelValue(i));
  }
  QCOMPARE(y.storage_bytes(), x.storage_bytes());
  const TensorCounts cx = x.counts(), cy = y.counts();
  QCOMPARE(cy.rank1, cx.rank1);
  QCOMPARE(cy.empty, cx.empty);
  QCOMPARE(cy.pixel, cx.pixel);
  QCOMPARE(cy.subdivided, cx.subdivided);
  QCOMPARE(cy.unresolved, cx.unresolved);

  std::mt19937 rng(5);
  std::vector<Image> patterns = {Image::Ones(x.rays(), 1), Random(x.rays(), x.channels(), rng)};
  for (int64_t r = 0; r < x.rays(); r += 3) {
    Image p = Image::Zero(x.rays(), x.channels());
    p.row(r).setOnes();
    patterns.push_back(p);
  }
  for (const Image& p : patterns) {
    // Same factors, same traversal: bit-identical images.
    QVERIFY(y.Render(p, true) == x.Render(p, true));
    QVERIFY(y.Render(p, false) == x.Render(p, false));
    QVERIFY(y.RenderTranspose(p) == x.RenderTranspose(p));
  }
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadTensorFile(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

bool FlipBytes(const std::string& path, int64_t offset, int count) {
  QFile f(QString::fromStdString(path));
  if (!f.open(QIODevice::ReadWrite) || !f.seek(offset)) return false;
  QByteArray bytes = f.read(count);
  for (char& c : bytes) c = char(~c);
  return f.seek(offset) && f.write(bytes) == count;
}

// Where the first chunk of a dataset lies in the file (HDF5 calls of the test's own).
bool ChunkLocation(const std::string& path, const char* dataset, int64_t* addr, int64_t* size) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(file, dataset, H5P_DEFAULT);
  std::vector<hsize_t> offset(2);
  unsigned mask = 0;
  haddr_t a = 0;
  hsize_t s = 0;
  const hid_t space = H5Dget_space(ds);
  const herr_t rc = H5Dget_chunk_info(ds, space, 0, offset.data(), &mask, &a, &s);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(file);
  *addr = int64_t(a);
  *size = int64_t(s);
  return rc >= 0 && s > 16;
}

// Opens a file for editing, runs `edit` on it and closes it.
template <typename F>
bool Edit(const std::string& path, F&& edit) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return false;
  const bool ok = edit(file);
  return H5Fclose(file) >= 0 && ok;
}

bool SetIntAttribute(hid_t obj, const char* name, int value) {
  if (H5Aexists(obj, name) > 0 && H5Adelete(obj, name) < 0) return false;
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(obj, name, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = attr >= 0 && H5Awrite(attr, H5T_NATIVE_INT, &value) >= 0;
  H5Aclose(attr);
  H5Sclose(space);
  return ok;
}

bool SetStringAttribute(hid_t obj, const char* name, const char* value) {
  if (H5Aexists(obj, name) > 0 && H5Adelete(obj, name) < 0) return false;
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = attr >= 0 && H5Awrite(attr, type, &value) >= 0;
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
  return ok;
}

// Overwrites one int32 field of one /nodes record (a compound write of just that member).
bool PatchNode(hid_t file, hsize_t index, const char* field, int32_t value) {
  const hid_t ds = H5Dopen2(file, "nodes", H5P_DEFAULT);
  const hid_t mem = H5Tcreate(H5T_COMPOUND, sizeof(int32_t));
  H5Tinsert(mem, field, 0, H5T_NATIVE_INT32);
  const hid_t fspace = H5Dget_space(ds);
  const hsize_t count = 1;
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &index, nullptr, &count, nullptr);
  const hid_t mspace = H5Screate_simple(1, &count, nullptr);
  const bool ok = H5Dwrite(ds, mem, mspace, fspace, H5P_DEFAULT, &value) >= 0;
  H5Sclose(mspace);
  H5Sclose(fspace);
  H5Tclose(mem);
  H5Dclose(ds);
  return ok;
}

bool PatchBlocks(hid_t file, hsize_t row, hsize_t col, int32_t value) {
  const hid_t ds = H5Dopen2(file, "blocks", H5P_DEFAULT);
  const hid_t fspace = H5Dget_space(ds);
  const hsize_t start[2] = {row, col}, count[2] = {1, 1};
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t mspace = H5Screate_simple(2, count, nullptr);
  const bool ok = H5Dwrite(ds, H5T_NATIVE_INT32, mspace, fspace, H5P_DEFAULT, &value) >= 0;
  H5Sclose(mspace);
  H5Sclose(fspace);
  H5Dclose(ds);
  return ok;
}

// An HDF5 file that is not a tensor: a `format` attribute of another program and a dataset.
bool WriteForeignFile(const std::string& path) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return false;
  bool ok = SetStringAttribute(file, "format", "some-other-program") &&
            SetIntAttribute(file, "version", 1);
  const hsize_t dims[1] = {4};
  const float data[4] = {1, 2, 3, 4};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t ds =
      H5Dcreate2(file, "factors", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ok = ok && ds >= 0 && H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
  H5Dclose(ds);
  H5Sclose(space);
  return H5Fclose(file) >= 0 && ok;
}

int64_t OpenHdf5Objects() { return int64_t(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL)); }

QStringList TempFiles(const std::string& dir) {
  return QDir(QString::fromStdString(dir)).entryList({"*.tmp-*"}, QDir::Files | QDir::Hidden);
}

}  // namespace

class TestTensorFile : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void roundTrip_data();
  void roundTrip();
  void compactsTheFactorPool();
  void rootOnly();
  void suspectIsKept();
  void sameTensorSameBytes();
  void damaged_data();
  void damaged();
  void failedWriteLeavesNothing();

 private:
  const std::string dir_ = sp::test::ScratchDir("core_tensor_file");
};

void TestTensorFile::initTestCase() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the test's own HDF5 calls stay quiet
}

void TestTensorFile::roundTrip_data() {
  QTest::addColumn<int>("width");
  QTest::addColumn<int>("height");
  QTest::addColumn<int>("channels");
  QTest::newRow("4x4 grey") << 4 << 4 << 1;
  QTest::newRow("4x4 rgb") << 4 << 4 << 3;
  QTest::newRow("5x3 rgb") << 5 << 3 << 3;
  QTest::newRow("7x6 grey") << 7 << 6 << 1;
}

void TestTensorFile::roundTrip() {
  QFETCH(int, width);
  QFETCH(int, height);
  QFETCH(int, channels);
  const HierarchicalTensor t = HandTensor(width, height, channels, sp::test::kSeed);
  const TensorCounts c = t.counts();
  QVERIFY(c.rank1 > 0 && c.empty > 0 && c.unresolved > 0 && c.subdivided == 3);
  QVERIFY(c.pixel > 0 || width * height > 16);  // small images reach single rays
  const std::string path = dir_ + "/round_trip.h5";
  WriteTensorFile(path, t);
  const HierarchicalTensor r = ReadTensorFile(path);
  CompareTensors(t, r);
  // Writing what was read gives the same tensor again.
  WriteTensorFile(path, r);
  CompareTensors(t, ReadTensorFile(path));
  QCOMPARE(OpenHdf5Objects(), int64_t(0));
  QVERIFY(TempFiles(dir_).isEmpty());
}

void TestTensorFile::compactsTheFactorPool() {
  const HierarchicalTensor t = HandTensor(4, 4, 3, 1);
  const std::string path = dir_ + "/compact.h5";
  WriteTensorFile(path, t);
  const HierarchicalTensor r = ReadTensorFile(path);
  QCOMPARE(int64_t(r.factors().size()), NeededFactors(t));
  QVERIFY(r.factors().size() < t.factors().size());  // garbage was dropped

  // With factor data dominating, the whole file is smaller than the in-memory pool.
  const HierarchicalTensor big = BigTensor();
  const std::string big_path = dir_ + "/compact_big.h5";
  WriteTensorFile(big_path, big);
  const int64_t pool_bytes = int64_t(big.factors().size() * sizeof(float));
  const int64_t file_bytes = QFileInfo(QString::fromStdString(big_path)).size();
  QVERIFY2(file_bytes < pool_bytes,
           (std::to_string(file_bytes) + " >= " + std::to_string(pool_bytes)).c_str());
  CompareTensors(big, ReadTensorFile(big_path));
}

// A suspect tensor's note of doubt goes into the file and comes back; a tensor that is not
// suspect has no such attribute (files written before it existed read the same); the note can
// be given at writing (a validation's, after the acquisition).
void TestTensorFile::suspectIsKept() {
  HierarchicalTensor t = HandTensor(4, 4, 1, 3);
  const std::string path = dir_ + "/suspect.h5";
  WriteTensorFile(path, t);
  QVERIFY(ReadTensorFile(path).suspect().empty());
  const std::string reason = "the noise check found the claimed noise 100x too large";
  t.set_suspect(reason);
  WriteTensorFile(path, t);
  const HierarchicalTensor r = ReadTensorFile(path);
  QCOMPARE(r.suspect(), reason);
  CompareTensors(t, r);
  WriteTensorFile(path, r, "");
  QVERIFY(ReadTensorFile(path).suspect().empty());
  WriteTensorFile(path, HandTensor(4, 4, 1, 3), "doubted later");
  QCOMPARE(ReadTensorFile(path).suspect(), std::string("doubted later"));
  QCOMPARE(OpenHdf5Objects(), int64_t(0));
}

// The file carries no times (HDF5 object headers would otherwise hold their creation time), so
// one tensor written twice, a second apart, gives the same bytes.
void TestTensorFile::sameTensorSameBytes() {
  const HierarchicalTensor t = BigTensor();
  const QString first = QString::fromStdString(dir_ + "/same_1.h5");
  const QString second = QString::fromStdString(dir_ + "/same_2.h5");
  WriteTensorFile(first.toStdString(), t);
  QThread::msleep(1100);
  WriteTensorFile(second.toStdString(), t);
  QFile a(first), b(second);
  QVERIFY(a.open(QIODevice::ReadOnly));
  QVERIFY(b.open(QIODevice::ReadOnly));
  const QByteArray bytes = a.readAll();
  QVERIFY(bytes.size() > 1000);
  QVERIFY2(bytes == b.readAll(), "the two files differ");
}

void TestTensorFile::rootOnly() {
  // No factors at all (a fresh tensor), and a tensor that is one empty leaf.
  HierarchicalTensor t(3, 2, 1);
  const std::string path = dir_ + "/root_only.h5";
  WriteTensorFile(path, t);
  CompareTensors(t, ReadTensorFile(path));
  t.SetEmpty(0);
  WriteTensorFile(path, t);
  const HierarchicalTensor r = ReadTensorFile(path);
  CompareTensors(t, r);
  QVERIFY(r.factors().empty());
}

void TestTensorFile::damaged_data() {
  QTest::addColumn<QString>("damage");
  QTest::addColumn<QString>("fault");
  QTest::newRow("missing file") << "missing"
                                << "cannot open: No such file or directory";
  QTest::newRow("truncated to half") << "truncate"
                                     << "truncated";
  QTest::newRow("factor chunk flipped") << "flip factors"
                                        << "checksum failure";
  QTest::newRow("middle of the file flipped") << "flip middle"
                                              << "checksum failure";
  QTest::newRow("node chunk flipped") << "flip nodes"
                                      << "checksum failure";
  QTest::newRow("not HDF5") << "text"
                            << "not an HDF5 file";
  QTest::newRow("foreign HDF5") << "foreign"
                                << "not a symphoto tensor file (format is 'some-other-program'";
  QTest::newRow("no format attribute") << "no format"
                                       << "not a symphoto tensor file (no 'format' attribute)";
  QTest::newRow("newer version") << "version 2"
                                 << "wrong format version 2 (this program reads version 1)";
  QTest::newRow("missing /factors") << "no factors"
                                    << "missing dataset /factors";
  QTest::newRow("missing /nodes") << "no nodes"
                                  << "missing dataset /nodes";
  QTest::newRow("wrong channels") << "channels"
                                  << "sizes inconsistent: the nodes need";
  QTest::newRow("block table")
      << "blocks"
      << "sizes inconsistent: /blocks disagrees with the block ids of node 3";
  QTest::newRow("parent link") << "parent"
                               << "invalid tensor: tensor node 0: the root is not (image, image)";
  QTest::newRow("child link") << "child parent"
                              << "invalid tensor: tensor node 2: parent link broken";
  QTest::newRow("node kind") << "kind"
                             << "node 4: unknown kind 9";
  QTest::newRow("directory") << "directory"
                             << "is a directory";
  // Unwritten chunks read as fill values, so a dataset extended without data is valid HDF5;
  // its 2^30 node records (43 GB in memory) must be refused before anything is allocated.
  // A chunk stored with its filters skipped is copied out whole: HDF5 1.10 reads a chunk's
  // values past the end of a shorter stored chunk (found by fuzz/tensor under ASan).
  QTest::newRow("short uncompressed chunk") << "raw chunk"
                                            << "dataset /nodes has an uncompressed chunk of 16 "
                                               "bytes";
  // Likewise out of what inflates from a chunk: a valid zlib stream of too few bytes, with the
  // checksum skipped for that chunk (found by fuzz/tensor under ASan).
  QTest::newRow("chunk inflating short") << "short stream"
                                         << "dataset /nodes has a chunk at byte";
  QTest::newRow("node count beyond the file") << "extend nodes"
                                              << "dataset /nodes claims 1073741824 values, "
                                                 "more than the file's";
}

void TestTensorFile::damaged() {
  QFETCH(QString, damage);
  QFETCH(QString, fault);
  const std::string path = dir_ + "/damaged.h5";
  QFile::remove(QString::fromStdString(path));
  QDir().rmdir(QString::fromStdString(path));
  const std::string d = damage.toStdString();
  const bool big = d == "truncate" || d.rfind("flip", 0) == 0;
  if (d != "missing" && d != "text" && d != "foreign" && d != "directory")
    WriteTensorFile(path, big ? BigTensor() : HandTensor(4, 4, 3, 2));

  const QString qpath = QString::fromStdString(path);
  const int64_t size = QFileInfo(qpath).size();
  int64_t addr = 0, chunk = 0;
  if (d == "truncate") {
    QVERIFY(QFile::resize(qpath, size / 2));
  } else if (d == "flip factors" || d == "flip nodes") {
    QVERIFY(ChunkLocation(path, d == "flip factors" ? "factors" : "nodes", &addr, &chunk));
    QVERIFY(FlipBytes(path, addr + chunk / 2, 4));
  } else if (d == "flip middle") {
    QVERIFY(FlipBytes(path, size / 2, 4));
  } else if (d == "text") {
    QFile f(qpath);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("this is not a tensor\n");
  } else if (d == "foreign") {
    QVERIFY(WriteForeignFile(path));
  } else if (d == "no format") {
    QVERIFY(Edit(path, [](hid_t f) { return H5Adelete(f, "format") >= 0; }));
  } else if (d == "version 2") {
    QVERIFY(Edit(path, [](hid_t f) { return SetIntAttribute(f, "version", 2); }));
  } else if (d == "no factors" || d == "no nodes") {
    QVERIFY(Edit(path, [&](hid_t f) {
      return H5Ldelete(f, d == "no factors" ? "factors" : "nodes", H5P_DEFAULT) >= 0;
    }));
  } else if (d == "channels") {
    QVERIFY(Edit(path, [](hid_t f) { return SetIntAttribute(f, "channels", 1); }));
  } else if (d == "blocks") {
    QVERIFY(Edit(path, [](hid_t f) { return PatchBlocks(f, 3, 5, 1); }));
  } else if (d == "parent") {
    QVERIFY(Edit(path, [](hid_t f) { return PatchNode(f, 0, "parent", 1); }));
  } else if (d == "child parent") {
    QVERIFY(Edit(path, [](hid_t f) { return PatchNode(f, 2, "parent", 3); }));
  } else if (d == "kind") {
    QVERIFY(Edit(path, [](hid_t f) { return PatchNode(f, 4, "kind", 9); }));
  } else if (d == "directory") {
    QVERIFY(QDir().mkdir(qpath));
  } else if (d == "raw chunk") {
    QVERIFY(Edit(path, [](hid_t f) {
      const hid_t ds = H5Dopen2(f, "nodes", H5P_DEFAULT);
      const hsize_t offset[1] = {0};
      const unsigned char bytes[16] = {1, 2, 3, 4};
      // Every filter of the pipeline marked as skipped for this chunk.
      const bool ok = ds >= 0 && H5Dwrite_chunk(ds, H5P_DEFAULT, 0xffffffffu, offset,
                                                sizeof bytes, bytes) >= 0;
      if (ds >= 0) H5Dclose(ds);
      return ok;
    }));
  } else if (d == "short stream") {
    QVERIFY(Edit(path, [](hid_t f) {
      const hid_t ds = H5Dopen2(f, "nodes", H5P_DEFAULT);
      const hsize_t offset[1] = {0};
      const unsigned char values[16] = {1, 2, 3, 4};
      unsigned char stream[64];
      uLongf stream_size = sizeof stream;
      // Shuffle and deflate applied, the checksum (the third filter) skipped.
      const bool ok = ds >= 0 && compress(stream, &stream_size, values, sizeof values) == Z_OK &&
                      H5Dwrite_chunk(ds, H5P_DEFAULT, 1u << 2, offset, stream_size, stream) >= 0;
      if (ds >= 0) H5Dclose(ds);
      return ok;
    }));
  } else if (d == "extend nodes") {
    QVERIFY(Edit(path, [](hid_t f) {
      const hid_t ds = H5Dopen2(f, "nodes", H5P_DEFAULT);
      const hsize_t dims[1] = {hsize_t(1) << 30};
      const bool ok = ds >= 0 && H5Dset_extent(ds, dims) >= 0;
      if (ds >= 0) H5Dclose(ds);
      return ok;
    }));
  }
  if (d == "flip middle") {  // the middle of this file is factor data
    QVERIFY(ChunkLocation(path, "factors", &addr, &chunk));
    QVERIFY(addr <= size / 2 && size / 2 + 4 <= addr + chunk);
  }

  const std::string msg = ErrorOf(path);
  QVERIFY2(msg.rfind(path + ": ", 0) == 0, msg.c_str());  // names the file first
  QVERIFY2(msg.find(fault.toStdString()) != std::string::npos, msg.c_str());
  QCOMPARE(OpenHdf5Objects(), int64_t(0));  // every handle closed on the error path
  QDir().rmdir(qpath);
}

void TestTensorFile::failedWriteLeavesNothing() {
  const std::string path = dir_ + "/no/such/dir/t.h5";
  std::string msg;
  try {
    WriteTensorFile(path, HandTensor(4, 4, 1, 3));
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  QVERIFY2(msg.rfind(path + ": cannot create the file", 0) == 0, msg.c_str());
  QVERIFY(!QDir(QString::fromStdString(dir_ + "/no")).exists());

  // A structurally broken tensor is refused before anything is written.
  HierarchicalTensor bad(4, 4, 1);
  Node root;
  root.kind = NodeKind::kSubdivided;
  root.first_child = 1;
  root.child_count = 1;
  bad.Assign({root, Node{}}, {});
  const std::string bad_path = dir_ + "/bad.h5";
  QFile::remove(QString::fromStdString(bad_path));
  msg.clear();
  try {
    WriteTensorFile(bad_path, bad);
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  QVERIFY2(msg.rfind(bad_path + ": cannot write an invalid tensor: tensor node 1", 0) == 0,
           msg.c_str());
  QVERIFY(!QFile::exists(QString::fromStdString(bad_path)));
  QVERIFY(TempFiles(dir_).isEmpty());
  QCOMPARE(OpenHdf5Objects(), int64_t(0));
}

SP_TEST_MAIN(TestTensorFile)
#include "test_tensor_file.moc"
