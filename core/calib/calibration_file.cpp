#include "core/calib/calibration_file.h"

#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/base/format.h"
#include "core/io/atomic_file.h"
#include "core/io/image_file.h"

namespace sp::core {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "symphoto-calibration";
constexpr double kMapTolerancePx = 0.01;

std::string MapPath(const std::string& json_path, const std::string& device) {
  std::string stem = json_path;
  if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0)
    stem.resize(stem.size() - 5);
  return stem + "." + device + ".exr";
}

// FNV-1a over the float32 values of the map, in file order (x, y, view per ray).
std::string HashMap(const Image& pixels) {
  uint64_t h = 1469598103934665603ULL;
  for (Eigen::Index r = 0; r < pixels.rows(); ++r)
    for (Eigen::Index c = 0; c < pixels.cols(); ++c) {
      const float f = float(pixels(r, c));
      uint32_t bits = 0;
      std::memcpy(&bits, &f, sizeof bits);
      for (int b = 0; b < 4; ++b) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 1099511628211ULL;
      }
    }
  return Format("%016llx", static_cast<unsigned long long>(h));
}

ImageFile MapImage(const RayMaps& m, bool projector) {
  ImageFile f;
  f.width = m.width;
  f.height = m.height;
  f.pixels.resize(int64_t(m.width) * m.height, 3);
  for (size_t r = 0; r < m.view.size(); ++r) {
    f.pixels(Eigen::Index(r), 0) = double(projector ? m.projector_x[r] : m.camera_x[r]);
    f.pixels(Eigen::Index(r), 1) = double(projector ? m.projector_y[r] : m.camera_y[r]);
    f.pixels(Eigen::Index(r), 2) = double(m.view[r] + 1);
  }
  return f;
}

json HomographyJson(const Homography& h) {
  json a = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(h.m(r, c));
  return a;
}

// Reading, with the field's path in every message.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw CalibrationError(source_ + ": field '" + field + "' " + what +
                           "; the file is damaged or not a symphoto calibration");
  }
  const json& At(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key))
      Fail(path.empty() ? key : path + "." + key, "is missing");
    return j.at(key);
  }
  double Number(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      Fail(Name(key, path), "is not a finite number");
    return v.get<double>();
  }
  int Int(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_number_integer()) Fail(Name(key, path), "is not an integer");
    const bool in_range = v.is_number_unsigned()
                              ? v.get<uint64_t>() <= uint64_t(INT_MAX)
                              : v.get<int64_t>() >= INT_MIN && v.get<int64_t>() <= INT_MAX;
    if (!in_range) Fail(Name(key, path), "is out of range");
    return v.get<int>();
  }
  std::string String(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_string()) Fail(Name(key, path), "is not a string");
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const json& j, const std::string& key, const std::string& path,
                              size_t count) const {
    const json& v = At(j, key, path);
    if (!v.is_array() || (count > 0 && v.size() != count))
      Fail(Name(key, path),
           count ? "is not an array of " + std::to_string(count) + " numbers" : "is not an array");
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number() || !std::isfinite(e.get<double>()))
        Fail(Name(key, path), "holds a value that is not a finite number");
      out.push_back(e.get<double>());
    }
    return out;
  }
  Homography Matrix(const json& j, const std::string& key, const std::string& path) const {
    const std::vector<double> a = Numbers(j, key, path, 9);
    Homography h;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) h.m(r, c) = a[size_t(3 * r + c)];
    return h;
  }
  static std::string Name(const std::string& key, const std::string& path) {
    return path.empty() ? key : path + "." + key;
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// The candidate files of the `device` map ("projector", "camera") of the calibration at
// `json_path`, which recorded it as `stored` (a file name): the stored name in the JSON's own
// directory, then the name the JSON's stem gives (the maps renamed with it), those that exist.
// Throws CalibrationError naming the map, where it looked and what to do when neither exists.
std::vector<std::string> FindMap(const Reader& rd, const std::string& json_path,
                                 const std::string& stored, const std::string& device) {
  const std::filesystem::path dir = std::filesystem::path(json_path).parent_path();
  const std::string beside = (dir / std::filesystem::path(stored).filename()).string();
  const std::string renamed = MapPath(json_path, device);
  std::vector<std::string> found;
  std::error_code ec;
  if (std::filesystem::is_regular_file(beside, ec)) found.push_back(beside);
  if (renamed != beside && std::filesystem::is_regular_file(renamed, ec)) found.push_back(renamed);
  if (!found.empty()) return found;
  const std::string where =
      dir.empty() ? std::string("the current directory") : "'" + dir.string() + "'";
  throw CalibrationError(
      rd.source() + ": cannot read its map: its " + device + " map is missing (looked in " + where +
      " for '" + std::filesystem::path(beside).filename().string() +
      "', the name it was written with" +
      (renamed != beside ? ", and for '" + std::filesystem::path(renamed).filename().string() +
                               "', the name that goes with " +
                               std::filesystem::path(json_path).filename().string()
                         : std::string()) +
      "); keep the two .exr maps in the directory of the JSON (renamed with it, or under their "
      "old names), or calibrate again");
}

// `expected`: the calibration's ray maps, built (into it) once a map of the ray space's size has
// been read, so that a damaged ray space is refused before anything of its size is allocated.
void CheckMap(const Reader& rd, const std::string& map_path, const std::string& hash,
              const Calibration& c, std::optional<RayMaps>& expected, bool projector) {
  ImageFile f;
  try {
    f = ReadImageFile(map_path);
  } catch (const std::exception& e) {
    throw CalibrationError(rd.source() + ": cannot read its map: " + e.what());
  }
  if (f.width != c.ray_width || f.height != c.ray_height || f.pixels.cols() != 3)
    throw CalibrationError(map_path + " is " + std::to_string(f.width) + " x " +
                           std::to_string(f.height) + " with " + std::to_string(f.pixels.cols()) +
                           " channels; the calibration " + rd.source() + " needs " +
                           std::to_string(c.ray_width) + " x " + std::to_string(c.ray_height) +
                           " with 3 (x, y, view)");
  if (HashMap(f.pixels) != hash)
    throw CalibrationError(map_path + " does not match the hash recorded in " + rd.source() +
                           " (damaged, edited, or from another calibration); calibrate again");
  if (!expected) expected = BuildRayMaps(c);
  const RayMaps& m = *expected;
  for (size_t r = 0; r < m.view.size(); ++r) {
    const double x = double(projector ? m.projector_x[r] : m.camera_x[r]);
    const double y = double(projector ? m.projector_y[r] : m.camera_y[r]);
    const double d = std::hypot(f.pixels(Eigen::Index(r), 0) - x, f.pixels(Eigen::Index(r), 1) - y);
    if (!(d <= kMapTolerancePx) || f.pixels(Eigen::Index(r), 2) != double(m.view[r] + 1))
      throw CalibrationError(map_path + ": ray (" + std::to_string(r % size_t(m.width)) + ", " +
                             std::to_string(r / size_t(m.width)) + ") is " + Format("%.3g", d) +
                             " px from where the homographies of " + rd.source() + " put it");
  }
}

}  // namespace

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void WriteCalibration(const std::string& path, const Calibration& c) {
  c.CheckConsistent(path);
  const RayMaps maps = BuildRayMaps(c);
  const ImageFile proj = MapImage(maps, true), cam = MapImage(maps, false);
  const std::string proj_path = MapPath(path, "projector"), cam_path = MapPath(path, "camera");
  WriteExr(proj_path, proj);
  WriteExr(cam_path, cam);

  json j;
  j["format"] = kFormat;
  j["version"] = c.version;
  j["created_utc"] = c.created_utc.empty() ? UtcNow() : c.created_utc;
  j["rig"] = {{"camera", c.rig.camera},
              {"camera_width", c.rig.camera_width},
              {"camera_height", c.rig.camera_height},
              {"camera_channels", c.rig.camera_channels},
              {"projector", c.rig.projector},
              {"projector_width", c.rig.projector_width},
              {"projector_height", c.rig.projector_height}};
  j["ray_space"] = {{"width", c.ray_width}, {"height", c.ray_height}};
  j["exposure_us"] = c.exposure_us;
  j["dark_level_dn"] = c.dark_level_dn;
  j["black_level"] = c.black_level;
  j["response"] = {{"gamma", c.response.gamma},
                   {"drive", c.response.drive},
                   {"response", c.response.response},
                   {"fit_rms", c.response.fit_rms}};
  {
    json points = json::array();
    for (const PhotonTransferPoint& q : c.noise.points)
      points.push_back({q.exposure_us, q.mean_dn, q.variance_dn2, q.dark_mean_dn,
                        q.dark_variance_dn2, q.saturated_share, q.fitted ? 1 : 0});
    j["camera_noise"] = {{"measured", c.noise.measured},
                         {"camera", c.noise.camera},
                         {"bits", c.noise.bits},
                         {"gain_dn_per_e", c.noise.gain_dn_per_e},
                         {"read_noise_dn", c.noise.read_noise_dn},
                         {"dark_level_dn", c.noise.dark_level_dn},
                         {"saturation_dn", c.noise.saturation_dn},
                         {"fit_nonlinearity", c.noise.fit_nonlinearity},
                         {"points", points}};
    // The settings it was measured at, when the rig knew them.
    if (!c.noise.pixel_format.empty()) j["camera_noise"]["pixel_format"] = c.noise.pixel_format;
    if (c.noise.camera_gain >= 0) j["camera_noise"]["camera_gain"] = c.noise.camera_gain;
  }
  json views = json::array();
  for (const ViewCalibration& v : c.views) {
    json quad = json::array();
    for (const Eigen::Vector2d& q : v.camera_quad) quad.push_back(q.x()), quad.push_back(q.y());
    views.push_back({{"tile", {v.tile.x, v.tile.y, v.tile.w, v.tile.h}},
                     {"projector_homography", HomographyJson(v.projector)},
                     {"camera_homography", HomographyJson(v.camera)},
                     {"camera_quad", quad},
                     {"fit_rms_px", v.fit_rms_px}});
  }
  j["views"] = views;
  j["maps"] = {{"projector", std::filesystem::path(proj_path).filename().string()},
               {"projector_hash", HashMap(proj.pixels)},
               {"camera", std::filesystem::path(cam_path).filename().string()},
               {"camera_hash", HashMap(cam.pixels)}};
  j["checks"] = {{"alignment_px", c.alignment_px},
                 {"asymmetry", c.asymmetry},
                 {"mapping_error_px", c.mapping_error_px}};
  const std::string text = j.dump(2) + "\n";
  WriteFileAtomically(path, text.data(), text.size());
}

Calibration ReadCalibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot open the calibration file (does it exist?)");
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw CalibrationError(path + ": not a calibration file (JSON error at byte " +
                           std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {  // a number beyond double's range, say
    throw CalibrationError(path + ": not a calibration file (" + e.what() + ")");
  }
  Reader rd(path);
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw CalibrationError(path + ": not a symphoto calibration (no \"format\": \"" + kFormat +
                           "\")");
  Calibration c;
  c.version = rd.Int(j, "version", "");
  if (c.version != Calibration::kVersion && c.version != 1)
    throw CalibrationError(path + " is a calibration of format version " +
                           std::to_string(c.version) + "; this build reads versions 1 to " +
                           std::to_string(Calibration::kVersion) +
                           ": it is stale, calibrate the rig again");
  c.created_utc = rd.String(j, "created_utc", "");
  const json& rig = rd.At(j, "rig", "");
  c.rig.camera = rd.String(rig, "camera", "rig");
  c.rig.camera_width = rd.Int(rig, "camera_width", "rig");
  c.rig.camera_height = rd.Int(rig, "camera_height", "rig");
  c.rig.camera_channels = rd.Int(rig, "camera_channels", "rig");
  c.rig.projector = rd.String(rig, "projector", "rig");
  c.rig.projector_width = rd.Int(rig, "projector_width", "rig");
  c.rig.projector_height = rd.Int(rig, "projector_height", "rig");
  const json& rays = rd.At(j, "ray_space", "");
  c.ray_width = rd.Int(rays, "width", "ray_space");
  c.ray_height = rd.Int(rays, "height", "ray_space");
  c.exposure_us = rd.Number(j, "exposure_us", "");
  c.dark_level_dn = rd.Number(j, "dark_level_dn", "");
  c.black_level = rd.Number(j, "black_level", "");
  const json& resp = rd.At(j, "response", "");
  c.response.gamma = rd.Number(resp, "gamma", "response");
  c.response.drive = rd.Numbers(resp, "drive", "response", 0);
  c.response.response = rd.Numbers(resp, "response", "response", c.response.drive.size());
  c.response.fit_rms = rd.Number(resp, "fit_rms", "response");
  if (c.version >= 2) {  // version 1 has no camera noise: the camera's model stays nominal
    const json& noise = rd.At(j, "camera_noise", "");
    const json& measured = rd.At(noise, "measured", "camera_noise");
    if (!measured.is_boolean()) rd.Fail("camera_noise.measured", "is not true or false");
    CameraNoiseProfile& n = c.noise;
    n.measured = measured.get<bool>();
    n.camera = rd.String(noise, "camera", "camera_noise");
    n.bits = rd.Int(noise, "bits", "camera_noise");
    n.gain_dn_per_e = rd.Number(noise, "gain_dn_per_e", "camera_noise");
    n.read_noise_dn = rd.Number(noise, "read_noise_dn", "camera_noise");
    n.dark_level_dn = rd.Number(noise, "dark_level_dn", "camera_noise");
    n.saturation_dn = rd.Number(noise, "saturation_dn", "camera_noise");
    n.fit_nonlinearity = rd.Number(noise, "fit_nonlinearity", "camera_noise");
    if (noise.is_object() && noise.contains("pixel_format"))
      n.pixel_format = rd.String(noise, "pixel_format", "camera_noise");
    if (noise.is_object() && noise.contains("camera_gain")) {
      n.camera_gain = rd.Number(noise, "camera_gain", "camera_noise");
      if (!(n.camera_gain >= 0)) rd.Fail("camera_noise.camera_gain", "is negative");
    }
    const json& points = rd.At(noise, "points", "camera_noise");
    if (!points.is_array()) rd.Fail("camera_noise.points", "is not an array");
    for (size_t k = 0; k < points.size(); ++k) {
      const std::string at = "camera_noise.points[" + std::to_string(k) + "]";
      if (!points[k].is_array() || points[k].size() != 7) rd.Fail(at, "is not an array of 7 numbers");
      std::vector<double> q;
      for (const json& e : points[k]) {
        if (!e.is_number() || !std::isfinite(e.get<double>()))
          rd.Fail(at, "holds a value that is not a finite number");
        q.push_back(e.get<double>());
      }
      n.points.push_back({q[0], q[1], q[2], q[3], q[4], q[5], q[6] != 0});
    }
    if (n.measured && !(n.gain_dn_per_e > 0 && n.read_noise_dn >= 0 && n.bits >= 1 && n.bits <= 16 &&
                        n.saturation_dn > n.dark_level_dn))
      rd.Fail("camera_noise", "holds a gain, read noise, bit depth or clip level out of range");
  }
  const json& views = rd.At(j, "views", "");
  if (!views.is_array() || views.empty()) rd.Fail("views", "is not a non-empty array");
  for (size_t k = 0; k < views.size(); ++k) {
    const std::string at = "views[" + std::to_string(k) + "]";
    ViewCalibration v;
    const std::vector<double> t = rd.Numbers(views[k], "tile", at, 4);
    for (const double x : t)
      if (x != std::floor(x) || std::abs(x) > double(INT_MAX))
        rd.Fail(at + ".tile", "holds a value that is not an integer in range");
    v.tile = Block{int(t[0]), int(t[1]), int(t[2]), int(t[3])};
    v.projector = rd.Matrix(views[k], "projector_homography", at);
    v.camera = rd.Matrix(views[k], "camera_homography", at);
    const std::vector<double> q = rd.Numbers(views[k], "camera_quad", at, 8);
    for (size_t i = 0; i < 4; ++i) v.camera_quad[i] = Eigen::Vector2d(q[2 * i], q[2 * i + 1]);
    v.fit_rms_px = rd.Number(views[k], "fit_rms_px", at);
    c.views.push_back(v);
  }
  const json& checks = rd.At(j, "checks", "");
  c.alignment_px = rd.Number(checks, "alignment_px", "checks");
  c.asymmetry = rd.Number(checks, "asymmetry", "checks");
  c.mapping_error_px = rd.Number(checks, "mapping_error_px", "checks");
  c.CheckConsistent(path);

  const json& maps = rd.At(j, "maps", "");
  std::optional<RayMaps> expected;
  // Of the candidate files, the first that holds this calibration's map; when none does, the
  // first one's fault.
  for (const bool projector : {true, false}) {
    const std::string device = projector ? "projector" : "camera";
    const std::vector<std::string> files =
        FindMap(rd, path, rd.String(maps, device, "maps"), device);
    const std::string hash = rd.String(maps, device + "_hash", "maps");
    std::string first_fault;
    bool fits = false;
    for (size_t k = 0; k < files.size() && !fits; ++k) {
      try {
        CheckMap(rd, files[k], hash, c, expected, projector);
        fits = true;
      } catch (const CalibrationError& e) {
        if (first_fault.empty()) first_fault = e.what();
      }
    }
    if (!fits) throw CalibrationError(first_fault);
  }
  return c;
}

}  // namespace sp::core
