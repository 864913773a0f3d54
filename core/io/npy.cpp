#include "core/io/npy.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/io/atomic_file.h"

namespace sp::core {

namespace {

// The .npy format (NumPy's format.py documents it): the magic "\x93NUMPY", a major and minor
// version byte, the header length (uint16 little-endian for version 1, uint32 for versions 2 and
// 3), then the header: a Python dict literal with the keys 'descr', 'fortran_order' and 'shape',
// padded with spaces and ending in '\n'. The raw array data follows.
constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr uint32_t kMaxHeaderBytes = 1u << 20;  // real headers are < 200 bytes
constexpr size_t kChunkBytes = size_t(1) << 20;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

bool HostIsLittleEndian() {
  const uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// Endian-independent decoding of little-endian values.
float DecodeF4(const unsigned char* p) {
  const uint32_t bits =
      uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

double DecodeF8(const unsigned char* p) {
  uint64_t bits = 0;
  for (int k = 7; k >= 0; --k) bits = (bits << 8) | uint64_t(p[k]);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void EncodeF4(float v, unsigned char* p) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  for (int k = 0; k < 4; ++k) p[k] = static_cast<unsigned char>(bits >> (8 * k));
}

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t k = 0; k < shape.size(); ++k) {
    if (k > 0) s += ", ";
    s += std::to_string(shape[k]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// "entry (i, j), channel k (ray i = pixel (x, y), ray j = pixel (x, y))".
std::string EntryText(int64_t i, int64_t j, int k, int width) {
  auto pixel = [width](int64_t ray) {
    return "ray " + std::to_string(ray) + " = pixel (" + std::to_string(ray % width) + ", " +
           std::to_string(ray / width) + ")";
  };
  return "entry (" + std::to_string(i) + ", " + std::to_string(j) + "), channel " +
         std::to_string(k) + " (" + pixel(i) + ", " + pixel(j) + ")";
}

std::string NonFiniteName(double v) {
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "+Inf" : "-Inf";
}

// What the header says.
struct NpyHeader {
  int item_bytes = 0;  // 4 (float32) or 8 (float64)
  bool fortran_order = false;
  std::vector<int64_t> shape;
};

// A parser of the header's dict literal, e.g. {'descr': '<f4', 'fortran_order': False,
// 'shape': (1024, 1024), }. Accepts either quote, any spacing, trailing commas and keys in any
// order (also Python 2's "1024L"); throws std::runtime_error (without the path) on anything else.
class HeaderParser {
 public:
  explicit HeaderParser(const std::string& text) : s_(text) {}

  NpyHeader Parse() {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    Space();
    Expect('{', "the header is not a dict");
    Space();
    while (!Peek('}')) {
      const std::string key = String("a key");
      Space();
      Expect(':', "':' after key '" + key + "'");
      Space();
      if (key == "descr") {
        Duplicate(have_descr, key);
        h.item_bytes = Descr();
      } else if (key == "fortran_order") {
        Duplicate(have_order, key);
        h.fortran_order = Bool(key);
      } else if (key == "shape") {
        Duplicate(have_shape, key);
        h.shape = Tuple();
      } else {
        throw std::runtime_error("header has an unexpected key '" + key + "'");
      }
      Space();
      if (Peek(',')) {
        ++pos_;
        Space();
      } else if (!Peek('}')) {
        Fail("',' or '}'");
      }
    }
    ++pos_;
    Space();
    if (pos_ != s_.size()) Fail("the end of the header");
    if (!have_descr) throw std::runtime_error("header has no 'descr' (dtype)");
    if (!have_order) throw std::runtime_error("header has no 'fortran_order'");
    if (!have_shape) throw std::runtime_error("header has no 'shape'");
    return h;
  }

 private:
  [[noreturn]] void Fail(const std::string& expected) const {
    throw std::runtime_error("malformed header: expected " + expected + " at character " +
                             std::to_string(pos_) + " of \"" + Printable() + "\"");
  }

  std::string Printable() const {
    std::string t;
    for (char c : s_) {
      if (c == '\n') break;
      t += (c >= 32 && c < 127) ? c : '?';
    }
    while (!t.empty() && t.back() == ' ') t.pop_back();
    return t;
  }

  static void Duplicate(bool& seen, const std::string& key) {
    if (seen) throw std::runtime_error("header repeats the key '" + key + "'");
    seen = true;
  }

  void Space() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  bool Peek(char c) const { return pos_ < s_.size() && s_[pos_] == c; }
  void Expect(char c, const std::string& what) {
    if (!Peek(c)) Fail(what);
    ++pos_;
  }

  std::string String(const std::string& what) {
    if (!Peek('\'') && !Peek('"')) Fail(what + " (a quoted string)");
    const char quote = s_[pos_++];
    std::string out;
    while (pos_ < s_.size() && s_[pos_] != quote) {
      if (s_[pos_] == '\\') Fail(what + " without escapes");
      out += s_[pos_++];
    }
    Expect(quote, "the closing quote of " + what);
    return out;
  }

  bool Bool(const std::string& key) {
    for (const char* word : {"True", "False"}) {
      const size_t len = std::strlen(word);
      if (s_.compare(pos_, len, word) == 0) {
        pos_ += len;
        return word[0] == 'T';
      }
    }
    Fail("True or False for '" + key + "'");
  }

  // Returns the item size (4 or 8) of a little-endian float dtype; refuses anything else.
  int Descr() {
    if (Peek('[')) throw std::runtime_error("dtype is a structured type, not float32 or float64");
    const std::string d = String("the dtype");
    const bool native_le = HostIsLittleEndian();
    // '|' means "byte order not applicable" and is only legal for one-byte types; '=' is the
    // host's order.
    const bool little = !d.empty() && (d[0] == '<' || (d[0] == '=' && native_le));
    if (d.size() == 3 && d[1] == 'f' && (d[2] == '4' || d[2] == '8')) {
      if (little) return d[2] - '0';
      if (d[0] == '>' || d[0] == '=')
        throw std::runtime_error("dtype '" + d +
                                 "' is big-endian; only little-endian float32 "
                                 "or float64 is supported");
    }
    throw std::runtime_error("dtype '" + d + "' is not float32 or float64");
  }

  std::vector<int64_t> Tuple() {
    Expect('(', "a tuple for 'shape'");
    std::vector<int64_t> dims;
    Space();
    while (!Peek(')')) {
      if (pos_ >= s_.size() || s_[pos_] < '0' || s_[pos_] > '9') Fail("a dimension in 'shape'");
      int64_t v = 0;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') {
        if (v > (INT64_MAX - 9) / 10) throw std::runtime_error("header: a dimension is too large");
        v = v * 10 + (s_[pos_++] - '0');
      }
      if (Peek('L')) ++pos_;
      dims.push_back(v);
      Space();
      if (Peek(',')) {
        ++pos_;
        Space();
      } else if (!Peek(')')) {
        Fail("',' or ')' in 'shape'");
      }
    }
    ++pos_;
    return dims;
  }

  const std::string& s_;
  size_t pos_ = 0;
};

}  // namespace

DenseTransport ReadNpyTransport(const std::string& path, int width, int height) {
  if (width < 1 || height < 1) {
    Fail(path, "invalid ray image size --width " + std::to_string(width) + " --height " +
                   std::to_string(height));
  }
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) Fail(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(::fileno(file.get()), &st) != 0)
    Fail(path, std::string("cannot stat: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) Fail(path, "is a directory, not a .npy file");
  const int64_t file_bytes = int64_t(st.st_size);

  // Preamble: magic, version, header length.
  unsigned char pre[12];
  if (std::fread(pre, 1, 8, file.get()) != 8 || std::memcmp(pre, kMagic, kMagicSize) != 0)
    Fail(path, "not a .npy file (bad magic; expected \\x93NUMPY)");
  const int major = pre[6], minor = pre[7];
  uint32_t header_len = 0;
  int64_t preamble = 0;
  if (major == 1) {
    if (std::fread(pre + 8, 1, 2, file.get()) != 2) Fail(path, "header truncated");
    header_len = uint32_t(pre[8]) | (uint32_t(pre[9]) << 8);
    preamble = 10;
  } else if (major == 2 || major == 3) {  // 3.0 only allows UTF-8 in the header
    if (std::fread(pre + 8, 1, 4, file.get()) != 4) Fail(path, "header truncated");
    header_len = uint32_t(pre[8]) | (uint32_t(pre[9]) << 8) | (uint32_t(pre[10]) << 16) |
                 (uint32_t(pre[11]) << 24);
    preamble = 12;
  } else {
    Fail(path, "unsupported .npy format version " + std::to_string(major) + "." +
                   std::to_string(minor) + " (1.0, 2.0 and 3.0 are read)");
  }
  if (header_len > kMaxHeaderBytes)
    Fail(path, "header length " + std::to_string(header_len) + " is implausible");
  std::string header(header_len, '\0');
  if (header_len > 0 && std::fread(&header[0], 1, header_len, file.get()) != header_len)
    Fail(path, "header truncated");

  NpyHeader h;
  try {
    h = HeaderParser(header).Parse();
  } catch (const std::exception& e) {
    Fail(path, e.what());
  }
  if (h.fortran_order)
    Fail(path, "fortran_order is True; save a C-ordered array (numpy.ascontiguousarray)");

  const int64_t n = int64_t(width) * height;
  const bool two_d = h.shape.size() == 2;
  const bool rgb = h.shape.size() == 3 && h.shape[2] == 3;
  if (!two_d && !rgb) Fail(path, "shape " + ShapeText(h.shape) + " is not (n, n) or (n, n, 3)");
  if (h.shape[0] != n || h.shape[1] != n) {
    Fail(path, "shape " + ShapeText(h.shape) + " does not match --width " + std::to_string(width) +
                   " --height " + std::to_string(height) + " (n = " + std::to_string(n) + ")");
  }
  const int channels = rgb ? 3 : 1;
  const int64_t values = n * n * channels;
  const int64_t need = values * h.item_bytes;
  const int64_t have = file_bytes - preamble - int64_t(header_len);
  if (have < need)
    Fail(path,
         "payload truncated: " + std::to_string(have) + " of " + std::to_string(need) + " bytes");
  if (have > need) {
    Fail(path, std::to_string(have - need) + " bytes after the payload of " + std::to_string(need) +
                   " bytes (the file holds more than the header's shape)");
  }

  DenseTransport t;
  t.width = width;
  t.height = height;
  t.channel.assign(size_t(channels), Eigen::MatrixXf(n, n));

  // Stream the payload in chunks of whole values; element e of the C-ordered array is
  // (i, j, k) with e = (i * n + j) * channels + k.
  const size_t item = size_t(h.item_bytes);
  std::vector<unsigned char> buf(kChunkBytes - kChunkBytes % item);
  int64_t e = 0;
  while (e < values) {
    const size_t want = size_t(std::min<int64_t>(int64_t(buf.size() / item), values - e));
    const size_t got = std::fread(buf.data(), item, want, file.get());
    if (got != want) {
      Fail(path, "payload truncated: " + std::to_string((e + int64_t(got)) * h.item_bytes) +
                     " of " + std::to_string(need) + " bytes");
    }
    for (size_t q = 0; q < want; ++q, ++e) {
      const int k = int(e % channels);
      const int64_t ij = e / channels;
      const int64_t i = ij / n, j = ij % n;
      float v;
      if (item == 4) {
        v = DecodeF4(&buf[q * 4]);
        if (!std::isfinite(v)) Fail(path, NonFiniteName(double(v)) + " at " + EntryText(i, j, k, width));
      } else {
        const double d = DecodeF8(&buf[q * 8]);
        if (!std::isfinite(d)) Fail(path, NonFiniteName(d) + " at " + EntryText(i, j, k, width));
        if (std::abs(d) > double(FLT_MAX)) {
          Fail(path, "value " + std::to_string(d) + " at " + EntryText(i, j, k, width) +
                         " is out of float32 range");
        }
        v = static_cast<float>(d);
      }
      t.channel[size_t(k)](i, j) = v;
    }
  }
  return t;
}

void WriteNpyTransport(const std::string& path, const DenseTransport& transport) {
  const int channels = transport.channels();
  const int64_t n = transport.rays();
  if (transport.width < 1 || transport.height < 1)
    Fail(path, "cannot write a transport of size " + std::to_string(transport.width) + "x" +
                   std::to_string(transport.height));
  if (channels != 1 && channels != 3)
    Fail(path, "cannot write a transport with " + std::to_string(channels) + " channels (1 or 3)");
  for (int k = 0; k < channels; ++k) {
    const Eigen::MatrixXf& m = transport.channel[size_t(k)];
    if (m.rows() != n || m.cols() != n) {
      Fail(path, "channel " + std::to_string(k) + " is " + std::to_string(m.rows()) + " x " +
                     std::to_string(m.cols()) + ", not n x n with n = " + std::to_string(n));
    }
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (!std::isfinite(m(i, j)))
          Fail(path, "cannot write " + NonFiniteName(double(m(i, j))) + " at " +
                         EntryText(i, j, k, transport.width));
  }

  std::string dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) +
                     ", " + std::to_string(n) + (channels == 3 ? ", 3" : "") + "), }";
  // Pad so that the data starts on a 64-byte boundary, as NumPy does.
  const bool v2 = dict.size() + 1 + 10 > 65535;
  const size_t preamble = v2 ? 12 : 10;
  const size_t total = (preamble + dict.size() + 1 + 63) / 64 * 64;
  dict.append(total - preamble - dict.size() - 1, ' ');
  dict += '\n';
  std::string head(kMagic, kMagicSize);
  head += static_cast<char>(v2 ? 2 : 1);
  head += '\0';
  const uint32_t len = uint32_t(dict.size());
  for (size_t k = 0; k < (v2 ? 4u : 2u); ++k) head += static_cast<char>((len >> (8 * k)) & 0xff);
  head += dict;

  WriteFileAtomically(path, [&](const std::string& temp) {
    File out(std::fopen(temp.c_str(), "wb"));
    if (!out)
      throw std::runtime_error(std::string("cannot create the file: ") + std::strerror(errno));
    auto put = [&](const void* p, size_t bytes) {
      if (std::fwrite(p, 1, bytes, out.get()) != bytes)
        throw std::runtime_error(std::string("cannot write the file: ") + std::strerror(errno));
    };
    put(head.data(), head.size());
    std::vector<unsigned char> row(size_t(n * channels) * 4);
    for (int64_t i = 0; i < n; ++i) {
      size_t q = 0;
      for (int64_t j = 0; j < n; ++j)
        for (int k = 0; k < channels; ++k, q += 4)
          EncodeF4(transport.channel[size_t(k)](i, j), &row[q]);
      put(row.data(), row.size());
    }
    std::FILE* f = out.release();
    if (std::fclose(f) != 0)
      throw std::runtime_error(std::string("cannot write the file: ") + std::strerror(errno));
  });
}

}  // namespace sp::core
