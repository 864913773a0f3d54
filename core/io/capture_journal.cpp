#include "core/io/capture_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/io/atomic_file.h"
#include "core/io/image_file.h"

namespace sp::core {

namespace {

constexpr char kFormat[] = "symphoto-session";
constexpr int kVersion = 1;

nlohmann::json IdentityJson(const JournalIdentity& id) {
  return {{"format", kFormat}, {"version", kVersion}, {"scene", id.scene}, {"setup", id.setup},
          {"width", id.width},  {"height", id.height}, {"channels", id.channels}, {"seed", id.seed}};
}

uint64_t Fnv(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Rounds to float32, as the frame is stored.
Image AsStored(const Image& m) { return m.cast<float>().cast<double>(); }

}  // namespace

std::string JournaledMeasurement::PatternKey(const Pattern& p) {
  uint64_t h = 1469598103934665603ull;
  char buf[96];
  if (p.is_blocks()) {
    for (const Block& b : p.lit) {
      const int v[4] = {b.x, b.y, b.w, b.h};
      h = Fnv(h, v, sizeof v);
    }
    std::snprintf(buf, sizeof buf, "blocks:%zu:%016llx", p.lit.size(), static_cast<unsigned long long>(h));
  } else {
    h = Fnv(h, p.image.data(), size_t(p.image.size()) * sizeof(double));
    std::snprintf(buf, sizeof buf, "image:%lldx%lld:%016llx", static_cast<long long>(p.image.rows()),
                  static_cast<long long>(p.image.cols()), static_cast<unsigned long long>(h));
  }
  return buf;
}

JournaledMeasurement::JournaledMeasurement(Measurement& inner, std::string session_dir,
                                           JournalIdentity identity)
    : ForwardingMeasurement(inner), dir_(std::move(session_dir)), identity_(std::move(identity)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "frames", ec);
  if (!fs::is_directory(fs::path(dir_) / "frames"))
    throw std::runtime_error("session " + dir_ + ": cannot create the directory (" + ec.message() + ")");

  const std::string manifest = dir_ + "/session.json";
  const nlohmann::json want = IdentityJson(identity_);
  if (fs::exists(manifest)) {
    nlohmann::json have;
    try {
      std::ifstream in(manifest);
      have = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      throw std::runtime_error(manifest + ": unreadable session manifest (" + e.what() + ")");
    }
    if (have != want) {
      throw std::runtime_error("session " + dir_ + " was started as " + have.dump() + ", not " + want.dump() +
                               ": resume it with the same scene and options, or use another directory");
    }
  } else {
    const std::string text = want.dump(2) + "\n";
    WriteFileAtomically(manifest, text.data(), text.size());
  }

  // Read the journal up to its first incomplete line; cut that tail off so appends stay clean.
  const std::string journal = dir_ + "/journal.jsonl";
  int64_t good_bytes = 0;
  {
    std::ifstream in(journal, std::ios::binary);
    std::string line;
    int64_t offset = 0;
    while (std::getline(in, line)) {
      const bool complete = !in.eof();  // a line without its newline was cut short
      offset += int64_t(line.size()) + 1;
      if (!complete) break;
      try {
        const nlohmann::json j = nlohmann::json::parse(line);
        const int64_t index = j.at("index").get<int64_t>();
        if (index != int64_t(keys_.size())) break;
        if (!fs::exists(FramePath(index, false)) || !fs::exists(FramePath(index, true))) break;
        keys_.push_back(j.at("key").get<std::string>());
        seconds_.push_back(j.at("seconds").get<double>());
        good_bytes = offset;
      } catch (const std::exception&) {
        break;
      }
    }
  }
  if (fs::exists(journal) && int64_t(fs::file_size(journal)) != good_bytes) fs::resize_file(journal, uintmax_t(good_bytes));
  journal_fd_ = ::open(journal.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (journal_fd_ < 0) throw std::runtime_error(journal + ": cannot open (" + std::strerror(errno) + ")");
}

JournaledMeasurement::~JournaledMeasurement() {
  if (journal_fd_ >= 0) ::close(journal_fd_);
}

std::string JournaledMeasurement::FramePath(int64_t index, bool variance) const {
  char name[64];
  std::snprintf(name, sizeof name, "/frames/%06lld%s.exr", static_cast<long long>(index), variance ? "_var" : "");
  return dir_ + name;
}

Capture JournaledMeasurement::Acquire(const Pattern& pattern) {
  const int64_t k = next_++;
  const std::string key = PatternKey(pattern);
  if (k < int64_t(keys_.size())) {
    if (keys_[size_t(k)] != key) {
      throw std::runtime_error("session " + dir_ + ": capture " + std::to_string(k + 1) + " asks for pattern " + key +
                               " but the session holds " + keys_[size_t(k)] +
                               ": the acquisition diverges from the one that started the session");
    }
    const ImageFile value = ReadImageFile(FramePath(k, false));
    const ImageFile variance = ReadImageFile(FramePath(k, true));
    if (value.width != width() || value.height != height() || value.pixels.cols() != channels() ||
        variance.pixels.rows() != value.pixels.rows() || variance.pixels.cols() != channels())
      throw std::runtime_error(FramePath(k, false) + ": the frame does not match the session's size");
    ++replayed_;
    return Capture{value.pixels, variance.pixels, seconds_[size_t(k)]};
  }
  Capture cap = ForwardingMeasurement::Acquire(pattern);
  cap.value = AsStored(cap.value);
  cap.variance = AsStored(cap.variance);
  WriteExr(FramePath(k, false), ImageFile{width(), height(), cap.value});
  WriteExr(FramePath(k, true), ImageFile{width(), height(), cap.variance});
  const std::string line =
      nlohmann::json{{"index", k}, {"key", key}, {"seconds", cap.simulated_s}}.dump() + "\n";
  if (::write(journal_fd_, line.data(), line.size()) != ssize_t(line.size()) || ::fsync(journal_fd_) != 0)
    throw std::runtime_error(dir_ + "/journal.jsonl: cannot append (" + std::string(std::strerror(errno)) + ")");
  keys_.push_back(key);
  seconds_.push_back(cap.simulated_s);
  ++captured_;
  return cap;
}

}  // namespace sp::core
