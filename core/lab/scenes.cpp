#include "core/lab/scenes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <glm/geometric.hpp>
#include <stdexcept>
#include <utility>

namespace sp::core {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Builder = std::function<SceneSetup(const SceneOptions&)>;

struct Entry {
  SceneInfo info;
  Builder build;
};

Material Diffuse(Texture albedo) {
  Material m;
  m.albedo = std::move(albedo);
  return m;
}

// Scene units per pixel of an orthographic view whose longer side spans [-1, 1].
double OrthoPitch(const SceneOptions& o) { return 2.0 / std::max(o.width, o.height); }

// The rig looking straight down -z onto the scene centred at the origin.
RigView TopView(const SceneOptions& o) {
  return OrthographicView(o.width, o.height, {0, 0, 0.5}, {0, 0, -1}, {0, 1, 0}, OrthoPitch(o));
}

Texture PrintedTexture(uint64_t seed, int face) {
  const uint64_t s = seed * 31 + static_cast<uint64_t>(face);
  const glm::dvec3 a = face % 2 ? glm::dvec3(0.82, 0.62, 0.36) : glm::dvec3(0.78, 0.74, 0.42);
  const glm::dvec3 b = face % 2 ? glm::dvec3(0.18, 0.30, 0.52) : glm::dvec3(0.42, 0.16, 0.20);
  Texture checker = CheckerTexture(0.16, a, b, 0.25, s);
  Texture blotches = NoiseTexture(0.35, {0.55, 0.6, 0.65}, {1, 1, 1}, s + 7);
  return [checker, blotches](const glm::dvec2& st) { return checker(st) * blotches(st); };
}

const glm::dvec3 kWhite{0.8, 0.8, 0.8};

// Two planes meeting at 90 degrees along the y axis (the crease at z = 0), each tilted 45 degrees
// to the viewing direction, like the dense groove: the left face z = -x, the right face z = x.
void AddGroove(SceneGeometry& g, Texture left, Texture right) {
  const double L = 1.05, Y = 1.1;
  g.Add(Surface::Quad({0, -Y, 0}, {0, 2 * Y, 0}, {-L, 0, L}, Diffuse(std::move(left))));
  g.Add(Surface::Quad({0, -Y, 0}, {L, 0, L}, {0, 2 * Y, 0}, Diffuse(std::move(right))));
}

SceneSetup Groove(const SceneOptions& o, bool left_textured, bool right_textured) {
  SceneSetup s;
  AddGroove(s.geometry, left_textured ? PrintedTexture(o.seed, 0) : ConstantTexture(kWhite),
            right_textured ? PrintedTexture(o.seed, 1) : ConstantTexture(kWhite));
  s.views = {TopView(o)};
  return s;
}

SceneSetup FlatPlane(const SceneOptions& o, Texture albedo) {
  SceneSetup s;
  s.geometry.Add(Surface::Quad({-1.5, -1.5, 0}, {3, 0, 0}, {0, 3, 0}, Diffuse(std::move(albedo))));
  s.views = {TopView(o)};
  return s;
}

SceneSetup Book(const SceneOptions& o) {
  SceneSetup s;
  const double open = 20 * kPi / 180;  // each page rises 20 degrees: a 140-degree opening
  const double c = std::cos(open), sn = std::sin(open), ph = 1.4;
  TextTextureOptions text;
  text.page_size = {1, ph};
  text.line_height = 0.065;
  s.geometry.Add(
      Surface::Quad({0, ph / 2, 0}, {-c, 0, sn}, {0, -ph, 0}, Diffuse(TextTexture(text, o.seed))));
  s.geometry.Add(Surface::Quad({0, -ph / 2, 0}, {c, 0, sn}, {0, ph, 0},
                               Diffuse(TextTexture(text, o.seed + 1))));
  // The table under the book.
  s.geometry.Add(Surface::Quad(
      {-2.5, -2.5, -0.04}, {5, 0, 0}, {0, 5, 0},
      Diffuse(NoiseTexture(0.08, {0.22, 0.13, 0.07}, {0.42, 0.27, 0.15}, o.seed + 2))));
  const double fov = 2 * std::atan(1.15 / 3.4);
  s.views = {PinholeView(0, 0, o.width, o.height, {0, -0.35, 3.4}, {0, 0, 0.1}, {0, 1, 0}, fov)};
  return s;
}

SceneSetup Blocker(const SceneOptions& o) {
  SceneSetup s;
  const Texture paper = NoiseTexture(0.3, {0.72, 0.72, 0.7}, {0.86, 0.85, 0.82}, o.seed);
  AddGroove(s.geometry, paper, Tinted(paper, {0.95, 0.97, 1.0}));
  // A thin slab standing in the crease: seen almost edge-on, it blocks most of the light
  // between the faces near y = 0 and casts inter-reflection shadows on both.
  s.geometry.AddBox({-0.05, -0.4, 0.05}, {0.05, 0.4, 0.75},
                    Diffuse(ConstantTexture({0.6, 0.3, 0.2})));
  s.views = {TopView(o)};
  return s;
}

// Deterministic uniform in [0, 1) for layout choices.
double LayoutRandom(uint64_t seed, int k) { return LatticeRandom(k, 0, seed ^ 0x51ab); }

SceneSetup Subsurface(const SceneOptions& o) {
  SceneSetup s;
  s.geometry.Add(
      Surface::Quad({-1.5, -1.5, 0}, {3, 0, 0}, {0, 3, 0},
                    Diffuse(NoiseTexture(0.1, {0.025, 0.025, 0.03}, {0.06, 0.055, 0.06}, o.seed))));
  const glm::dvec3 palette[6] = {{0.85, 0.12, 0.08}, {0.9, 0.45, 0.08},  {0.88, 0.78, 0.16},
                                 {0.22, 0.72, 0.15}, {0.75, 0.75, 0.62}, {0.62, 0.1, 0.32}};
  for (int k = 0; k < 6; ++k) {
    const double r = 0.17 + 0.05 * LayoutRandom(o.seed, 3 * k);
    const double cx = -0.65 + 0.65 * (k % 3) + 0.08 * (LayoutRandom(o.seed, 3 * k + 1) - 0.5);
    const double cy = -0.33 + 0.66 * (k / 3) + 0.08 * (LayoutRandom(o.seed, 3 * k + 2) - 0.5);
    Material m;
    m.albedo = ConstantTexture(0.08 * palette[k] + glm::dvec3(0.02));
    m.subsurface = 0.85 * palette[k];
    m.subsurface_sigma = {0.01, 0.03, 0.07};
    m.subsurface_weight = {0.25, 0.45, 0.30};
    Surface blob = Surface::Sphere({cx, cy, 0.35 * r}, r, m);
    blob.object = k + 1;
    s.geometry.Add(blob);
  }
  s.views = {TopView(o)};
  return s;
}

SceneSetup MirrorScene(const SceneOptions& o) {
  SceneSetup s;
  s.geometry.Add(Surface::Quad({-1.1, -1.1, 0}, {1.22, 0, 0}, {0, 2.2, 0},
                               Diffuse(PrintedTexture(o.seed, 0))));
  s.geometry.AddBox({-0.6, -0.3, 0}, {-0.3, 0.3, 0.25}, Diffuse(ConstantTexture({0.3, 0.6, 0.75})));
  // A steep mirror (75 degrees from the floor) to the right: rays going down reflect 30 degrees
  // off vertical towards -x and land on the floor, which is thus seen twice.
  Material mirror;
  mirror.mirror = o.mirror_reflectance;
  const double t = 1 / std::tan(75 * kPi / 180);
  s.geometry.Add(Surface::Quad({0.2, -1.1, 0.05}, {0.85, 0, 0.85 / t}, {0, 2.2, 0}, mirror));
  s.views = {TopView(o)};
  return s;
}

SceneSetup Lightfield(const SceneOptions& o) {
  SceneSetup s;
  s.geometry.Add(Surface::Quad(
      {-1.6, -1.6, 0}, {3.2, 0, 0}, {0, 3.2, 0},
      Diffuse(CheckerTexture(0.2, {0.72, 0.68, 0.55}, {0.25, 0.3, 0.35}, 0.2, o.seed))));
  s.geometry.AddBox({-0.75, -0.05, 0}, {-0.25, 0.45, 0.45},
                    Diffuse(NoiseTexture(0.15, {0.6, 0.2, 0.12}, {0.85, 0.4, 0.25}, o.seed + 1)));
  s.geometry.Add(
      Surface::Sphere({0.4, -0.25, 0.3}, 0.3,
                      Diffuse(NoiseTexture(0.2, {0.2, 0.45, 0.7}, {0.4, 0.65, 0.9}, o.seed + 2))));
  s.views = MirrorArrayViews(o.width, o.height, o.mirror_reflectance);
  return s;
}

SceneSetup HdrExtreme(const SceneOptions& o) {
  // Neutral albedo from 1e-4 (black velvet, the left 35%) up to 1 in decade bands, plus a small
  // retroreflective disc: the floodlit image spans more than 10^6 : 1. The plane's st = (x, y)
  // + 1.5.
  Material m;
  m.albedo = [](const glm::dvec2& st) {
    const double x = st.x - 1.5;
    if (x < -0.3) return glm::dvec3(1e-4);
    const int band = std::min(3, static_cast<int>((x + 0.3) / 0.325));
    return glm::dvec3(std::pow(10.0, band - 3));
  };
  const double radius = std::max(0.05, 3 * OrthoPitch(o));
  const double gain = o.retro_gain;
  m.retro = [radius, gain](const glm::dvec2& st) {
    const glm::dvec2 p = st - glm::dvec2(1.5 + 0.5, 1.5 + 0.35);
    return glm::dot(p, p) < radius * radius ? glm::dvec3(gain) : glm::dvec3(0);
  };
  SceneSetup s;
  s.geometry.Add(Surface::Quad({-1.5, -1.5, 0}, {3, 0, 0}, {0, 3, 0}, m));
  s.views = {TopView(o)};
  return s;
}

const std::vector<Entry>& Catalog() {
  static const std::vector<Entry> entries = {
      {{"white",
        "calibration target: a white (albedo 1) diffuse plane facing the rig, 1/pi per ray"},
       [](const SceneOptions& o) { return FlatPlane(o, ConstantTexture(glm::dvec3(1))); }},
      {{"plane",
        "textured diffuse plane (paper Fig. 2 I): direct bounce only, blurred by the optics"},
       [](const SceneOptions& o) { return FlatPlane(o, PrintedTexture(o.seed, 0)); }},
      {{"groove-white", "two white planes at 90 degrees with inter-reflection (Fig. 2 II)"},
       [](const SceneOptions& o) { return Groove(o, false, false); }},
      {{"groove-mixed", "a white plane facing a textured one at 90 degrees (Fig. 2 III)"},
       [](const SceneOptions& o) { return Groove(o, false, true); }},
      {{"groove-textured", "two textured planes at 90 degrees with inter-reflection (Fig. 2 IV)"},
       [](const SceneOptions& o) { return Groove(o, true, true); }},
      {{"book", "an open book: two text pages at 140 degrees on a table, pinhole view (Fig. 8)"},
       Book},
      {{"blocker",
        "a groove with a slab standing in the crease: visibility and inter-reflection shadows"},
       Blocker},
      {{"subsurface",
        "six translucent blobs on a dark base: dense transport near the diagonal (Fig. 1)"},
       Subsurface},
      {{"mirror",
        "a steep mirror beside a textured floor and a box: sparse off-diagonal transport"},
       MirrorScene},
      {{"lightfield-3x3", "3x3 views of a floor, a box and a ball through a mirror array (Fig. 7)"},
       Lightfield},
      {{"hdr-extreme",
        "albedo from 1e-4 to 1 and a retroreflective spot: floodlit range over 10^6:1"},
       HdrExtreme},
      {{"dark", "the textured groove scaled to 1e-4: signal at the noise floor"},
       [](const SceneOptions& o) {
         SceneSetup s = Groove(o, true, true);
         s.scale = o.dark_scale;
         return s;
       }},
      {{"asymmetric",
        "the textured groove plus a lens ghost: a controlled departure from symmetry"},
       [](const SceneOptions& o) {
         SceneSetup s = Groove(o, true, true);
         s.ghost = o.asymmetry;
         return s;
       }},
  };
  return entries;
}

}  // namespace

std::vector<RigView> MirrorArrayViews(int width, int height, double mirror_reflectance) {
  const glm::dvec3 target{0, 0, 0.2};
  std::vector<RigView> views;
  for (int ty = 0; ty < 3; ++ty)
    for (int tx = 0; tx < 3; ++tx) {
      const int x0 = tx * width / 3, x1 = (tx + 1) * width / 3;
      const int y0 = ty * height / 3, y1 = (ty + 1) * height / 3;
      const double az = (-90.0 + 14.0 * (tx - 1)) * kPi / 180;
      const double el = (62.0 + 10.0 * (ty - 1)) * kPi / 180;
      const glm::dvec3 eye = target + 4.5 * glm::dvec3(std::cos(el) * std::cos(az),
                                                       std::cos(el) * std::sin(az), std::sin(el));
      RigView v =
          PinholeView(x0, y0, x1 - x0, y1 - y0, eye, target, {0, 0, 1}, 2 * std::atan(1.5 / 4.5));
      v.weight = mirror_reflectance;
      views.push_back(v);
    }
  return views;
}

std::vector<SceneInfo> SceneCatalog() {
  std::vector<SceneInfo> out;
  for (const Entry& e : Catalog()) out.push_back(e.info);
  return out;
}

std::unique_ptr<SurfaceTransport> MakeSurfaceScene(const std::string& name,
                                                   const SceneOptions& options) {
  options.Check();
  for (const Entry& e : Catalog())
    if (e.info.name == name) {
      SceneSetup setup = e.build(options);
      setup.name = e.info.name;
      setup.description = e.info.description;
      return std::make_unique<SurfaceTransport>(std::move(setup), options);
    }
  std::string known;
  for (const Entry& e : Catalog()) known += (known.empty() ? "" : ", ") + e.info.name;
  throw std::invalid_argument("unknown scene '" + name + "'; the scenes are: " + known);
}

std::unique_ptr<SceneTransport> MakeScene(const std::string& name, const SceneOptions& options) {
  return MakeSurfaceScene(name, options);
}

}  // namespace sp::core
