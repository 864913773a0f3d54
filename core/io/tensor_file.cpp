#include "core/io/tensor_file.h"

// HDF5's C API; the layout written here is documented in docs/TENSOR_FORMAT.md.
#include <hdf5.h>
#include <zlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/io/atomic_file.h"

namespace sp::core {

namespace {

constexpr char kFormatName[] = "symphoto-tensor";
constexpr int kFormatVersion = 1;
// Sanity bounds for sizes read from a file, so a foreign file cannot make us allocate absurdly.
constexpr int kMaxSide = 1 << 16;
constexpr int64_t kMaxRays = int64_t(1) << 26;
constexpr hsize_t kNodeChunk = 4096;     // records per chunk of /nodes and rows of /blocks
constexpr hsize_t kFactorChunk = 65536;  // values per chunk of /factors (256 KiB)

// One row of /nodes (memory layout; the file layout is packed, see FileNodeType()).
struct NodeRecord {
  int32_t a;
  int32_t b;
  int32_t level;
  int32_t kind;
  int32_t parent;
  int32_t first_child;
  int32_t child_count;
  int64_t factor;
};

// An HDF5 identifier closed by its type's close function when the handle goes out of scope.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  H5Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  H5Handle(H5Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  H5Handle& operator=(H5Handle&& o) noexcept {
    if (this != &o) {
      Close();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  ~H5Handle() { Close(); }

  hid_t get() const { return id_; }
  // Closes now; false if closing failed (for a file being written: the final flush failed).
  bool Close() {
    if (id_ < 0) return true;
    const herr_t rc = close_(id_);
    id_ = H5I_INVALID_HID;
    return rc >= 0;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Turns off HDF5's printing of errors to stderr for this thread (the error stack is per thread
// in a thread-safe build) and restores the previous handler afterwards.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

herr_t CollectError(unsigned, const H5E_error2_t* err, void* client) {
  auto* out = static_cast<std::vector<std::string>*>(client);
  if (err->desc && *err->desc) out->emplace_back(err->desc);
  return 0;
}

// What the HDF5 error stack says went wrong, in words; clears the stack.
std::string Hdf5Reason() {
  std::vector<std::string> msgs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, CollectError, &msgs);
  H5Eclear2(H5E_DEFAULT);
  for (const std::string& m : msgs) {
    if (m.find("Fletcher32") != std::string::npos || m.find("checksum") != std::string::npos)
      return "checksum failure, the file is corrupted (" + m + ")";
  }
  for (const std::string& m : msgs) {
    if (m.find("truncated file") != std::string::npos) return "the file is truncated (" + m + ")";
  }
  if (msgs.empty()) return "HDF5 error";
  return msgs.back();  // the innermost, most specific description
}

[[noreturn]] void Hdf5Fail(const std::string& what) {
  throw std::runtime_error(what + ": " + Hdf5Reason());
}

H5Handle Make(hid_t id, H5Handle::Closer close, const std::string& what) {
  if (id < 0) Hdf5Fail(what);
  return H5Handle(id, close);
}

void Ok(herr_t rc, const std::string& what) {
  if (rc < 0) Hdf5Fail(what);
}

// --- Types ---

H5Handle MemoryNodeType() {
  H5Handle t = Make(H5Tcreate(H5T_COMPOUND, sizeof(NodeRecord)), H5Tclose, "node type");
  struct Field {
    const char* name;
    size_t offset;
    hid_t type;
  };
  const Field fields[] = {
      {"a", offsetof(NodeRecord, a), H5T_NATIVE_INT32},
      {"b", offsetof(NodeRecord, b), H5T_NATIVE_INT32},
      {"level", offsetof(NodeRecord, level), H5T_NATIVE_INT32},
      {"kind", offsetof(NodeRecord, kind), H5T_NATIVE_INT32},
      {"parent", offsetof(NodeRecord, parent), H5T_NATIVE_INT32},
      {"first_child", offsetof(NodeRecord, first_child), H5T_NATIVE_INT32},
      {"child_count", offsetof(NodeRecord, child_count), H5T_NATIVE_INT32},
      {"factor", offsetof(NodeRecord, factor), H5T_NATIVE_INT64},
  };
  for (const Field& f : fields) Ok(H5Tinsert(t.get(), f.name, f.offset, f.type), "node type");
  return t;
}

// Packed little-endian file layout: seven int32 then the int64 factor offset (36 bytes).
H5Handle FileNodeType() {
  H5Handle t = Make(H5Tcreate(H5T_COMPOUND, 7 * 4 + 8), H5Tclose, "node type");
  const char* names[] = {"a", "b", "level", "kind", "parent", "first_child", "child_count"};
  size_t offset = 0;
  for (const char* name : names) {
    Ok(H5Tinsert(t.get(), name, offset, H5T_STD_I32LE), "node type");
    offset += 4;
  }
  Ok(H5Tinsert(t.get(), "factor", offset, H5T_STD_I64LE), "node type");
  return t;
}

// --- Writing ---

void WriteStringAttribute(hid_t obj, const char* name, const std::string& value) {
  H5Handle type = Make(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  Ok(H5Tset_size(type.get(), H5T_VARIABLE), "string type");
  Ok(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string type");
  H5Handle space = Make(H5Screate(H5S_SCALAR), H5Sclose, "attribute space");
  H5Handle attr = Make(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose, std::string("cannot create attribute '") + name + "'");
  const char* text = value.c_str();
  Ok(H5Awrite(attr.get(), type.get(), &text), std::string("cannot write attribute '") + name + "'");
}

void WriteIntAttribute(hid_t obj, const char* name, int32_t value) {
  H5Handle space = Make(H5Screate(H5S_SCALAR), H5Sclose, "attribute space");
  H5Handle attr = Make(H5Acreate2(obj, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                       H5Aclose, std::string("cannot create attribute '") + name + "'");
  Ok(H5Awrite(attr.get(), H5T_NATIVE_INT32, &value),
     std::string("cannot write attribute '") + name + "'");
}

// Creates a chunked, checksummed dataset of `rank` (1 or 2) dimensions and writes `data`.
H5Handle WriteDataset(hid_t file, const char* name, hid_t file_type, hid_t mem_type, int rank,
                      const hsize_t* dims, const hsize_t* chunk, const void* data) {
  const std::string what = std::string("cannot write dataset /") + name;
  const hsize_t unlimited[2] = {H5S_UNLIMITED, H5S_UNLIMITED};  // lets an empty dataset be chunked
  H5Handle space = Make(H5Screate_simple(rank, dims, unlimited), H5Sclose, what);
  H5Handle dcpl = Make(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, what);
  Ok(H5Pset_chunk(dcpl.get(), rank, chunk), what);
  Ok(H5Pset_obj_track_times(dcpl.get(), false), what);
  // Filters run in this order on writing, reversed on reading: the checksum covers the stored
  // (compressed) bytes and is verified first.
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    Ok(H5Pset_shuffle(dcpl.get()), what);
    Ok(H5Pset_deflate(dcpl.get(), 1), what);
  }
  Ok(H5Pset_fletcher32(dcpl.get()), what);
  H5Handle ds =
      Make(H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
           H5Dclose, what);
  hsize_t count = 1;
  for (int k = 0; k < rank; ++k) count *= dims[k];
  if (count > 0) Ok(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
  return ds;
}

// Number of factor values a node needs (0 for nodes that carry none).
int64_t NeededFactors(const Node& n, const BlockTree& tree, int channels) {
  switch (n.kind) {
    case NodeKind::kRank1:
    case NodeKind::kUnresolved:
      return n.factor < 0 ? 0 : (tree.block(n.a).size() + tree.block(n.b).size()) * channels;
    case NodeKind::kPixel:
      return channels;
    default:
      return 0;
  }
}

struct FileContent {
  int width = 0, height = 0, channels = 0;
  std::string suspect;  // the optional root attribute 'suspect' (empty: absent)
  std::vector<NodeRecord> nodes;
  std::vector<int32_t> blocks;  // N x 8
  std::vector<float> factors;
};

// Builds what goes into the file: node records with offsets into a compacted factor pool that
// holds only the factors live nodes refer to, in node order.
FileContent Compact(const HierarchicalTensor& t) {
  FileContent fc;
  fc.width = t.width();
  fc.height = t.height();
  fc.channels = t.channels();
  fc.suspect = t.suspect();
  const BlockTree& tree = t.tree();
  int64_t total = 0;
  for (const Node& n : t.nodes()) total += NeededFactors(n, tree, t.channels());
  fc.factors.reserve(size_t(total));
  fc.nodes.reserve(t.nodes().size());
  fc.blocks.reserve(t.nodes().size() * 8);
  for (size_t i = 0; i < t.nodes().size(); ++i) {
    const Node& n = t.nodes()[i];
    if (n.kind == NodeKind::kRank1 && n.factor < 0)
      throw std::runtime_error("tensor node " + std::to_string(i) +
                               ": rank-1 leaf without factors");
    NodeRecord r{n.a, n.b, n.level, int32_t(n.kind), n.parent, -1, 0, -1};
    if (n.kind == NodeKind::kSubdivided) {  // child links only mean something on interior nodes
      r.first_child = n.first_child;
      r.child_count = n.child_count;
    }
    const int64_t size = NeededFactors(n, tree, t.channels());
    if (size > 0) {
      r.factor = int64_t(fc.factors.size());
      const auto first = t.factors().begin() + n.factor;
      fc.factors.insert(fc.factors.end(), first, first + size);
    }
    fc.nodes.push_back(r);
    for (BlockId id : {n.a, n.b}) {
      const Block& b = tree.block(id);
      fc.blocks.insert(fc.blocks.end(), {b.x, b.y, b.w, b.h});
    }
  }
  return fc;
}

// Writes the attributes and datasets of the tensor into an open file.
void WriteContent(hid_t file_id, const FileContent& fc) {
  WriteStringAttribute(file_id, "format", kFormatName);
  WriteIntAttribute(file_id, "version", kFormatVersion);
  WriteIntAttribute(file_id, "width", fc.width);
  WriteIntAttribute(file_id, "height", fc.height);
  WriteIntAttribute(file_id, "channels", fc.channels);
  if (!fc.suspect.empty()) WriteStringAttribute(file_id, "suspect", fc.suspect);

  const hsize_t n = fc.nodes.size();
  const hsize_t f = fc.factors.size();
  {
    H5Handle mem_type = MemoryNodeType();
    H5Handle file_type = FileNodeType();
    const hsize_t dims[1] = {n}, chunk[1] = {std::max<hsize_t>(1, std::min(n, kNodeChunk))};
    WriteDataset(file_id, "nodes", file_type.get(), mem_type.get(), 1, dims, chunk,
                 fc.nodes.data());
  }
  {
    const hsize_t dims[2] = {n, 8}, chunk[2] = {std::max<hsize_t>(1, std::min(n, kNodeChunk)), 8};
    H5Handle ds = WriteDataset(file_id, "blocks", H5T_STD_I32LE, H5T_NATIVE_INT32, 2, dims,
                               chunk, fc.blocks.data());
    WriteStringAttribute(ds.get(), "columns", "a.x a.y a.w a.h b.x b.y b.w b.h");
  }
  {
    const hsize_t dims[1] = {f}, chunk[1] = {std::max<hsize_t>(1, std::min(f, kFactorChunk))};
    WriteDataset(file_id, "factors", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, dims, chunk,
                 fc.factors.data());
  }
}

// The unsigned little-endian number in `bytes` bytes at `p`.
uint64_t LittleEndian(const unsigned char* p, int bytes) {
  uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

// The memory of an HDF5 file held by the core driver, kept when the driver closes the file
// (image_free with FILE_CLOSE) instead of freed, so that the bytes are those of a closed file.
struct KeptImage {
  void* buffer = nullptr;        // the driver's current buffer
  size_t size = 0;               // its size
  unsigned char* kept = nullptr;  // the buffer at close, owned from then on
  size_t kept_size = 0;           // its size; then the file's
  KeptImage() = default;
  KeptImage(const KeptImage&) = delete;
  KeptImage& operator=(const KeptImage&) = delete;
  ~KeptImage() { std::free(kept); }  // not `buffer`: the driver frees its own
};

void* KeptImageMalloc(size_t size, H5FD_file_image_op_t, void* udata) {
  auto* k = static_cast<KeptImage*>(udata);
  void* p = std::malloc(size);
  if (p) k->buffer = p, k->size = size;
  return p;
}
void* KeptImageRealloc(void* ptr, size_t size, H5FD_file_image_op_t, void* udata) {
  auto* k = static_cast<KeptImage*>(udata);
  void* p = std::realloc(ptr, size);
  if (p) k->buffer = p, k->size = size;
  return p;
}
void* KeptImageMemcpy(void* dest, const void* src, size_t size, H5FD_file_image_op_t, void*) {
  return std::memcpy(dest, src, size);
}
herr_t KeptImageFree(void* ptr, H5FD_file_image_op_t op, void* udata) {
  auto* k = static_cast<KeptImage*>(udata);
  if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE && ptr != nullptr && ptr == k->buffer && !k->kept) {
    k->kept = static_cast<unsigned char*>(ptr);
    k->kept_size = k->size;
    k->buffer = nullptr;
    return 0;
  }
  std::free(ptr);
  return 0;
}
void* KeptImageUdataCopy(void* udata) { return udata; }
herr_t KeptImageUdataFree(void*) { return 0; }

// Encodes the file in memory (HDF5's core driver, no backing file) into `image`: its bytes as
// the driver leaves them when the file is closed, which the caller writes with its own checked
// writes. HDF5 itself never writes to a disk: on a disk that fills up during a write, HDF5 1.10
// leaves the file half closed and crashes in its exit handler when the library shuts down.
void WriteHdf5Image(const FileContent& fc, KeptImage& image) {
  {
    H5Handle fapl = Make(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
    // The 1.8 object formats carry checksums on the file's metadata too, and every HDF5 >= 1.8
    // (h5py, MATLAB, ...) reads them.
    Ok(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18),
       "file access properties");
    Ok(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "file access properties");
    // The memory grows by an eighth of the data at a time (at least 1 MiB).
    const size_t data_bytes = fc.nodes.size() * (sizeof(NodeRecord) + 32) + fc.factors.size() * 4;
    Ok(H5Pset_fapl_core(fapl.get(), std::max<size_t>(size_t(1) << 20, data_bytes / 8), 0),
       "file access properties");
    H5FD_file_image_callbacks_t callbacks = {
        KeptImageMalloc, KeptImageMemcpy,    KeptImageRealloc, KeptImageFree,
        KeptImageUdataCopy, KeptImageUdataFree, &image};
    Ok(H5Pset_file_image_callbacks(fapl.get(), &callbacks), "file access properties");
    // A name of its own per call: HDF5 refuses to create a file while one of that name is open.
    static std::atomic<uint64_t> serial{0};
    const std::string name = "tensor image " + std::to_string(serial.fetch_add(1));
    // No times in the object headers: the same tensor gives the same bytes.
    H5Handle fcpl = Make(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "file creation properties");
    Ok(H5Pset_obj_track_times(fcpl.get(), false), "file creation properties");
    H5Handle file = Make(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()),
                         H5Fclose, "cannot create the file in memory");
    WriteContent(file.get(), fc);
    if (!file.Close()) Hdf5Fail("cannot finish writing the file");
  }
  // The driver's buffer grows in steps; the file ends at the end-of-file address of its
  // superblock (version 2, 8-byte addresses, as the 1.8 format bounds make it).
  if (!image.kept || image.kept_size < 48 || image.kept[8] != 2 || image.kept[9] != 8)
    Hdf5Fail("cannot finish writing the file");
  const uint64_t eof = LittleEndian(image.kept + 28, 8);
  if (eof < 48 || eof > image.kept_size) Hdf5Fail("cannot finish writing the file");
  image.kept_size = size_t(eof);
}

// --- Reading ---

bool HasAttribute(hid_t obj, const char* name) {
  const htri_t e = H5Aexists(obj, name);
  if (e < 0) Hdf5Fail(std::string("cannot look up attribute '") + name + "'");
  return e > 0;
}

std::string ReadStringAttribute(hid_t obj, const char* name) {
  const std::string what = std::string("cannot read attribute '") + name + "'";
  H5Handle attr = Make(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, what);
  H5Handle type = Make(H5Aget_type(attr.get()), H5Tclose, what);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw std::runtime_error(std::string("attribute '") + name + "' is not a string");
  H5Handle space = Make(H5Aget_space(attr.get()), H5Sclose, what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw std::runtime_error(std::string("attribute '") + name + "' is not a single string");
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) Hdf5Fail(what);
  H5Handle mem = Make(H5Tcopy(H5T_C_S1), H5Tclose, what);
  if (variable > 0) {
    Ok(H5Tset_size(mem.get(), H5T_VARIABLE), what);
    Ok(H5Tset_cset(mem.get(), H5Tget_cset(type.get())), what);
    char* text = nullptr;
    Ok(H5Aread(attr.get(), mem.get(), &text), what);
    std::string s = text ? text : "";
    H5free_memory(text);
    return s;
  }
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > 4096) throw std::runtime_error(what + ": implausible string size");
  Ok(H5Tset_size(mem.get(), size), what);
  std::string s(size, '\0');
  Ok(H5Aread(attr.get(), mem.get(), &s[0]), what);
  s.resize(std::strlen(s.c_str()));
  return s;
}

int32_t ReadIntAttribute(hid_t obj, const char* name) {
  if (!HasAttribute(obj, name))
    throw std::runtime_error(std::string("missing attribute '") + name + "'");
  const std::string what = std::string("cannot read attribute '") + name + "'";
  H5Handle attr = Make(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, what);
  H5Handle type = Make(H5Aget_type(attr.get()), H5Tclose, what);
  H5Handle space = Make(H5Aget_space(attr.get()), H5Sclose, what);
  if (H5Tget_class(type.get()) != H5T_INTEGER || H5Sget_simple_extent_npoints(space.get()) != 1)
    throw std::runtime_error(std::string("attribute '") + name + "' is not an integer");
  int64_t value = 0;
  Ok(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), what);
  if (value < INT32_MIN || value > INT32_MAX)
    throw std::runtime_error(std::string("attribute '") + name + "' is out of range");
  return int32_t(value);
}

// Opens a dataset that must exist, with the given rank; returns it and its dimensions.
H5Handle OpenDataset(hid_t file, const char* name, int rank, hsize_t* dims) {
  const htri_t e = H5Lexists(file, name, H5P_DEFAULT);
  if (e < 0) Hdf5Fail(std::string("cannot look up dataset /") + name);
  if (e == 0) throw std::runtime_error(std::string("missing dataset /") + name);
  const std::string what = std::string("cannot open dataset /") + name;
  H5Handle ds = Make(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose, what);
  H5Handle space = Make(H5Dget_space(ds.get()), H5Sclose, what);
  if (H5Sget_simple_extent_ndims(space.get()) != rank) {
    throw std::runtime_error(std::string("dataset /") + name + " has rank " +
                             std::to_string(H5Sget_simple_extent_ndims(space.get())) +
                             ", expected " + std::to_string(rank));
  }
  Ok(H5Sget_simple_extent_dims(space.get(), dims, nullptr), what);
  return ds;
}

H5T_class_t DatasetClass(hid_t ds, const char* name) {
  H5Handle type = Make(H5Dget_type(ds), H5Tclose, std::string("cannot read dataset /") + name);
  return H5Tget_class(type.get());
}

// The Fletcher-32 checksum of HDF5's filter (H5Z_FILTER_FLETCHER32): 16-bit big-endian words,
// an odd last byte as the high half of a word, the two sums folded to 16 bits.
uint32_t Fletcher32(const unsigned char* p, size_t n) {
  uint32_t a = 0, b = 0;
  for (size_t words = n / 2; words > 0;) {
    const size_t run = std::min<size_t>(words, 360);  // the sums cannot overflow in a run
    words -= run;
    for (size_t k = 0; k < run; ++k, p += 2) {
      a += (uint32_t(p[0]) << 8) | p[1];
      b += a;
    }
    a = (a & 0xffff) + (a >> 16);
    b = (b & 0xffff) + (b >> 16);
  }
  if (n % 2) {
    a += uint32_t(p[0]) << 8;
    b += a;
    a = (a & 0xffff) + (a >> 16);
    b = (b & 0xffff) + (b >> 16);
  }
  a = (a & 0xffff) + (a >> 16);
  b = (b & 0xffff) + (b >> 16);
  return (b << 16) | a;
}

// True when the last 4 bytes of a stored chunk are the checksum of the rest, as HDF5 checks it
// (little-endian; HDF5 also accepts the checksum with the bytes of each half swapped).
bool ChecksumMatches(const unsigned char* p, size_t n) {
  if (n < 4) return false;
  const uint32_t stored = uint32_t(LittleEndian(p + n - 4, 4));
  const uint32_t sum = Fletcher32(p, n - 4);
  const uint32_t swapped = ((sum & 0x00ff00ffu) << 8) | ((sum & 0xff00ff00u) >> 8);
  return stored == sum || stored == swapped;
}

// The number of bytes the zlib stream `in` inflates to, counting at most `limit` + 1 of them
// (through `scratch`); 0 when it is not a whole, valid stream.
uint64_t InflatedSize(const unsigned char* in, size_t size, uint64_t limit,
                      std::vector<unsigned char>& scratch) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return 0;
  z.next_in = const_cast<unsigned char*>(in);
  z.avail_in = uInt(std::min<size_t>(size, UINT32_MAX));
  uint64_t total = 0;
  int rc = Z_OK;
  while (rc == Z_OK && total <= limit) {
    z.next_out = scratch.data();
    z.avail_out = uInt(scratch.size());
    rc = inflate(&z, Z_NO_FLUSH);
    total += scratch.size() - z.avail_out;
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END ? total : 0;
}

// Deflate stores at most about 1032 input bytes per output byte, so a file of `file_size` bytes
// holds at most this many bytes of dataset values (with a margin for the metadata).
constexpr uint64_t kMaxExpansion = 1100;

// Checks, before HDF5 reads a dataset of `count` values of `value_bytes` each (as stored), what
// HDF5 and the reader would allocate for: the values must fit in a file of `file_size` bytes
// (a damaged dimension would make the reader allocate for it), and each stored chunk must lie
// in the file and be no larger than a chunk's values can be after the filters (HDF5 allocates
// a chunk's stored size, as the chunk index declares it, before it reads the chunk).
void CheckStorage(hid_t ds, const char* name, uint64_t count, uint64_t value_bytes,
                  uint64_t file_size) {
  const std::string what = std::string("dataset /") + name;
  if (value_bytes == 0 || count > (file_size + 4096) * kMaxExpansion / value_bytes)
    throw std::runtime_error(what + " claims " + std::to_string(count) +
                             " values, more than the file's " + std::to_string(file_size) +
                             " bytes can hold (the file is damaged)");
  H5Handle dcpl = Make(H5Dget_create_plist(ds), H5Pclose, "cannot open " + what);
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return;  // read in place, into the reader's buffer
  hsize_t chunk[H5S_MAX_RANK], dims[H5S_MAX_RANK];
  const int rank = H5Pget_chunk(dcpl.get(), H5S_MAX_RANK, chunk);
  H5Handle space = Make(H5Dget_space(ds), H5Sclose, "cannot open " + what);
  if (rank < 1 || H5Sget_simple_extent_ndims(space.get()) != rank ||
      H5Sget_simple_extent_dims(space.get(), dims, nullptr) != rank)
    throw std::runtime_error(what + " has a damaged chunk layout");
  uint64_t chunk_bytes = value_bytes;
  for (int k = 0; k < rank; ++k) {
    if (chunk[k] < 1 || chunk[k] > (uint64_t(1) << 26) / chunk_bytes)
      throw std::runtime_error(what + " has chunks larger than 64 MiB (the file is damaged)");
    chunk_bytes *= chunk[k];
  }
  const uint64_t most_stored = chunk_bytes + chunk_bytes / 1000 + 64;  // deflate's worst, checksum
  // The place of deflate in the filter pipeline (-1: none). HDF5 1.10 copies a whole chunk's
  // values out of what it got back from the filters, however few bytes that is: a chunk that
  // did not go through deflate must hold at least its values (shuffle keeps the size, the
  // checksum adds 4 bytes), and one that did must inflate to exactly its values, which is
  // checked here by inflating it. Only a Fletcher32 checksum may follow deflate (the order this
  // program writes: shuffle, deflate, checksum).
  int deflate = -1, checksum_after_deflate = -1;
  const int filters = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, config = 0;
    size_t values = 0;
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl.get(), unsigned(i), &flags, &values, nullptr, 0, nullptr, &config);
    if (id == H5Z_FILTER_DEFLATE) {
      deflate = i;
    } else if (deflate >= 0) {
      if (id != H5Z_FILTER_FLETCHER32 || checksum_after_deflate >= 0)
        throw std::runtime_error(what + " has a filter after deflate other than its checksum " +
                                 "(this program reads shuffle, deflate, Fletcher32)");
      checksum_after_deflate = i;
    }
  }
  if (deflate >= 32) throw std::runtime_error(what + " has a damaged filter pipeline");
  std::vector<unsigned char> stored_bytes, inflated(size_t(1) << 16);
  hsize_t offset[H5S_MAX_RANK] = {};
  for (;;) {  // every chunk, by its first coordinate
    unsigned mask = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t stored = 0;
    if (H5Dget_chunk_info_by_coord(ds, offset, &mask, &address, &stored) < 0)
      Hdf5Fail("cannot read the chunk index of " + what);
    if (address != HADDR_UNDEF &&
        (stored > most_stored || address > file_size || stored > file_size - address))
      throw std::runtime_error(what + " has a chunk of " + std::to_string(stored) +
                               " bytes at byte " + std::to_string(address) +
                               ", outside the file or larger than a chunk can be (the file is "
                               "damaged)");
    const bool compressed = deflate >= 0 && !(mask & (1u << deflate));
    if (address != HADDR_UNDEF && !compressed && stored < chunk_bytes)
      throw std::runtime_error(what + " has an uncompressed chunk of " + std::to_string(stored) +
                               " bytes at byte " + std::to_string(address) + ", fewer than its " +
                               std::to_string(chunk_bytes) + " bytes of values (the file is "
                               "damaged)");
    if (address != HADDR_UNDEF && compressed) {
      stored_bytes.resize(size_t(stored));
      uint32_t read_mask = 0;
      if (H5Dread_chunk(ds, H5P_DEFAULT, offset, &read_mask, stored_bytes.data()) < 0)
        Hdf5Fail("cannot read a chunk of " + what);
      const bool has_checksum =
          checksum_after_deflate >= 0 && !(mask & (1u << checksum_after_deflate));
      // A damaged chunk with a checksum is refused as HDF5 would refuse it.
      if (has_checksum && !ChecksumMatches(stored_bytes.data(), stored_bytes.size()))
        throw std::runtime_error(what + ": checksum failure in the chunk at byte " +
                                 std::to_string(address) + " (the file is corrupted)");
      const size_t deflated = size_t(stored) - (has_checksum ? 4 : 0);
      if (InflatedSize(stored_bytes.data(), deflated, chunk_bytes, inflated) != chunk_bytes)
        throw std::runtime_error(what + " has a chunk at byte " + std::to_string(address) +
                                 " that does not inflate to its " + std::to_string(chunk_bytes) +
                                 " bytes of values (the file is damaged)");
    }
    int k = rank - 1;
    for (; k >= 0; --k) {
      offset[k] += chunk[k];
      if (offset[k] < dims[k]) break;
      offset[k] = 0;
    }
    if (k < 0) break;
  }
}

// The size of one value of the dataset as stored.
uint64_t StoredValueBytes(hid_t ds, const char* name) {
  H5Handle type = Make(H5Dget_type(ds), H5Tclose, std::string("cannot read dataset /") + name);
  return H5Tget_size(type.get());
}

void ReadAll(hid_t ds, const char* name, hid_t mem_type, void* out, hsize_t count) {
  if (count == 0) return;
  Ok(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out),
     std::string("cannot read dataset /") + name);
}

std::vector<NodeRecord> ReadNodes(hid_t file, uint64_t file_size) {
  hsize_t dims[1];
  H5Handle ds = OpenDataset(file, "nodes", 1, dims);
  {
    H5Handle type = Make(H5Dget_type(ds.get()), H5Tclose, "cannot read dataset /nodes");
    if (H5Tget_class(type.get()) != H5T_COMPOUND)
      throw std::runtime_error("dataset /nodes is not a table of node records");
    for (const char* field :
         {"a", "b", "level", "kind", "parent", "first_child", "child_count", "factor"}) {
      const int k = H5Tget_member_index(type.get(), field);
      if (k < 0)
        throw std::runtime_error(std::string("dataset /nodes has no field '") + field + "'");
      if (H5Tget_member_class(type.get(), unsigned(k)) != H5T_INTEGER)
        throw std::runtime_error(std::string("field '") + field + "' of /nodes is not an integer");
    }
  }
  if (dims[0] < 1) throw std::runtime_error("dataset /nodes is empty (a tensor has a root node)");
  if (dims[0] > hsize_t(INT32_MAX)) throw std::runtime_error("dataset /nodes is too large");
  CheckStorage(ds.get(), "nodes", dims[0], StoredValueBytes(ds.get(), "nodes"), file_size);
  std::vector<NodeRecord> nodes(dims[0]);
  H5Handle mem_type = MemoryNodeType();
  ReadAll(ds.get(), "nodes", mem_type.get(), nodes.data(), dims[0]);
  return nodes;
}

std::vector<float> ReadFactors(hid_t file, uint64_t file_size) {
  hsize_t dims[1];
  H5Handle ds = OpenDataset(file, "factors", 1, dims);
  if (DatasetClass(ds.get(), "factors") != H5T_FLOAT)
    throw std::runtime_error("dataset /factors is not floating point");
  CheckStorage(ds.get(), "factors", dims[0], StoredValueBytes(ds.get(), "factors"), file_size);
  std::vector<float> factors(dims[0]);
  ReadAll(ds.get(), "factors", H5T_NATIVE_FLOAT, factors.data(), dims[0]);
  return factors;
}

// The optional /blocks table (empty if absent); must have one row of 8 per node.
std::vector<int32_t> ReadBlocks(hid_t file, size_t node_count, uint64_t file_size) {
  const htri_t e = H5Lexists(file, "blocks", H5P_DEFAULT);
  if (e < 0) Hdf5Fail("cannot look up dataset /blocks");
  if (e == 0) return {};
  hsize_t dims[2];
  H5Handle ds = OpenDataset(file, "blocks", 2, dims);
  if (dims[0] != node_count || dims[1] != 8) {
    throw std::runtime_error("sizes inconsistent: /blocks is " + std::to_string(dims[0]) + " x " +
                             std::to_string(dims[1]) + ", expected " + std::to_string(node_count) +
                             " x 8 (one row per node)");
  }
  if (DatasetClass(ds.get(), "blocks") != H5T_INTEGER)
    throw std::runtime_error("dataset /blocks is not integer");
  CheckStorage(ds.get(), "blocks", node_count * 8, StoredValueBytes(ds.get(), "blocks"), file_size);
  std::vector<int32_t> blocks(node_count * 8);
  ReadAll(ds.get(), "blocks", H5T_NATIVE_INT32, blocks.data(), node_count * 8);
  return blocks;
}

// Checks the records beyond what HierarchicalTensor::Validate() covers, and converts them.
std::vector<Node> ToNodes(const std::vector<NodeRecord>& records) {
  std::vector<Node> nodes(records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    const NodeRecord& r = records[i];
    const std::string at = "node " + std::to_string(i) + ": ";
    if (r.kind < 0 || r.kind > int32_t(NodeKind::kSubdivided))
      throw std::runtime_error(at + "unknown kind " + std::to_string(r.kind));
    Node& n = nodes[i];
    n.a = r.a;
    n.b = r.b;
    n.level = r.level;
    n.kind = static_cast<NodeKind>(r.kind);
    n.parent = r.parent;
    n.first_child = r.first_child;
    n.child_count = r.child_count;
    n.factor = r.factor;
    if (n.factor < -1) throw std::runtime_error(at + "negative factor offset");
    if (n.kind == NodeKind::kRank1 && n.factor < 0)
      throw std::runtime_error(at + "rank-1 leaf without factors");
    if ((n.kind == NodeKind::kEmpty || n.kind == NodeKind::kSubdivided) && n.factor != -1)
      throw std::runtime_error(at + std::string(NodeKindName(n.kind)) + " node with factors");
    if (n.kind != NodeKind::kSubdivided && (n.first_child != -1 || n.child_count != 0))
      throw std::runtime_error(at + std::string(NodeKindName(n.kind)) + " node with children");
  }
  return nodes;
}

// After Validate(): every non-root node is a child of its parent, one level below it.
void CheckTree(const std::vector<Node>& nodes) {
  if (nodes[0].level != 0) throw std::runtime_error("node 0: root level is not 0");
  for (size_t i = 1; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    const std::string at = "node " + std::to_string(i) + ": ";
    if (n.parent < 0 || size_t(n.parent) >= nodes.size())
      throw std::runtime_error(at + "parent out of range");
    const Node& p = nodes[size_t(n.parent)];
    if (p.kind != NodeKind::kSubdivided || int64_t(i) < p.first_child ||
        int64_t(i) >= int64_t(p.first_child) + p.child_count)
      throw std::runtime_error(at + "not among the children of its parent");
    if (n.level != p.level + 1) throw std::runtime_error(at + "level is not its parent's + 1");
  }
}

// --- A guard against a loop in HDF5 ---

// Reads `n` bytes at `offset` of the file into `out`; false when they are not all there.
using ReadAt = std::function<bool(uint64_t offset, unsigned char* out, size_t n)>;

// HDF5 1.10 loops forever reading a global heap collection (where variable-length strings such
// as the 'format' attribute are kept) in which an object does not move its walk forward: a
// free-space object of size 0, or a size that wraps the offset around. Every place HDF5 would
// read as a collection begins with "GCOL"; this walks each as H5HG__cache_heap_deserialize does
// (16-byte header: "GCOL", version 1, 3 reserved, 8-byte size; then 16-byte object headers:
// index, reference count, reserved, 8-byte size, the object padded to 8 bytes) and refuses the
// file at the first that would not end, or whose object runs past the collection's end (HDF5
// then copies from beyond its buffer, or, for the free space, moves its pointer around the
// address space and reads wherever it lands). Collections that run past the end of the file are
// skipped: HDF5 cannot load them.
void CheckGlobalHeaps(uint64_t file_size, const ReadAt& read) {
  constexpr size_t kChunk = size_t(1) << 20;
  static const unsigned char kMagic[4] = {'G', 'C', 'O', 'L'};
  // No larger than the file: a small file (or a fuzzed one) should not cost a 1 MiB buffer.
  std::vector<unsigned char> buf(size_t(std::min<uint64_t>(kChunk + 3, file_size)));
  auto check = [&](uint64_t at) {
    unsigned char h[16];
    if (!read(at, h, sizeof h) || h[4] != 1) return;
    const uint64_t size = LittleEndian(h + 8, 8);
    if (size > file_size - at) return;
    for (uint64_t p = 16; p < size && p + 16 <= size;) {
      unsigned char o[16];
      if (!read(at + p, o, sizeof o)) return;
      const uint64_t index = LittleEndian(o, 2), object = LittleEndian(o + 8, 8);
      const uint64_t need = index > 0 ? 16 + 8 * ((object + 7) / 8) : object;  // wraps as HDF5's
      // HDF5 copies an object of this size from the collection when it is read.
      if (index > 0 && object > size - p - 16) {
        throw std::runtime_error("damaged global heap at byte " + std::to_string(at) +
                                 " (object at byte " + std::to_string(at + p) + " of " +
                                 std::to_string(object) + " bytes runs past its collection)");
      }
      // The free-space object (index 0) ends the walk at its end: HDF5 moves its pointer by its
      // size, which past the collection's end wraps the pointer around the address space.
      if (index == 0 && object > size - p) {
        throw std::runtime_error("damaged global heap at byte " + std::to_string(at) +
                                 " (free space at byte " + std::to_string(at + p) + " of " +
                                 std::to_string(object) + " bytes runs past its collection)");
      }
      if (p + need <= p) {
        throw std::runtime_error("damaged global heap at byte " + std::to_string(at) +
                                 " (object at byte " + std::to_string(at + p) +
                                 " has an impossible size " + std::to_string(object) + ")");
      }
      p += need;
    }
  };
  // Scan in chunks that overlap by 3 bytes, so that a signature across a boundary is seen.
  for (uint64_t start = 0; start < file_size; start += kChunk) {
    const size_t n = size_t(std::min<uint64_t>(kChunk + 3, file_size - start));
    if (n < 4 || !read(start, buf.data(), n)) return;
    for (const unsigned char* q = buf.data();
         (q = static_cast<const unsigned char*>(std::memchr(q, 'G', size_t(buf.data() + n - q))));
         ++q) {
      if (q + 4 <= buf.data() + n && std::memcmp(q, kMagic, 4) == 0)
        check(start + uint64_t(q - buf.data()));
    }
  }
}

void CheckGlobalHeaps(const std::string& path, uint64_t file_size) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throw std::runtime_error(std::string("cannot open: ") + std::strerror(errno));
  CheckGlobalHeaps(file_size, [&](uint64_t offset, unsigned char* out, size_t n) {
    return offset <= uint64_t(INT64_MAX) && ::fseeko(f.get(), off_t(offset), SEEK_SET) == 0 &&
           std::fread(out, 1, n, f.get()) == n;
  });
}

void CheckGlobalHeaps(const unsigned char* data, size_t size) {
  CheckGlobalHeaps(uint64_t(size), [&](uint64_t offset, unsigned char* out, size_t n) {
    if (offset > size || n > size - offset) return false;
    std::memcpy(out, data + offset, n);
    return true;
  });
}

// Reads the tensor from an open file (on disk or an in-memory image) and closes it.
HierarchicalTensor ReadOpenFile(H5Handle file, uint64_t file_size) {
  if (!HasAttribute(file.get(), "format"))
    throw std::runtime_error("not a symphoto tensor file (no 'format' attribute)");
  const std::string format = ReadStringAttribute(file.get(), "format");
  if (format != kFormatName) {
    throw std::runtime_error("not a symphoto tensor file (format is '" + format + "', expected '" +
                             kFormatName + "')");
  }
  const int32_t version = ReadIntAttribute(file.get(), "version");
  if (version != kFormatVersion) {
    throw std::runtime_error("wrong format version " + std::to_string(version) +
                             " (this program reads version " + std::to_string(kFormatVersion) +
                             ")");
  }
  const int32_t width = ReadIntAttribute(file.get(), "width");
  const int32_t height = ReadIntAttribute(file.get(), "height");
  const int32_t channels = ReadIntAttribute(file.get(), "channels");
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide ||
      int64_t(width) * height > kMaxRays)
    throw std::runtime_error("implausible ray image size " + std::to_string(width) + "x" +
                             std::to_string(height));
  if (channels != 1 && channels != 3)
    throw std::runtime_error("channels is " + std::to_string(channels) + ", expected 1 or 3");
  const std::string suspect =
      HasAttribute(file.get(), "suspect") ? ReadStringAttribute(file.get(), "suspect") : std::string();

  const std::vector<NodeRecord> records = ReadNodes(file.get(), file_size);
  std::vector<float> factors = ReadFactors(file.get(), file_size);
  const std::vector<int32_t> blocks = ReadBlocks(file.get(), records.size(), file_size);
  if (!file.Close()) Hdf5Fail("cannot close");

  std::vector<Node> nodes = ToNodes(records);
  HierarchicalTensor t(width, height, channels);
  t.Assign(std::move(nodes), std::move(factors));
  t.set_suspect(suspect);
  try {
    t.Validate();
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("invalid tensor: ") + e.what());
  }
  CheckTree(t.nodes());
  int64_t needed = 0;
  for (const Node& n : t.nodes()) needed += NeededFactors(n, t.tree(), channels);
  if (needed != int64_t(t.factors().size())) {
    throw std::runtime_error("sizes inconsistent: the nodes need " + std::to_string(needed) +
                             " factor values, /factors holds " +
                             std::to_string(t.factors().size()));
  }
  // The block table is redundant; a mismatch means the file was written with another block
  // numbering (or is damaged), so the block ids cannot be trusted.
  for (size_t i = 0; i < blocks.size() / 8; ++i) {
    const Node& n = t.nodes()[i];
    const Block& a = t.tree().block(n.a);
    const Block& b = t.tree().block(n.b);
    const int32_t want[8] = {a.x, a.y, a.w, a.h, b.x, b.y, b.w, b.h};
    if (!std::equal(want, want + 8, blocks.begin() + std::ptrdiff_t(i * 8)))
      throw std::runtime_error("sizes inconsistent: /blocks disagrees with the block ids of node " +
                               std::to_string(i));
  }
  return t;
}

HierarchicalTensor ReadHdf5(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw std::runtime_error(std::string("cannot open: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw std::runtime_error("is a directory, not a tensor file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) Hdf5Fail("cannot open");
  if (is_hdf5 == 0) throw std::runtime_error("not an HDF5 file");
  CheckGlobalHeaps(path, uint64_t(st.st_size));

  H5Handle fapl = Make(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
  Ok(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "file access properties");
  return ReadOpenFile(
      Make(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "cannot open"),
      uint64_t(st.st_size));
}

// The HDF5 signature, which a file holds at offset 0, 512, 1024, 2048, ... (a user block may
// precede the superblock).
bool HasHdf5Signature(const unsigned char* data, size_t size) {
  static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  for (size_t offset = 0; offset + sizeof kSignature <= size; offset = offset ? offset * 2 : 512) {
    if (std::memcmp(data + offset, kSignature, sizeof kSignature) == 0) return true;
  }
  return false;
}

HierarchicalTensor ReadHdf5Image(const void* data, size_t size) {
  if (size == 0 || !HasHdf5Signature(static_cast<const unsigned char*>(data), size))
    throw std::runtime_error("not an HDF5 file");
  CheckGlobalHeaps(static_cast<const unsigned char*>(data), size);
  // The core driver opens a copy of the image, read only, with no backing file.
  H5Handle fapl = Make(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
  Ok(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "file access properties");
  Ok(H5Pset_fapl_core(fapl.get(), 64 * 1024, 0), "file access properties");
  Ok(H5Pset_file_image(fapl.get(), const_cast<void*>(data), size), "file access properties");
  return ReadOpenFile(
      Make(H5Fopen("memory image", H5F_ACC_RDONLY, fapl.get()), H5Fclose, "cannot open"),
      uint64_t(size));
}

}  // namespace

void WriteTensorFile(const std::string& path, const HierarchicalTensor& tensor) {
  WriteTensorFile(path, tensor, tensor.suspect());
}

void WriteTensorFile(const std::string& path, const HierarchicalTensor& tensor,
                     const std::string& suspect) {
  FileContent content;
  try {
    tensor.Validate();
    content = Compact(tensor);
    content.suspect = suspect;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write an invalid tensor: " + e.what());
  }
  KeptImage image;
  try {
    QuietHdf5Errors quiet;
    WriteHdf5Image(content, image);
  } catch (const std::exception& e) {
    H5Eclear2(H5E_DEFAULT);
    throw FileWriteError(path, 0, path + ": " + e.what());
  }
  content = FileContent();  // the image holds it all now
  WriteFileAtomically(path, image.kept, image.kept_size);
}

HierarchicalTensor ReadTensorFile(const std::string& path) {
  QuietHdf5Errors quiet;
  try {
    return ReadHdf5(path);
  } catch (const std::exception& e) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error(path + ": " + e.what());
  }
}

HierarchicalTensor ReadTensorFileImage(const void* data, size_t size, const std::string& name) {
  QuietHdf5Errors quiet;
  try {
    return ReadHdf5Image(data, size);
  } catch (const std::exception& e) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error(name + ": " + e.what());
  }
}

}  // namespace sp::core
