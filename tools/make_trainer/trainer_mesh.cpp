#include "trainer_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "trainer_rig.hpp"

namespace dx::trainer {
namespace {

// A few influences, merged by joint, reduced to the four largest when the vertex is emitted.
struct Influence {
  std::vector<std::pair<int, float>> items;
  void add(int joint, float weight) {
    if (weight <= 0.0f) return;
    for (auto& [j, w] : items)
      if (j == joint) { w += weight; return; }
    items.push_back({joint, weight});
  }
  static Influence single(int joint) { Influence i; i.add(joint, 1.0f); return i; }
};

float smoothstep01(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

int joint(const std::string& name) {
  const int index = rig_find(name);
  if (index < 0) std::abort();  // programming error in this tool: the rig table and the mesh disagree
  return index;
}


// The mesh under construction: one shared vertex set, one material per triangle.
struct Builder {
  std::vector<glm::vec3> positions;
  std::vector<Influence> influences;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<int> materials;

  uint32_t vertex(glm::vec3 p, const Influence& influence) {
    positions.push_back(p);
    influences.push_back(influence);
    return static_cast<uint32_t>(positions.size() - 1);
  }
  void triangle(uint32_t a, uint32_t b, uint32_t c, int material) {
    triangles.push_back({a, b, c});
    materials.push_back(material);
  }
  // Joins consecutive rings. A ring of one vertex is a pole. Rings are ordered along the
  // sweep direction t and wind from u towards v = t x u, which makes the faces point outwards.
  void strip(const std::vector<std::vector<uint32_t>>& rings, const std::vector<int>& band_material) {
    for (size_t r = 0; r + 1 < rings.size(); ++r) {
      const auto& a = rings[r];
      const auto& b = rings[r + 1];
      const int m = band_material[r];
      const size_t n = std::max(a.size(), b.size());
      for (size_t k = 0; k < n; ++k) {
        const size_t k1 = (k + 1) % n;
        if (a.size() == 1) {
          triangle(a[0], b[k1], b[k], m);
        } else if (b.size() == 1) {
          triangle(a[k], a[k1], b[0], m);
        } else {
          triangle(a[k], a[k1], b[k1], m);
          triangle(a[k], b[k1], b[k], m);
        }
      }
    }
  }
};

// ---- Swept tubes -------------------------------------------------------------------------

struct Key {
  glm::vec3 center;
  float ru;  // radius along u (the part's reference direction, made normal to the path)
  float rv;  // radius along v = t x u
};

// Weight hand-over from one joint to the next at a point on the path.
struct Boundary {
  glm::vec3 at;
  int before;
  int after;
  float width;  // half-width of the blend, metres
};

struct MaterialSwitch {
  glm::vec3 at;
  int material;  // material from this point on
};

struct TubeSpec {
  std::vector<Key> keys;
  glm::vec3 reference{0, 1, 0};
  int segments = 16;
  float spacing = 0.015f;  // ring spacing along the path
  float squareness = 2.0f;  // superellipse exponent of the cross-section (2: ellipse)
  bool cap_start = true;
  bool cap_end = true;
  float cap_scale = 1.0f;   // cap length as a fraction of the smaller end radius
  int first_joint = 0;      // influence before the first boundary
  std::vector<Boundary> boundaries;
  int material = kSkin;
  std::vector<MaterialSwitch> switches;
  // Optional per-vertex extra weights (e.g. the torso's shoulder region).
  std::function<void(glm::vec3, Influence&)> extra;
};

// Uniform Catmull-Rom between keys i and i+1 at t, ends clamped.
template <class T>
T catmull(const std::vector<T>& v, int i, float t) {
  const int n = static_cast<int>(v.size());
  const T& p0 = v[std::max(i - 1, 0)];
  const T& p1 = v[i];
  const T& p2 = v[std::min(i + 1, n - 1)];
  const T& p3 = v[std::min(i + 2, n - 1)];
  const float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((2.0f * p1) + (-p0 + p2) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                 (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * t3);
}

// Arc length of the key polyline at the point closest to `p`.
float project(const std::vector<Key>& keys, glm::vec3 p) {
  float best_d = 1e30f, best_s = 0.0f, s = 0.0f;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    const glm::vec3 a = keys[i].center, b = keys[i + 1].center;
    const float len = glm::length(b - a);
    const float t = len > 0 ? std::clamp(glm::dot(p - a, b - a) / (len * len), 0.0f, 1.0f) : 0.0f;
    const float d = glm::length(a + t * (b - a) - p);
    if (d < best_d) { best_d = d; best_s = s + t * len; }
    s += len;
  }
  return best_s;
}

Influence chain_influence(const TubeSpec& spec, const std::vector<float>& boundary_s, float s) {
  int current = spec.first_joint;
  for (size_t b = 0; b < spec.boundaries.size(); ++b) {
    const Boundary& bd = spec.boundaries[b];
    const float lo = boundary_s[b] - bd.width, hi = boundary_s[b] + bd.width;
    if (s >= hi) { current = bd.after; continue; }
    Influence result;
    if (s <= lo) { result.add(current, 1.0f); return result; }
    const float w = smoothstep01((s - lo) / (hi - lo));
    result.add(bd.before, 1.0f - w);
    result.add(bd.after, w);
    return result;
  }
  return Influence::single(current);
}

struct RingSample {
  glm::vec3 center;
  float ru, rv;
  float s;
};

void add_tube(Builder& out, const TubeSpec& spec) {
  std::vector<glm::vec3> centers;
  std::vector<glm::vec2> radii;
  for (const Key& k : spec.keys) {
    centers.push_back(k.center);
    radii.push_back({k.ru, k.rv});
  }
  // Samples along the path, evenly spaced per key segment.
  std::vector<RingSample> samples;
  float s0 = 0.0f;
  for (size_t i = 0; i + 1 < spec.keys.size(); ++i) {
    const float len = glm::length(centers[i + 1] - centers[i]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / spec.spacing)));
    const int last = (i + 2 == spec.keys.size()) ? n : n - 1;
    for (int j = 0; j <= last; ++j) {
      const float t = static_cast<float>(j) / n;
      const glm::vec2 r = catmull(radii, static_cast<int>(i), t);
      samples.push_back({catmull(centers, static_cast<int>(i), t), r.x, r.y, s0 + t * len});
    }
    s0 += len;
  }
  std::vector<float> boundary_s;
  for (const Boundary& b : spec.boundaries) boundary_s.push_back(project(spec.keys, b.at));
  std::vector<float> switch_s;
  for (const MaterialSwitch& m : spec.switches) switch_s.push_back(project(spec.keys, m.at));
  auto material_at = [&](float s) {
    int m = spec.material;
    for (size_t i = 0; i < spec.switches.size(); ++i)
      if (s >= switch_s[i]) m = spec.switches[i].material;
    return m;
  };

  // Frames: tangent from neighbouring samples, u = reference made normal to it.
  const size_t n = samples.size();
  std::vector<std::vector<uint32_t>> rings;
  std::vector<int> band_material;
  auto frame = [&](size_t i, glm::vec3& t, glm::vec3& u, glm::vec3& v) {
    t = glm::normalize(samples[std::min(i + 1, n - 1)].center - samples[i == 0 ? 0 : i - 1].center);
    u = glm::normalize(spec.reference - glm::dot(spec.reference, t) * t);
    v = glm::cross(t, u);
  };
  auto ring = [&](glm::vec3 c, glm::vec3 u, glm::vec3 v, float ru, float rv, const Influence& base) {
    std::vector<uint32_t> r;
    if (ru < 1e-6f || rv < 1e-6f) {
      Influence inf = base;
      if (spec.extra) spec.extra(c, inf);
      r.push_back(out.vertex(c, inf));
      return r;
    }
    const float e = 2.0f / spec.squareness;
    for (int k = 0; k < spec.segments; ++k) {
      const float a = 2.0f * kPi * k / spec.segments;
      const float ca = std::cos(a), sa = std::sin(a);
      const float x = std::copysign(std::pow(std::fabs(ca), e), ca);
      const float y = std::copysign(std::pow(std::fabs(sa), e), sa);
      const glm::vec3 p = c + ru * x * u + rv * y * v;
      Influence inf = base;
      if (spec.extra) spec.extra(p, inf);
      r.push_back(out.vertex(p, inf));
    }
    return r;
  };
  constexpr int kCapRings = 3;
  auto cap = [&](size_t i, float direction, bool reverse) {
    glm::vec3 t, u, v;
    frame(i, t, u, v);
    const RingSample& sm = samples[i];
    const Influence inf = chain_influence(spec, boundary_s, sm.s);
    const float length = spec.cap_scale * std::min(sm.ru, sm.rv);
    std::vector<std::vector<uint32_t>> cap_rings;
    for (int k = kCapRings; k >= 1; --k) {  // from the pole towards the tube
      const float angle = 0.5f * kPi * k / kCapRings;
      const float scale = std::cos(angle);
      cap_rings.push_back(ring(sm.center + direction * length * std::sin(angle) * t, u, v,
                               sm.ru * scale, sm.rv * scale, inf));
    }
    if (reverse) std::reverse(cap_rings.begin(), cap_rings.end());
    return cap_rings;
  };

  if (spec.cap_start) {
    for (auto& r : cap(0, -1.0f, false)) {
      rings.push_back(std::move(r));
      band_material.push_back(material_at(0.0f));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    glm::vec3 t, u, v;
    frame(i, t, u, v);
    rings.push_back(ring(samples[i].center, u, v, samples[i].ru, samples[i].rv,
                         chain_influence(spec, boundary_s, samples[i].s)));
    const float mid = i + 1 < n ? 0.5f * (samples[i].s + samples[i + 1].s) : samples[i].s;
    band_material.push_back(material_at(mid));
  }
  if (spec.cap_end) {
    for (auto& r : cap(n - 1, 1.0f, true)) {
      rings.push_back(std::move(r));
      band_material.push_back(material_at(samples.back().s));
    }
  }
  out.strip(rings, band_material);
}

// ---- Ellipsoids --------------------------------------------------------------------------

struct EllipsoidSpec {
  glm::vec3 center;
  glm::vec3 radii;
  int rows = 12;
  int segments = 16;
  Influence influence;
  int material = kSkin;
  // Polar angle (from +Y) where the surface stops, by azimuth towards +Z; pi: closed.
  std::function<float(float azimuth)> theta_max;
  // Optional shaping of the radii by normalised height (-1 bottom .. 1 top).
  std::function<glm::vec3(float height, glm::vec3 radii)> shape;
};

// Swept from the top pole down (t = -Y, u = +X, v = +Z), so the strip winds outwards.
void add_ellipsoid(Builder& out, const EllipsoidSpec& spec) {
  std::vector<std::vector<uint32_t>> rings;
  std::vector<int> band_material;
  const glm::vec3 top = spec.center + glm::vec3(0, spec.radii.y, 0);
  rings.push_back({out.vertex(top, spec.influence)});
  band_material.push_back(spec.material);
  const bool closed = !spec.theta_max;
  const int last_row = closed ? spec.rows - 1 : spec.rows;
  for (int row = 1; row <= last_row; ++row) {
    std::vector<uint32_t> r;
    for (int k = 0; k < spec.segments; ++k) {
      const float phi = 2.0f * kPi * k / spec.segments;
      const float theta_end = closed ? kPi : spec.theta_max(phi);
      const float theta = theta_end * row / spec.rows;
      const float h = std::cos(theta);
      const glm::vec3 rad = spec.shape ? spec.shape(h, spec.radii) : spec.radii;
      const glm::vec3 p = spec.center + glm::vec3(rad.x * std::sin(theta) * std::cos(phi), rad.y * h,
                                                  rad.z * std::sin(theta) * std::sin(phi));
      r.push_back(out.vertex(p, spec.influence));
    }
    rings.push_back(std::move(r));
    band_material.push_back(spec.material);
  }
  if (closed) {
    const glm::vec3 bottom = spec.center - glm::vec3(0, spec.radii.y, 0);
    rings.push_back({out.vertex(bottom, spec.influence)});
    band_material.push_back(spec.material);
  }
  out.strip(rings, band_material);
}

// ---- Body parts --------------------------------------------------------------------------

glm::vec3 jp(const std::string& name) { return rig_joints()[joint(name)].position; }

void add_torso(Builder& out) {
  TubeSpec t;
  t.reference = {1, 0, 0};  // u = +X (half-width), v = -Z (half-depth)
  t.segments = 24;
  t.spacing = 0.032f;
  t.squareness = 2.5f;
  t.cap_scale = 0.55f;  // a shallow crotch
  t.keys = {
      {{0, 0.845f, 0.000f}, 0.135f, 0.095f}, {{0, 0.900f, 0.000f}, 0.160f, 0.105f},
      {{0, 0.970f, -0.005f}, 0.165f, 0.110f}, {{0, 1.060f, 0.000f}, 0.140f, 0.095f},
      {{0, 1.170f, 0.005f}, 0.150f, 0.100f}, {{0, 1.280f, 0.012f}, 0.165f, 0.110f},
      {{0, 1.370f, 0.005f}, 0.175f, 0.100f}, {{0, 1.430f, -0.005f}, 0.150f, 0.080f},
      {{0, 1.480f, -0.010f}, 0.085f, 0.060f}, {{0, 1.500f, -0.010f}, 0.060f, 0.050f},
  };
  t.first_joint = joint("Hips");
  t.boundaries = {{jp("Spine"), joint("Hips"), joint("Spine"), 0.04f},
                  {jp("Chest"), joint("Spine"), joint("Chest"), 0.04f},
                  {jp("UpperChest"), joint("Chest"), joint("UpperChest"), 0.04f},
                  {jp("Neck"), joint("UpperChest"), joint("Neck"), 0.03f}};
  t.material = kTrousers;
  t.switches = {{{0, 0.985f, 0}, kShirt}};
  // The top corners follow the clavicles a little, so shrugging lifts the shoulder line.
  const int left = joint("LeftShoulder"), right = joint("RightShoulder");
  t.extra = [left, right](glm::vec3 p, Influence& inf) {
    const float w = 0.6f * smoothstep01((std::fabs(p.x) - 0.09f) / 0.08f) * smoothstep01((p.y - 1.33f) / 0.08f);
    if (w <= 0.0f) return;
    for (auto& item : inf.items) item.second *= 1.0f - w;
    inf.add(p.x > 0 ? left : right, w);
  };
  add_tube(out, t);

  TubeSpec neck;
  neck.segments = 16;
  neck.spacing = 0.025f;
  neck.reference = {1, 0, 0};
  neck.keys = {{{0, 1.420f, -0.012f}, 0.056f, 0.053f}, {{0, 1.500f, -0.010f}, 0.058f, 0.055f},
               {{0, 1.560f, -0.004f}, 0.055f, 0.052f}, {{0, 1.620f, 0.000f}, 0.052f, 0.050f}};
  neck.first_joint = joint("UpperChest");
  neck.boundaries = {{jp("Neck"), joint("UpperChest"), joint("Neck"), 0.03f},
                     {jp("Head"), joint("Neck"), joint("Head"), 0.025f}};
  add_tube(out, neck);
}

void add_head(Builder& out) {
  const glm::vec3 c{0.0f, 1.642f, 0.012f};
  const glm::vec3 r{0.077f, 0.108f, 0.092f};
  const Influence head = Influence::single(joint("Head"));
  EllipsoidSpec skull{c, r, 14, 22, head, kSkin};
  skull.shape = [](float h, glm::vec3 radii) {  // narrower jaw and chin below the middle
    if (h >= 0.0f) return radii;
    const float d = -h;
    return glm::vec3(radii.x * (1.0f - 0.22f * d), radii.y, radii.z * (1.0f - 0.06f * d));
  };
  add_ellipsoid(out, skull);

  EllipsoidSpec hair{c + glm::vec3(0, 0.004f, -0.004f), r * 1.05f, 9, 22, head, kHair};
  hair.theta_max = [](float phi) { return radians(88.0f - 26.0f * std::sin(phi)); };
  add_ellipsoid(out, hair);

  add_ellipsoid(out, {{0.0f, 1.636f, 0.099f}, {0.011f, 0.019f, 0.014f}, 5, 8, head, kSkin});
  for (float side : {1.0f, -1.0f}) {
    add_ellipsoid(out, {{0.076f * side, 1.655f, 0.004f}, {0.011f, 0.027f, 0.016f}, 5, 8, head, kSkin});
    const int eye = joint(side > 0 ? "LeftEye" : "RightEye");
    add_ellipsoid(out, {rig_joints()[eye].position, glm::vec3(0.012f), 5, 8, Influence::single(eye), kEyes});
  }
}

void add_arm(Builder& out, const std::string& side, float sx) {
  auto j = [&](const char* name) { return joint(side + name); };
  auto p = [&](const char* name) { return jp(side + name); };
  TubeSpec arm;
  arm.reference = {0, 1, 0};  // u = +Y (vertical radius), v = +-Z
  arm.segments = 14;
  arm.spacing = 0.028f;
  const float y = 1.430f;
  const std::pair<float, glm::vec2> profile[] = {
      {0.085f, {0.050f, 0.050f}}, {0.140f, {0.056f, 0.055f}}, {0.190f, {0.053f, 0.050f}},
      {0.260f, {0.046f, 0.045f}}, {0.350f, {0.042f, 0.042f}}, {0.440f, {0.036f, 0.038f}},
      {0.470f, {0.036f, 0.039f}}, {0.530f, {0.038f, 0.042f}}, {0.620f, {0.031f, 0.035f}},
      {0.700f, {0.022f, 0.030f}}, {0.728f, {0.021f, 0.030f}}};
  for (const auto& [x, r] : profile) arm.keys.push_back({{x * sx, y, 0.0f}, r.x, r.y});
  arm.first_joint = j("Shoulder");
  arm.boundaries = {{p("UpperArm"), j("Shoulder"), j("UpperArm"), 0.04f},
                    {p("LowerArm"), j("UpperArm"), j("LowerArm"), 0.035f},
                    {p("Hand"), j("LowerArm"), j("Hand"), 0.015f}};
  arm.material = kShirt;
  arm.switches = {{{0.40f * sx, y, 0.0f}, kSkin}};  // short sleeves
  add_tube(out, arm);

  TubeSpec palm;
  palm.reference = {0, 1, 0};  // u = +Y (thickness), v = +-Z (width)
  palm.segments = 12;
  palm.spacing = 0.018f;
  palm.squareness = 2.6f;
  const std::pair<float, glm::vec2> palm_profile[] = {{0.700f, {0.020f, 0.030f}}, {0.725f, {0.019f, 0.036f}},
                                                      {0.770f, {0.017f, 0.043f}}, {0.812f, {0.014f, 0.042f}},
                                                      {0.826f, {0.010f, 0.036f}}};
  for (const auto& [x, r] : palm_profile) palm.keys.push_back({{x * sx, 1.429f, 0.0f}, r.x, r.y});
  palm.first_joint = j("LowerArm");
  palm.boundaries = {{p("Hand"), j("LowerArm"), j("Hand"), 0.02f}};
  add_tube(out, palm);

  struct Finger {
    const char* names[4];
    float radius;
  };
  const Finger fingers[] = {
      {{"ThumbMetacarpal", "ThumbProximal", "ThumbDistal", "ThumbTip"}, 0.0105f},
      {{"IndexProximal", "IndexIntermediate", "IndexDistal", "IndexTip"}, 0.0090f},
      {{"MiddleProximal", "MiddleIntermediate", "MiddleDistal", "MiddleTip"}, 0.0092f},
      {{"RingProximal", "RingIntermediate", "RingDistal", "RingTip"}, 0.0087f},
      {{"LittleProximal", "LittleIntermediate", "LittleDistal", "LittleTip"}, 0.0076f}};
  for (const Finger& f : fingers) {
    const bool thumb = std::string(f.names[0]).starts_with("Thumb");
    TubeSpec tube;
    tube.reference = {0, 1, 0};
    tube.segments = 7;
    tube.spacing = 0.016f;
    const glm::vec3 base = p(f.names[0]), next = p(f.names[1]);
    const glm::vec3 dir = glm::normalize(next - base);
    const glm::vec3 tip = p(f.names[3]);
    const glm::vec3 tip_dir = glm::normalize(tip - p(f.names[2]));
    const float r = f.radius;
    // Starts inside the palm; the rounded cap ends at the fingertip joint.
    const glm::vec3 start = base - dir * (thumb ? 0.012f : 0.010f);
    if (thumb) {
      tube.keys = {{start, r * 1.3f, r * 1.5f}, {base, r * 1.35f, r * 1.45f}, {next, r * 1.05f, r * 1.1f},
                   {p(f.names[2]), r * 0.95f, r}, {tip - tip_dir * r * 0.85f, r * 0.85f, r * 0.9f}};
    } else {
      tube.keys = {{start, r * 0.95f, r}, {base, r * 0.95f, r}, {next, r * 0.88f, r * 0.92f},
                   {p(f.names[2]), r * 0.82f, r * 0.86f}, {tip - tip_dir * r * 0.8f, r * 0.75f, r * 0.8f}};
    }
    tube.first_joint = j("Hand");
    tube.boundaries = {{base, j("Hand"), j(f.names[0]), thumb ? 0.012f : 0.008f},
                       {next, j(f.names[0]), j(f.names[1]), 0.006f},
                       {p(f.names[2]), j(f.names[1]), j(f.names[2]), 0.005f}};
    tube.cap_start = true;
    add_tube(out, tube);
  }
}

void add_leg(Builder& out, const std::string& side, float sx) {
  auto j = [&](const char* name) { return joint(side + name); };
  auto p = [&](const char* name) { return jp(side + name); };
  TubeSpec leg;
  leg.reference = {0, 0, 1};  // t = -Y: u = +Z (depth), v = -X (width)
  leg.segments = 14;
  leg.spacing = 0.034f;
  struct LegKey { float y, z, rz, rx; };
  // The top starts inside the torso, narrow enough not to poke out at the hips.
  const LegKey keys[] = {{0.970f, 0.000f, 0.070f, 0.066f}, {0.920f, 0.000f, 0.082f, 0.080f},
                         {0.800f, 0.002f, 0.078f, 0.074f}, {0.650f, 0.004f, 0.066f, 0.064f},
                         {0.540f, 0.006f, 0.055f, 0.054f}, {0.500f, 0.006f, 0.052f, 0.052f},
                         {0.420f, -0.004f, 0.057f, 0.053f}, {0.300f, -0.004f, 0.048f, 0.045f},
                         {0.160f, -0.004f, 0.036f, 0.035f}, {0.085f, -0.005f, 0.036f, 0.037f}};
  for (const LegKey& k : keys) leg.keys.push_back({{0.090f * sx, k.y, k.z}, k.rz, k.rx});
  leg.first_joint = joint("Hips");
  leg.boundaries = {{p("UpperLeg"), joint("Hips"), j("UpperLeg"), 0.05f},
                    {p("LowerLeg"), j("UpperLeg"), j("LowerLeg"), 0.04f},
                    {p("Foot"), j("LowerLeg"), j("Foot"), 0.03f}};
  leg.material = kTrousers;
  add_tube(out, leg);

  TubeSpec foot;
  foot.reference = {0, 1, 0};  // t = +Z: u = +Y (height), v = -X (width)
  foot.segments = 12;
  foot.spacing = 0.024f;
  foot.squareness = 2.4f;
  struct FootKey { float z, y, ry, rx; };
  const FootKey keys_f[] = {{-0.055f, 0.045f, 0.040f, 0.035f}, {-0.020f, 0.050f, 0.048f, 0.040f},
                            {0.040f, 0.045f, 0.042f, 0.045f}, {0.120f, 0.028f, 0.026f, 0.048f},
                            {0.175f, 0.022f, 0.020f, 0.040f}};
  for (const FootKey& k : keys_f) foot.keys.push_back({{0.090f * sx, k.y, k.z}, k.ry, k.rx});
  foot.first_joint = j("Foot");
  foot.boundaries = {{p("Toes"), j("Foot"), j("Toes"), 0.02f}};
  foot.material = kShoes;
  add_tube(out, foot);
}

// ---- Output ------------------------------------------------------------------------------

// Four largest influences, normalised and quantised to 1/1024 so the file is stable. A slot whose
// weight rounds to zero names joint 0 (glTF: unused joint slots have index 0 and weight 0).
void finish_weights(const Influence& in, glm::u16vec4& joints, glm::vec4& weights) {
  auto items = in.items;
  std::stable_sort(items.begin(), items.end(), [](auto& a, auto& b) { return a.second > b.second; });
  if (items.size() > 4) items.resize(4);
  float sum = 0.0f;
  for (auto& it : items) sum += it.second;
  int q[4] = {0, 0, 0, 0};
  int total = 0;
  joints = glm::u16vec4(0);
  for (size_t i = 0; i < items.size(); ++i) {
    q[i] = static_cast<int>(std::lround(items[i].second / sum * 1024.0f));
    total += q[i];
    joints[i] = static_cast<uint16_t>(items[i].first);
  }
  q[0] += 1024 - total;  // rounding remainder on the largest
  for (int i = 0; i < 4; ++i) {
    weights[i] = q[i] / 1024.0f;
    if (q[i] == 0) joints[i] = 0;
  }
}

float quantise(float v, float step) { return std::round(v / step) * step; }

std::vector<glm::vec3> vertex_normals(const Builder& b) {
  std::vector<glm::vec3> n(b.positions.size(), glm::vec3(0.0f));
  for (const auto& t : b.triangles) {
    const glm::vec3 face = glm::cross(b.positions[t[1]] - b.positions[t[0]], b.positions[t[2]] - b.positions[t[0]]);
    for (uint32_t v : t) n[v] += face;  // area-weighted
  }
  for (auto& v : n) {
    const float len = glm::length(v);
    v = len > 0 ? v / len : glm::vec3(0, 1, 0);
  }
  return n;
}

}  // namespace

const std::array<BodyMaterial, kMaterialCount>& body_materials() {
  static const std::array<BodyMaterial, kMaterialCount> materials = {{
      {"Skin", {0.87f, 0.67f, 0.55f, 1.0f}, 0.6f},
      {"Shirt", {0.16f, 0.36f, 0.62f, 1.0f}, 0.8f},
      {"Trousers", {0.20f, 0.21f, 0.24f, 1.0f}, 0.85f},
      {"Shoes", {0.10f, 0.08f, 0.07f, 1.0f}, 0.5f},
      {"Hair", {0.23f, 0.15f, 0.09f, 1.0f}, 0.7f},
      {"Eyes", {0.12f, 0.20f, 0.30f, 1.0f}, 0.2f},
  }};
  return materials;
}

std::vector<BodyPrimitive> build_body() {
  Builder b;
  add_torso(b);
  add_head(b);
  for (const auto& [side, sx] : {std::pair<std::string, float>{"Left", 1.0f}, {"Right", -1.0f}}) {
    add_arm(b, side, sx);
    add_leg(b, side, sx);
  }
  const std::vector<glm::vec3> normals = vertex_normals(b);

  // Split by material; a vertex used by two materials is copied with the same normal, so the
  // shading has no seam at a sleeve or the belt line.
  std::vector<BodyPrimitive> prims;
  for (int m = 0; m < kMaterialCount; ++m) {
    BodyPrimitive prim;
    prim.material = m;
    std::vector<int64_t> remap(b.positions.size(), -1);
    for (size_t t = 0; t < b.triangles.size(); ++t) {
      if (b.materials[t] != m) continue;
      for (uint32_t v : b.triangles[t]) {
        if (remap[v] < 0) {
          remap[v] = static_cast<int64_t>(prim.positions.size());
          const glm::vec3 p = b.positions[v];
          prim.positions.push_back({quantise(p.x, 1e-5f), quantise(p.y, 1e-5f), quantise(p.z, 1e-5f)});
          const glm::vec3 n = normals[v];
          prim.normals.push_back(glm::normalize(glm::vec3(quantise(n.x, 1e-4f), quantise(n.y, 1e-4f), quantise(n.z, 1e-4f))));
          glm::u16vec4 joints;
          glm::vec4 weights;
          finish_weights(b.influences[v], joints, weights);
          prim.joints.push_back(joints);
          prim.weights.push_back(weights);
        }
        prim.indices.push_back(static_cast<uint32_t>(remap[v]));
      }
    }
    if (!prim.indices.empty()) prims.push_back(std::move(prim));
  }
  return prims;
}

}  // namespace dx::trainer
