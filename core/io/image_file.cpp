#include "core/io/image_file.h"

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/atomic_file.h"

namespace sp::core {

namespace {

// Sanity bound on the pixels of an image read from a file (a 16k x 16k image).
constexpr int64_t kMaxPixels = int64_t(1) << 28;
// How many times its compressed size a file's image data can be: deflate (PNG, OpenEXR's ZIP and
// PXR24) packs at most 1032:1, RLE 64:1, PIZ and B44 less. A header that claims more pixels than
// that is damaged (or hostile), and is refused before anything of that size is allocated.
constexpr int64_t kMaxCompression = 1100;

// An error whose message already names the file.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw FileError(path + ": " + what);
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// ".exr" for "dir/a.b/Image.EXR", "" when the file name has no extension.
std::string Extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return Lowercase(path.substr(dot));
}

std::string PixelText(int64_t row, int width) {
  return "pixel (" + std::to_string(row % width) + ", " + std::to_string(row / width) + ")";
}

std::string ValueName(double v) {
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "+Inf" : "-Inf";
}

// Refuses an image that cannot be written: size, channel count, non-finite values.
void CheckWritable(const std::string& path, const ImageFile& image) {
  if (image.width < 1 || image.height < 1)
    Fail(path, "cannot write an image of size " + std::to_string(image.width) + "x" +
                   std::to_string(image.height));
  if (image.pixels.rows() != int64_t(image.width) * image.height)
    Fail(path, "image has " + std::to_string(image.pixels.rows()) + " pixels, but " +
                   std::to_string(image.width) + "x" + std::to_string(image.height) + " = " +
                   std::to_string(int64_t(image.width) * image.height));
  if (image.pixels.cols() != 1 && image.pixels.cols() != 3)
    Fail(path,
         "image has " + std::to_string(image.pixels.cols()) + " channels (1 or 3 are written)");
  int64_t row = 0;
  int channel = 0;
  if (!AllFinite(image.pixels, &row, &channel))
    Fail(path, "cannot write " + ValueName(image.pixels(row, channel)) + " at " +
                   PixelText(row, image.width) + ", channel " + std::to_string(channel));
}

void CheckSize(const std::string& path, int64_t width, int64_t height) {
  // Divided, not multiplied: a header may claim 2^32 x 2^32, whose product overflows.
  if (width < 1 || height < 1 || width > kMaxPixels / height)
    Fail(path, "implausible image size " + std::to_string(width) + "x" + std::to_string(height));
}

// Refuses an image of `width` x `height` whose samples take at least `stored_bytes` uncompressed
// when the file holds only `file_bytes`.
void CheckCompressedSize(const std::string& path, int64_t width, int64_t height,
                         int64_t stored_bytes, int64_t file_bytes) {
  if (stored_bytes / kMaxCompression > file_bytes)
    Fail(path, "claims " + std::to_string(width) + "x" + std::to_string(height) +
                   " pixels, more than its " + std::to_string(file_bytes) +
                   " bytes can hold (the file is damaged)");
}

std::vector<unsigned char> ReadWholeFile(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) Fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> data;
  unsigned char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) data.insert(data.end(), buf, buf + n);
  if (std::ferror(f.get())) Fail(path, std::string("cannot read: ") + std::strerror(errno));
  return data;
}

// --- OpenEXR ---

uint32_t LittleEndian32(const unsigned char* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

// The size of an attribute type that OpenEXR 3.1 reads with a fixed layout, whatever size the
// file declares for it; 0 for the types read by their declared size or of variable layout.
int64_t FixedExrAttributeSize(const std::string& type) {
  static const std::map<std::string, int64_t> kSizes = {
      {"box2i", 16},  {"box2f", 16},   {"chromaticities", 32}, {"compression", 1},
      {"double", 8},  {"envmap", 1},   {"float", 4},           {"int", 4},
      {"keycode", 28}, {"lineOrder", 1}, {"m33f", 36},         {"m33d", 72},
      {"m44f", 64},   {"m44d", 128},   {"rational", 8},        {"timecode", 8},
      {"tiledesc", 9}, {"v2i", 8},     {"v2f", 8},             {"v2d", 16},
      {"v3i", 12},    {"v3f", 12},     {"v3d", 24},            {"deepImageState", 1}};
  const auto it = kSizes.find(type);
  return it == kSizes.end() ? 0 : it->second;
}

// Checks, before OpenEXR sees the file, what OpenEXR would trust and allocate for: every
// attribute of every header lies inside the file and takes exactly its declared bytes as
// OpenEXR reads it (a fixed-layout type has its size; a channel list ends on its last byte, as
// OpenEXR reads channels up to the empty name, past the declared size); each data window is of
// a plausible size for the file's length; a preview image, a string vector and a chunk count
// fit in their attribute or the file. (OpenEXR 3.1 allocates what an attribute declares before
// reading it, so an attribute read out of step allocates whatever the next bytes say.)
void CheckExrHeaders(const std::string& path, const std::vector<unsigned char>& d) {
  auto bad = [&path](const std::string& what) { Fail(path, "cannot read OpenEXR: " + what); };
  const int64_t size = int64_t(d.size());
  if (d.size() < 8 || LittleEndian32(d.data()) != 20000630u)
    bad("not an OpenEXR file (bad magic number)");
  const uint32_t flags = LittleEndian32(&d[4]);
  const bool multipart = (flags & 0x1000u) != 0;
  const size_t max_name = (flags & 0x400u) ? 255 : 31;
  size_t pos = 8;
  auto truncated = [&]() { bad("the header is truncated or damaged"); };
  auto text = [&]() {
    const size_t start = pos;
    while (pos < d.size() && d[pos] != 0 && pos - start <= max_name) ++pos;
    if (pos >= d.size() || d[pos] != 0) truncated();
    return std::string(reinterpret_cast<const char*>(&d[start]), pos++ - start);
  };
  for (int headers = 0;; ++headers) {
    for (;;) {  // the attributes of one header, up to a null byte
      if (pos >= d.size()) truncated();
      if (d[pos] == 0) {
        ++pos;
        break;
      }
      const std::string name = text(), type = text();
      if (pos + 4 > d.size()) truncated();
      const int64_t len = int32_t(LittleEndian32(&d[pos]));
      pos += 4;
      if (len < 0 || len > size - int64_t(pos))
        bad("attribute '" + name + "' claims " + std::to_string(len) +
            " bytes, more than the file holds (the file is damaged)");
      const unsigned char* v = &d[pos];
      const int64_t fixed = FixedExrAttributeSize(type);
      if (fixed > 0 && len != fixed)
        bad("attribute '" + name + "' of type " + type + " takes " + std::to_string(len) +
            " bytes, not " + std::to_string(fixed) + " (the file is damaged)");
      if (type == "chlist") {
        int64_t at = 0;
        while (at < len && v[at] != 0) {  // a channel: its name, then 16 bytes
          const int64_t start = at;
          while (at < len && v[at] != 0 && at - start < 255) ++at;
          if (at >= len || v[at] != 0 || len - at - 1 < 16)
            bad("channel list '" + name + "' is damaged");
          at += 1 + 16;
        }
        if (at != len - 1) bad("channel list '" + name + "' is damaged");
      }
      if (name == "dataWindow" && type == "box2i" && len == 16) {
        const int64_t w = int64_t(int32_t(LittleEndian32(v + 8))) - int32_t(LittleEndian32(v)) + 1;
        const int64_t h =
            int64_t(int32_t(LittleEndian32(v + 12))) - int32_t(LittleEndian32(v + 4)) + 1;
        CheckSize(path, w, h);
        CheckCompressedSize(path, w, h, w * h * 2, size);  // at least one half channel
      } else if (type == "preview") {
        // OpenEXR reads the width, the height and then exactly 4 bytes per preview pixel.
        if (len < 8 || (len - 8) % 4 != 0 ||
            uint64_t(LittleEndian32(v)) * LittleEndian32(v + 4) != uint64_t(len - 8) / 4)
          bad("preview image '" + name + "' does not fill its attribute");
      } else if (type == "stringvector") {
        for (int64_t at = 0; at < len;) {
          if (len - at < 4) bad("attribute '" + name + "' is damaged");
          const int64_t n = int32_t(LittleEndian32(v + at));
          at += 4;
          if (n < 0 || n > len - at) bad("attribute '" + name + "' is damaged");
          at += n;
        }
      } else if (name == "chunkCount" && type == "int" && len == 4) {
        const int64_t chunks = int32_t(LittleEndian32(v));
        if (chunks < 0 || chunks > size / 8)
          bad("chunk count " + std::to_string(chunks) +
              " is more than the file can hold (the file is damaged)");
      }
      pos += size_t(len);
    }
    if (!multipart) break;
    if (pos >= d.size()) truncated();
    if (d[pos] == 0) break;  // the empty header that ends a multi-part file's headers
  }
}

// An input stream over a file's bytes in memory, so that OpenEXR reads exactly what was checked.
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(const std::string& path, const std::vector<unsigned char>& data)
      : Imf::IStream(path.c_str()), data_(data) {}
  bool read(char c[], int n) override {
    if (n < 0 || uint64_t(n) > data_.size() - pos_) throw Iex::InputExc("unexpected end of file");
    std::memcpy(c, data_.data() + pos_, size_t(n));
    pos_ += uint64_t(n);
    return pos_ < data_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = std::min<uint64_t>(pos, data_.size()); }

 private:
  const std::vector<unsigned char>& data_;
  uint64_t pos_ = 0;
};

// An in-memory output stream, so that every byte of the file goes through WriteFileAtomically
// (whose write errors are reported) rather than through the OpenEXR file destructor.
class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    const size_t end = pos_ + size_t(n);
    if (end > data_.size()) data_.resize(end);
    std::memcpy(&data_[pos_], c, size_t(n));
    pos_ = end;
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = size_t(pos); }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
  size_t pos_ = 0;
};

ImageFile ReadExr(const std::string& path) {
  const std::vector<unsigned char> bytes = ReadWholeFile(path);
  CheckExrHeaders(path, bytes);
  try {
    MemoryIStream stream(path, bytes);
    Imf::InputFile in(stream);
    const Imf::Header& header = in.header();
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    CheckSize(path, w, h);
    const Imf::ChannelList& list = header.channels();
    std::vector<std::string> names;
    if (list.findChannel("R") && list.findChannel("G") && list.findChannel("B")) {
      names = {"R", "G", "B"};
    } else if (list.findChannel("Y")) {
      if (list.findChannel("RY") || list.findChannel("BY"))
        Fail(path, "luminance/chroma (Y, RY, BY) images are not supported; save as RGB");
      names = {"Y"};
    } else {
      std::string have;
      for (auto it = list.begin(); it != list.end(); ++it)
        have += std::string(have.empty() ? "" : ", ") + it.name();
      Fail(path, "has channels {" + have + "}; expected R, G, B or Y");
    }
    for (const std::string& name : names) {
      const Imf::Channel& c = *list.findChannel(name);
      if (c.type != Imf::HALF && c.type != Imf::FLOAT)
        Fail(path, "channel " + name + " holds integers; expected half or float values");
      if (c.xSampling != 1 || c.ySampling != 1)
        Fail(path, "channel " + name + " is subsampled; expected full resolution");
    }
    const size_t nc = names.size();
    if (!in.isComplete()) Fail(path, "the OpenEXR file is incomplete (truncated?)");
    std::vector<float> buf(size_t(w * h) * nc);
    Imf::FrameBuffer fb;
    for (size_t k = 0; k < nc; ++k)
      fb.insert(names[k], Imf::Slice::Make(Imf::FLOAT, buf.data() + k, dw, sizeof(float) * nc,
                                           sizeof(float) * nc * size_t(w)));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);

    ImageFile out;
    out.width = int(w);
    out.height = int(h);
    out.pixels.resize(w * h, int64_t(nc));
    for (int64_t r = 0; r < w * h; ++r) {
      for (size_t k = 0; k < nc; ++k) {
        const float v = buf[size_t(r) * nc + k];
        if (!std::isfinite(v))
          Fail(path,
               ValueName(double(v)) + " at " + PixelText(r, int(w)) + ", channel " + names[k]);
        out.pixels(r, int64_t(k)) = double(v);
      }
    }
    return out;
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    Fail(path, std::string("cannot read OpenEXR: ") + e.what());
  }
}

// --- PNG ---

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

// Removes the chunks that declare a colour encoding (gAMA, sRGB, iCCP, cHRM). libpng's simplified
// API converts samples whose declared encoding differs from the requested format (8-bit formats
// are sRGB, 16-bit formats linear); without these chunks it assumes 8-bit files are sRGB and
// 16-bit files linear, so the stored values arrive unchanged. A chunk longer than the rest of the
// file is refused here; the rest of a damaged chunk list is passed on for libpng to report.
void StripColourChunks(const std::string& path, std::vector<unsigned char>& png) {
  size_t in = 8, out = 8;
  while (in + 12 <= png.size()) {
    const uint32_t len = BigEndian32(&png[in]);
    // libpng allocates what a chunk declares before it reads the chunk.
    if (len > png.size() - in - 12)
      Fail(path, "cannot read PNG: the chunk at byte " + std::to_string(in) + " claims " +
                     std::to_string(len) + " bytes, more than the file holds (" +
                     std::to_string(png.size() - in - 12) +
                     " after its header; the file is truncated or damaged)");
    const size_t total = 12 + size_t(len);
    const unsigned char* type = &png[in + 4];
    const bool drop = std::memcmp(type, "gAMA", 4) == 0 || std::memcmp(type, "sRGB", 4) == 0 ||
                      std::memcmp(type, "iCCP", 4) == 0 || std::memcmp(type, "cHRM", 4) == 0;
    const bool end = std::memcmp(type, "IEND", 4) == 0;
    if (!drop) {
      std::memmove(&png[out], &png[in], total);
      out += total;
    }
    in += total;
    if (end) break;
  }
  const size_t rest = png.size() - in;
  std::memmove(&png[out], &png[in], rest);
  png.resize(out + rest);
}

// Frees libpng's state on every path (png_image_free is a no-op once it is freed).
struct PngImageGuard {
  png_image* image;
  ~PngImageGuard() { png_image_free(image); }
};

ImageFile ReadPng(const std::string& path) {
  std::vector<unsigned char> bytes = ReadWholeFile(path);
  static const unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0)
    Fail(path, "not a PNG file (bad signature)");
  StripColourChunks(path, bytes);

  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  PngImageGuard guard{&image};
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
    Fail(path, std::string("cannot read PNG: ") + image.message);
  CheckSize(path, image.width, image.height);
  {
    // IHDR (first, as libpng checked): bit depth and colour type give the filtered data's size.
    const int depth = bytes[24], colour_type = bytes[25];
    const int samples_per_pixel = colour_type == 2   ? 3
                                  : colour_type == 4 ? 2
                                  : colour_type == 6 ? 4
                                                     : 1;
    const int64_t row_bytes = (int64_t(image.width) * depth * samples_per_pixel + 7) / 8 + 1;
    CheckCompressedSize(path, image.width, image.height, row_bytes * image.height,
                        int64_t(bytes.size()));
  }
  const bool sixteen = (image.format & PNG_FORMAT_FLAG_LINEAR) != 0;  // a 16-bit file
  const bool colour = (image.format & PNG_FORMAT_FLAG_COLOR) != 0;
  const bool alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;  // alpha channel or tRNS
  // Samples of the file's own depth, so that no gamma conversion happens; alpha is read (8-bit
  // colour is then not premultiplied) and dropped.
  image.format = (colour ? PNG_FORMAT_FLAG_COLOR : 0u) | (alpha ? PNG_FORMAT_FLAG_ALPHA : 0u) |
                 (sixteen ? PNG_FORMAT_FLAG_LINEAR : 0u);
  const int channels = colour ? 3 : 1;
  const int samples = channels + (alpha ? 1 : 0);
  const int64_t pixels = int64_t(image.width) * image.height;
  std::vector<uint8_t> b8;
  std::vector<uint16_t> b16;
  void* buffer;
  if (sixteen) {
    b16.resize(size_t(pixels * samples));
    buffer = b16.data();
  } else {
    b8.resize(size_t(pixels * samples));
    buffer = b8.data();
  }
  if (!png_image_finish_read(&image, nullptr, buffer, 0, nullptr))
    Fail(path, std::string("cannot read PNG: ") + image.message);

  ImageFile out;
  out.width = int(image.width);
  out.height = int(image.height);
  out.pixels.resize(pixels, channels);
  for (int64_t r = 0; r < pixels; ++r) {
    const size_t base = size_t(r * samples);
    if (sixteen) {
      // The simplified API premultiplies 16-bit colour by alpha; only opaque pixels keep their
      // stored values.
      if (alpha && b16[base + size_t(channels)] != 65535) {
        Fail(path, "16-bit PNG with transparency at " + PixelText(r, out.width) +
                       " (its values would be scaled by alpha); save it without an alpha channel");
      }
      for (int c = 0; c < channels; ++c) out.pixels(r, c) = b16[base + size_t(c)] / 65535.0;
    } else {
      for (int c = 0; c < channels; ++c) out.pixels(r, c) = b8[base + size_t(c)] / 255.0;
    }
  }
  return out;
}

}  // namespace

ImageFile ReadImageFile(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == ".exr") return ReadExr(path);
  if (ext == ".png") return ReadPng(path);
  Fail(path, "unknown image file extension '" + ext + "' (expected .exr or .png)");
}

void WriteExr(const std::string& path, const ImageFile& image) {
  CheckWritable(path, image);
  const int64_t pixels = image.pixels.rows();
  const size_t nc = size_t(image.pixels.cols());
  std::vector<float> buf(size_t(pixels) * nc);
  for (int64_t r = 0; r < pixels; ++r) {
    for (size_t k = 0; k < nc; ++k) {
      const double v = image.pixels(r, int64_t(k));
      if (std::abs(v) > double(FLT_MAX))
        Fail(path, "value " + std::to_string(v) + " at " + PixelText(r, image.width) +
                       " is out of float32 range");
      buf[size_t(r) * nc + k] = static_cast<float>(v);
    }
  }
  const std::vector<std::string> names =
      nc == 3 ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"};
  MemoryOStream stream;
  try {
    Imf::Header header(image.width, image.height);
    for (const std::string& name : names) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    Imf::OutputFile file(stream, header);
    Imf::FrameBuffer fb;
    for (size_t k = 0; k < nc; ++k) {
      fb.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(buf.data() + k),
                                     sizeof(float) * nc, sizeof(float) * nc * size_t(image.width)));
    }
    file.setFrameBuffer(fb);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    Fail(path, std::string("cannot encode OpenEXR: ") + e.what());
  }
  WriteFileAtomically(path, stream.data().data(), stream.data().size());
}

void WritePng(const std::string& path, const ImageFile& image) {
  CheckWritable(path, image);
  const int64_t pixels = image.pixels.rows();
  const int nc = int(image.pixels.cols());
  std::vector<uint8_t> buf(size_t(pixels * nc));
  for (int64_t r = 0; r < pixels; ++r)
    for (int c = 0; c < nc; ++c)
      buf[size_t(r * nc + c)] =
          static_cast<uint8_t>(std::lround(std::clamp(image.pixels(r, c), 0.0, 1.0) * 255.0));

  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = nc == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  PngImageGuard guard{&png};
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, buf.data(), 0, nullptr))
    Fail(path, std::string("cannot encode PNG: ") + png.message);
  std::vector<unsigned char> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, buf.data(), 0, nullptr))
    Fail(path, std::string("cannot encode PNG: ") + png.message);
  WriteFileAtomically(path, bytes.data(), size_t(size));
}

}  // namespace sp::core
