#include "core/io/capture_journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "core/base/check.h"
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

// The whole number `v` (named `key` in messages), which must be written as one (not 1e300, not
// 2.5) and fit in Int; throws std::runtime_error naming the key otherwise. nlohmann's get<int>()
// would cast a double out of range, which is undefined.
template <class Int>
Int WholeValue(const nlohmann::json& v, const char* key) {
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u <= uint64_t(std::numeric_limits<Int>::max())) return Int(u);
  } else if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    if (std::is_signed_v<Int> && i >= int64_t(std::numeric_limits<Int>::min()) &&
        i <= int64_t(std::numeric_limits<Int>::max()))
      return Int(i);
  }
  throw std::runtime_error(std::string("\"") + key + "\" is not a whole number in range: " + v.dump());
}

// The same for the field `key` of `o`.
template <class Int>
Int WholeNumber(const nlohmann::json& o, const char* key) {
  return WholeValue<Int>(o.at(key), key);
}

uint64_t Fnv(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// A digest of a frame's pixels as stored (float32, value then variance): replay compares it, so
// a frame file that was changed or damaged but still decodes is captured again, not replayed.
std::string FrameDigest(const Image& value, const Image& variance) {
  uint64_t h = 14695981039346656037ull;
  for (const Image* m : {&value, &variance}) {
    const Eigen::MatrixXf f = m->cast<float>();
    h = Fnv(h, f.data(), size_t(f.size()) * sizeof(float));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// Rounds to float32, as the frame is stored.
Image AsStored(const Image& m) { return m.cast<float>().cast<double>(); }

// The setup text as key=value tokens in their order; false when a token has no '='.
bool SetupTokens(const std::string& setup, std::vector<std::pair<std::string, std::string>>* tokens) {
  tokens->clear();
  size_t i = 0;
  while (i < setup.size()) {
    if (setup[i] == ' ') {
      ++i;
      continue;
    }
    const size_t end = std::min(setup.find(' ', i), setup.size());
    const std::string token = setup.substr(i, end - i);
    const size_t eq = token.find('=');
    if (eq == std::string::npos || eq == 0) return false;
    tokens->emplace_back(token.substr(0, eq), token.substr(eq + 1));
    i = end;
  }
  return true;
}

std::string DifferenceText(const std::vector<IdentityDifference>& d, bool started) {
  std::string text;
  for (const IdentityDifference& x : d) {
    const std::string& v = started ? x.started : x.requested;
    if (!text.empty()) text += ", ";
    text += x.field + "=" + (v.empty() ? "(none)" : v);
  }
  return text;
}

}  // namespace

SessionInUse::SessionInUse(const std::string& directory, std::optional<int64_t> holder_pid)
    : std::runtime_error("session " + directory + " is in use by " +
                         (holder_pid ? "process " + std::to_string(*holder_pid) : std::string("another process")) +
                         "; wait for it to finish or use another session directory"),
      directory_(directory),
      holder_pid_(holder_pid) {}

SessionMismatch::SessionMismatch(const std::string& directory, std::vector<IdentityDifference> differences)
    : std::runtime_error("session " + directory + " was started with " + DifferenceText(differences, true) +
                         "; this run has " + DifferenceText(differences, false) +
                         ": resume it with the same scene and options, or use another directory"),
      directory_(directory),
      differences_(std::move(differences)) {}

std::vector<IdentityDifference> CompareIdentities(const JournalIdentity& started, const JournalIdentity& requested) {
  std::vector<IdentityDifference> d;
  auto compare = [&d](const std::string& field, const std::string& a, const std::string& b) {
    if (a != b) d.push_back({field, a, b});
  };
  compare("scene", started.scene, requested.scene);
  compare("size", std::to_string(started.width) + "x" + std::to_string(started.height),
          std::to_string(requested.width) + "x" + std::to_string(requested.height));
  compare("channels", std::to_string(started.channels), std::to_string(requested.channels));
  compare("seed", std::to_string(started.seed), std::to_string(requested.seed));
  std::vector<std::pair<std::string, std::string>> a, b;
  if (!SetupTokens(started.setup, &a) || !SetupTokens(requested.setup, &b)) {
    compare("setup", started.setup, requested.setup);
    return d;
  }
  auto find = [](const std::vector<std::pair<std::string, std::string>>& tokens, const std::string& key) {
    for (const auto& t : tokens)
      if (t.first == key) return &t.second;
    return static_cast<const std::string*>(nullptr);
  };
  for (const auto& [key, value] : b) {
    const std::string* have = find(a, key);
    if (!have || *have != value) d.push_back({key, have ? *have : std::string(), value});
  }
  for (const auto& [key, value] : a)
    if (!find(b, key)) d.push_back({key, value, std::string()});
  return d;
}

SessionLock::SessionLock(std::string directory) : directory_(std::move(directory)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  created_ = !fs::exists(directory_, ec);
  fs::create_directories(directory_, ec);
  if (!fs::is_directory(directory_))
    throw std::runtime_error("session " + directory_ + ": cannot create the directory (" + ec.message() + ")");
  const std::string path = directory_ + "/lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open the session's lock file (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::optional<int64_t> pid;
    if (err == EWOULDBLOCK) {
      char text[32] = {};
      const ssize_t n = ::pread(fd_, text, sizeof text - 1, 0);
      char* end = nullptr;
      const long long value = n > 0 ? std::strtoll(text, &end, 10) : 0;
      if (n > 0 && end != text && value > 0) pid = int64_t(value);
    }
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) throw SessionInUse(directory_, pid);
    throw std::runtime_error(path + ": cannot lock the session (" + std::strerror(err) + ")");
  }
  // The holder's id, for the message of a process that is refused.
  const std::string pid = std::to_string(long(::getpid())) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path + ": cannot write the session's lock file (" + std::strerror(err) + ")");
  }
}

SessionLock::~SessionLock() { Release(); }

void SessionLock::Release() {
  if (fd_ < 0) return;
  // A lock that never became a session (the run was refused before its first frame, say)
  // leaves nothing behind: its lock file, and the directory if the lock created it.
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(directory_ + "/session.json", ec)) {
    ::unlink((directory_ + "/lock").c_str());
    if (created_) ::rmdir(directory_.c_str());  // only if empty
  }
  ::close(fd_);  // releases the lock
  fd_ = -1;
}

SessionLock::SessionLock(SessionLock&& other) noexcept
    : directory_(std::move(other.directory_)),
      fd_(std::exchange(other.fd_, -1)),
      created_(std::exchange(other.created_, false)) {}

SessionLock& SessionLock::operator=(SessionLock&& other) noexcept {
  if (this != &other) {
    Release();
    directory_ = std::move(other.directory_);
    fd_ = std::exchange(other.fd_, -1);
    created_ = std::exchange(other.created_, false);
  }
  return *this;
}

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
    : JournaledMeasurement(inner, SessionLock(std::move(session_dir)), std::move(identity)) {}

JournaledMeasurement::JournaledMeasurement(Measurement& inner, SessionLock lock, JournalIdentity identity)
    : ForwardingMeasurement(inner), lock_(std::move(lock)), dir_(lock_.directory()), identity_(std::move(identity)) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "frames", ec);
  if (!fs::is_directory(fs::path(dir_) / "frames"))
    throw std::runtime_error("session " + dir_ + ": cannot create the directory (" + ec.message() + ")");

  const std::string manifest = dir_ + "/session.json";
  const nlohmann::json want = IdentityJson(identity_);
  if (fs::exists(manifest)) {
    nlohmann::json have;
    JournalIdentity started;
    std::string format;
    try {
      std::ifstream in(manifest);
      have = nlohmann::json::parse(in);
      format = have.at("format").get<std::string>() + " version " + std::to_string(WholeNumber<int>(have, "version"));
      if (have.at("format") == kFormat && have.at("version") == kVersion) {
        started.scene = have.at("scene").get<std::string>();
        started.setup = have.at("setup").get<std::string>();
        started.width = WholeNumber<int>(have, "width");
        started.height = WholeNumber<int>(have, "height");
        started.channels = WholeNumber<int>(have, "channels");
        started.seed = WholeNumber<uint64_t>(have, "seed");
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(manifest + ": unreadable session manifest (" + e.what() + ")");
    }
    const std::string format_wanted = std::string(kFormat) + " version " + std::to_string(kVersion);
    if (format != format_wanted) throw SessionMismatch(dir_, {{"format", format, format_wanted}});
    std::vector<IdentityDifference> differences = CompareIdentities(started, identity_);
    if (!differences.empty()) throw SessionMismatch(dir_, std::move(differences));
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
        // Every field read before anything is kept: a damaged line is dropped whole (and its
        // frame captured again), never half taken.
        const int64_t index = WholeNumber<int64_t>(j, "index");
        std::string key = j.at("key").get<std::string>();
        const double seconds = j.at("seconds").get<double>();
        if (index != int64_t(keys_.size()) || key.empty() || !std::isfinite(seconds) || seconds < 0) break;
        if (!fs::exists(FramePath(index, false)) || !fs::exists(FramePath(index, true))) break;
        // Journals written before frames carried a digest have none: their frames are replayed
        // on the checks of size and finiteness alone.
        std::string digest = j.contains("digest") ? j.at("digest").get<std::string>() : std::string();
        // Saturated values, as indices ray * channels + channel (absent: none).
        std::vector<int64_t> saturated;
        if (j.contains("saturated")) {
          const int64_t values = int64_t(width()) * height() * channels();
          if (!j.at("saturated").is_array()) throw std::runtime_error("\"saturated\" is not a list");
          for (const auto& v : j.at("saturated")) {
            const int64_t i = WholeValue<int64_t>(v, "saturated");
            if (i < 0 || i >= values) throw std::out_of_range("saturated index out of range");
            saturated.push_back(i);
          }
        }
        keys_.push_back(std::move(key));
        seconds_.push_back(seconds);
        digests_.push_back(std::move(digest));
        saturated_.push_back(std::move(saturated));
        good_bytes = offset;
        line_ends_.push_back(offset);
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
    // A frame that cannot be replayed as it was captured (damaged on disk, another size, a
    // value that is not finite, a negative variance) ends the replay: it and the frames after it
    // are captured again, and the journal is cut back to the frames before it.
    std::string fault;
    try {
      const ImageFile value = ReadImageFile(FramePath(k, false));
      const ImageFile variance = ReadImageFile(FramePath(k, true));
      if (value.width != width() || value.height != height() || value.pixels.cols() != channels() ||
          variance.pixels.rows() != value.pixels.rows() || variance.pixels.cols() != channels())
        fault = "it does not match the session's size";
      else if (!value.pixels.allFinite() || !variance.pixels.allFinite() || (variance.pixels.array() < 0).any())
        fault = "it holds a value that is not finite or a negative variance";
      else if (!digests_[size_t(k)].empty() && FrameDigest(value.pixels, variance.pixels) != digests_[size_t(k)])
        fault = "its pixels are not those the journal recorded (the file was changed or damaged)";
      if (fault.empty()) {
        ++replayed_;
        Capture cap{value.pixels, variance.pixels, {}, seconds_[size_t(k)]};
        if (!saturated_[size_t(k)].empty()) {
          cap.saturated.setZero(cap.value.rows(), cap.value.cols());
          for (const int64_t i : saturated_[size_t(k)]) cap.saturated(i / channels(), i % channels()) = 1;
        }
        return cap;
      }
    } catch (const std::exception& e) {
      fault = e.what();
    }
    const off_t keep = k > 0 ? off_t(line_ends_[size_t(k - 1)]) : 0;
    if (::ftruncate(journal_fd_, keep) != 0)
      throw std::runtime_error(dir_ + "/journal.jsonl: cannot cut back to frame " + std::to_string(k) + " (" +
                               std::strerror(errno) + ")");
    recaptured_from_ = k;
    damaged_ = "frame " + std::to_string(k + 1) + " (" + FramePath(k, false) + "): " + fault;
    keys_.resize(size_t(k));
    seconds_.resize(size_t(k));
    digests_.resize(size_t(k));
    saturated_.resize(size_t(k));
    line_ends_.resize(size_t(k));
  }
  // The first live capture after replayed frames is the inner measurement's first: it may
  // carry the device's one-time setup again. Its own time is on the capture clock.
  const bool resumed_first = capture_clock_ && k > 0 && captured_ == 0;
  const double clock_before = resumed_first ? capture_clock_() : 0.0;
  Capture cap = ForwardingMeasurement::Acquire(pattern);
  if (resumed_first) {
    const double own_s = capture_clock_() - clock_before;
    if (std::isfinite(own_s) && own_s >= 0) cap.simulated_s = own_s;
  }
  cap.value = AsStored(cap.value);
  cap.variance = AsStored(cap.variance);
  Store(k, key, cap);
  ++captured_;
  return cap;
}

void JournaledMeasurement::WaitOnStorageFaults(StorageFaultOptions options) {
  CheckOption(options.retry_interval_ms >= 1 && options.retry_interval_ms <= 3600000,
              "retry_interval_ms", "in [1, 3600000]", options.retry_interval_ms);
  CheckOption(!std::isnan(options.give_up_after_s), "give_up_after_s",
              "a number of seconds (-1: wait until cancelled)", options.give_up_after_s);
  storage_ = std::move(options);
  wait_on_storage_ = true;
}

void JournaledMeasurement::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
}

StorageStatus JournaledMeasurement::storage_status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  StorageStatus s = status_;
  if (s.waiting) s.waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
  return s;
}

void JournaledMeasurement::Report(FaultEvent event) {
  if (storage_.on_status) storage_.on_status(event, storage_status());
}

void JournaledMeasurement::Store(int64_t k, const std::string& key, const Capture& cap) {
  using Clock = std::chrono::steady_clock;
  // A frame that is not journaled leaves no files: no journal line names them, but a reader of
  // the directory should not have to know that.
  auto forget_frame = [&] {
    ::unlink(FramePath(k, false).c_str());
    ::unlink(FramePath(k, true).c_str());
  };
  bool faulted = false;
  for (;;) {
    if (faulted) {
      std::unique_lock<std::mutex> lock(mutex_);
      Clock::time_point deadline = Clock::time_point::max();
      if (storage_.give_up_after_s >= 0)
        deadline = since_ + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(storage_.give_up_after_s));
      const auto wake_at = Clock::now() + std::chrono::milliseconds(storage_.retry_interval_ms);
      wake_.wait_until(lock, std::min(wake_at, deadline), [&] { return cancelled_; });
      if (cancelled_) {
        status_.waited_s = std::chrono::duration<double>(Clock::now() - since_).count();
        const std::string message = status_.message;
        lock.unlock();
        forget_frame();
        Report(FaultEvent::kCancelled);
        std::lock_guard<std::mutex> relock(mutex_);
        status_.waiting = false;
        throw AcquisitionCancelled("the acquisition was cancelled while waiting for session " + dir_ +
                                   " to store frame " + std::to_string(k + 1) + " (" + message + ")");
      }
      if (Clock::now() >= deadline) {
        const StorageStatus s = status_;
        lock.unlock();
        forget_frame();
        Report(FaultEvent::kGaveUp);
        std::lock_guard<std::mutex> relock(mutex_);
        status_.waiting = false;
        char waited[32];
        std::snprintf(waited, sizeof waited, "%g", storage_.give_up_after_s);
        throw StorageFault(dir_, s.path, s.error,
                           s.message + " (gave up after waiting " + waited + " s for session " + dir_ + ")");
      }
      ++status_.attempts;
    }
    try {
      TryStore(k, key, cap);
      if (faulted) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          status_.waiting = false;
          status_.waited_s = std::chrono::duration<double>(Clock::now() - since_).count();
          ++status_.recovered;
        }
        Report(FaultEvent::kResumed);
      }
      return;
    } catch (const StorageFault& e) {
      // While it waits, the directory holds the journaled frames and nothing else.
      forget_frame();
      if (!wait_on_storage_) throw;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        status_.directory = dir_;
        status_.path = e.path();
        status_.error = e.error();
        status_.message = e.what();
        status_.capture = k;
        if (!faulted) {
          since_ = Clock::now();
          status_.waiting = true;
          status_.attempts = 0;
          status_.waited_s = 0;
        }
      }
      Report(faulted ? FaultEvent::kStillWaiting : FaultEvent::kPaused);
      faulted = true;
    }
  }
}

void JournaledMeasurement::TryStore(int64_t k, const std::string& key, const Capture& cap) {
  const std::string frame = "session " + dir_ + " cannot store frame " + std::to_string(k + 1) + ": ";
  for (const bool variance : {false, true}) {
    const std::string path = FramePath(k, variance);
    try {
      WriteExr(path, ImageFile{width(), height(), variance ? cap.variance : cap.value});
    } catch (const FileWriteError& e) {
      if (!IsStorageError(e.error())) throw;
      throw StorageFault(dir_, path, e.error(), frame + e.what());
    }
  }
  const std::string digest = FrameDigest(cap.value, cap.variance);
  nlohmann::json line{{"index", k}, {"key", key}, {"seconds", cap.simulated_s}, {"digest", digest}};
  std::vector<int64_t> saturated;
  for (Eigen::Index r = 0; r < cap.saturated.rows(); ++r)
    for (Eigen::Index c = 0; c < cap.saturated.cols(); ++c)
      if (cap.saturated(r, c) != 0) saturated.push_back(int64_t(r) * channels() + c);
  if (!saturated.empty()) line["saturated"] = saturated;
  AppendLine(line.dump() + "\n");
  keys_.push_back(key);
  seconds_.push_back(cap.simulated_s);
  digests_.push_back(digest);
  saturated_.push_back(std::move(saturated));
}

void JournaledMeasurement::AppendLine(const std::string& line) {
  const std::string path = dir_ + "/journal.jsonl";
  const int64_t frame = int64_t(keys_.size()) + 1;
  const off_t good = line_ends_.empty() ? 0 : off_t(line_ends_.back());
  auto fail = [&](const std::string& what, int err) {
    const std::string message = "session " + dir_ + " cannot store frame " + std::to_string(frame) + ": " + path +
                                ": " + what + ": " + std::strerror(err);
    if (IsStorageError(err)) throw StorageFault(dir_, path, err, message);
    throw std::runtime_error(message);
  };
  // A failed attempt may have left part of its line: cut back to the last whole line first, so
  // that the line appended now follows it directly.
  struct stat st {};
  if (::fstat(journal_fd_, &st) != 0) fail("cannot read its size", errno);
  if (st.st_size != good && ::ftruncate(journal_fd_, good) != 0) fail("cannot cut back a partial line", errno);
  const int injected = InjectedWriteFault(path);
  const size_t limit = injected ? line.size() / 2 : line.size();
  size_t done = 0;
  int err = 0;
  while (done < limit) {
    const ssize_t n = ::write(journal_fd_, line.data() + done, limit - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += size_t(n);
  }
  if (!err && injected) err = injected;
  if (!err && ::fsync(journal_fd_) != 0) err = errno;
  if (err) {
    // The line is not whole (or not known to be on disk): take it back. If even that fails,
    // the next attempt cuts it back before appending, and a resume ignores a line without its
    // newline.
    if (::ftruncate(journal_fd_, good) == 0) (void)::fsync(journal_fd_);
    fail("cannot append its line", err);
  }
  line_ends_.push_back(int64_t(good) + int64_t(line.size()));
}

}  // namespace sp::core
