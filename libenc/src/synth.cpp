// Synthetic performer: a signed field (negative inside) built as the smooth union of capsules and
// ellipsoids posed by a looping walk/dance cycle, polygonized by marching tetrahedra on a grid that
// is jittered per frame. Marching tetrahedra on the Freudenthal (6 tetrahedra per cube) subdivision
// yields the level set of a piecewise-linear field; with no sample exactly on the level it is a
// closed 2-manifold. The part sizes keep every tube thicker and every gap wider than a grid cell
// diagonal at the supported resolutions, so the sampled topology equals the designed one.
#include "synth.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace giv::enc {
namespace {

using Vec = Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight = 1.85;    // grid cell size = kHeight / resolution
constexpr double kBlend = 0.03;     // smooth-union radius of body joints
constexpr double kRingR = 0.13;     // ring: radius of the tube's centre line
constexpr double kRingTube = 0.04;  // ring: tube radius

uint64_t splitmix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1), identical on every platform (no std distributions).
double uniform(uint64_t* state) {
  return double(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

// Polynomial smooth minimum (blends within distance k).
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

struct Capsule {
  Vec a, b;
  double r;
};
struct Ellipsoid {
  Vec c, radii;
};
struct Torus {
  Vec c, axis;  // axis: unit normal of the ring's plane
  double big_r, small_r;
};

double capsule_dist(const Capsule& s, const Vec& p) {
  const Vec ab = s.b - s.a, ap = p - s.a;
  const double t = std::clamp(ap.dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (ap - t * ab).norm() - s.r;
}

// Scaled-sphere approximation: exact sign, distance-like near the surface.
double ellipsoid_dist(const Ellipsoid& e, const Vec& p) {
  const Vec q = (p - e.c).cwiseQuotient(e.radii);
  return (q.norm() - 1.0) * e.radii.minCoeff();
}

double torus_dist(const Torus& t, const Vec& p) {
  const Vec q = p - t.c;
  const double h = q.dot(t.axis);
  const double radial = (q - h * t.axis).norm() - t.big_r;
  return std::sqrt(radial * radial + h * h) - t.small_r;
}

Vec rot_x(const Vec& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return Vec(v.x(), c * v.y() - s * v.z(), s * v.y() + c * v.z());
}
Vec rot_z(const Vec& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return Vec(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
}

// The posed performer of one frame: primitives in the body frame, turned by a yaw.
struct Pose {
  std::vector<Capsule> capsules;
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Torus> rings;
  std::vector<Vec> hands;  // hand sphere centres (one per arm); rings hang from the first ones
  double hand_r = 0.047;
  double cos_yaw = 1, sin_yaw = 0;  // slow turn of the whole performer about the vertical
  Vec lo, hi;                       // world bounds of the surface

  Vec to_world(const Vec& q) const {
    return Vec(cos_yaw * q.x() + sin_yaw * q.z(), q.y(), -sin_yaw * q.x() + cos_yaw * q.z());
  }
  double field(const Vec& world) const {
    const Vec p(cos_yaw * world.x() - sin_yaw * world.z(), world.y(),
                sin_yaw * world.x() + cos_yaw * world.z());
    double d = 1e9;
    for (const Capsule& c : capsules) d = smin(d, capsule_dist(c, p), kBlend);
    for (const Ellipsoid& e : ellipsoids) d = smin(d, ellipsoid_dist(e, p), kBlend);
    for (const Vec& h : hands) d = smin(d, (p - h).norm() - hand_r, kBlend);
    // The ring joins the body only through the hand that grips it: a sharp union keeps the blend
    // from reaching the forearm.
    for (const Torus& t : rings) d = std::min(d, torus_dist(t, p));
    return d;
  }
};

Pose make_pose(const SynthOptions& o, int frame) {
  uint64_t rng = o.seed * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull;
  const double phase0 = 2 * kPi * uniform(&rng);   // start of the step cycle
  const double turn0 = 2 * kPi * uniform(&rng);    // start of the slow turn
  const double style = 0.8 + 0.4 * uniform(&rng);  // amplitude of the moves
  const int n = std::max(o.frames, 1);
  const int cycles = std::max(1, int(std::lround(n / (1.2 * o.fps))));  // ~1.2 s per step cycle
  const double u = double(frame) / n;                                   // loops at u = 1
  const double ph = phase0 + 2 * kPi * cycles * u;
  const double yaw = 0.45 * std::sin(turn0 + 2 * kPi * u);

  Pose pose;
  std::vector<Capsule>& caps = pose.capsules;
  std::vector<Ellipsoid>& ells = pose.ellipsoids;
  const Vec pelvis(0.03 * std::sin(ph), 0.98 + 0.025 * std::cos(2 * ph), 0.0);
  const double lean = 0.06 * std::sin(2 * ph + 0.5) * style;
  auto up = [&](double dy, double dx = 0, double dz = 0) {  // point on the leaning trunk
    Vec p = pelvis;
    p.x() += dx;
    p.y() += dy * std::cos(lean);
    p.z() += dz + dy * std::sin(lean);
    return p;
  };
  ells.push_back({up(0.02), Vec(0.15, 0.12, 0.10)});   // hips
  ells.push_back({up(0.25), Vec(0.155, 0.28, 0.10)});  // belly and back
  ells.push_back({up(0.40), Vec(0.19, 0.13, 0.11)});   // chest and shoulders
  caps.push_back({up(0.48), up(0.64), 0.055});         // neck
  ells.push_back({up(0.74, 0, 0.01 + 0.02 * std::sin(ph)), Vec(0.085, 0.11, 0.095)});  // head
  ells.push_back({up(0.72, 0, 0.085), Vec(0.025, 0.03, 0.03)});                        // nose

  for (int side = -1; side <= 1; side += 2) {  // side -1: right, +1: left
    const int arm_index = side < 0 ? 0 : 1;
    const bool ring = arm_index < o.genus;
    // Arms swing opposite to each other; an arm holding a ring is raised away from the body.
    const double swing = (ring ? 0.18 : 0.45 * style) * std::sin(ph + (side < 0 ? 0.0 : kPi));
    const double abduct = ring ? 0.55 : 0.40 + 0.06 * std::sin(2 * ph);
    const double bend = ring ? 0.15 : 0.35 + 0.25 * (0.5 + 0.5 * std::sin(ph + 1.0 + side));
    const Vec shoulder = up(0.46, side * 0.20);
    const Vec d1 = rot_x(rot_z(Vec(0, -1, 0), side * abduct), -swing);
    const Vec d2 = rot_x(rot_z(Vec(0, -1, 0), side * abduct), -swing - bend);
    const Vec elbow = shoulder + 0.28 * d1, wrist = elbow + 0.25 * d2;
    caps.push_back({shoulder, elbow, 0.052});
    caps.push_back({elbow, wrist, 0.043});
    const Vec hand = wrist + 0.045 * d2;
    pose.hands.push_back(hand);
    if (ring) {
      // Hangs from the hand in the body's sagittal plane, gripped at its top.
      pose.rings.push_back({hand - Vec(0, kRingR, 0), Vec(1, 0, 0), kRingR, kRingTube});
    }

    // Legs: opposite swing, knee bends on the back swing; slight splay keeps them apart.
    const double leg_ph = ph + (side < 0 ? kPi : 0.0);
    const double thigh_swing = 0.38 * style * std::sin(leg_ph);
    const double knee = 0.55 * style * std::max(0.0, std::sin(leg_ph - 1.2));
    const Vec hip = pelvis + Vec(side * 0.10, -0.05, 0);
    const Vec t1 = rot_x(rot_z(Vec(0, -1, 0), side * 0.06), -thigh_swing);
    const Vec t2 = rot_x(rot_z(Vec(0, -1, 0), side * 0.04), -thigh_swing + knee);
    const Vec knee_p = hip + 0.43 * t1, ankle = knee_p + 0.42 * t2;
    caps.push_back({hip, knee_p, 0.068});
    caps.push_back({knee_p, ankle, 0.05});
    ells.push_back({ankle + Vec(0, -0.03, 0.05), Vec(0.045, 0.035, 0.11)});  // foot
  }

  // Body-frame bounds of the surface; the slow turn about the vertical is applied in field().
  Vec lo = Vec::Constant(1e9), hi = Vec::Constant(-1e9);
  auto grow = [&](const Vec& c, const Vec& r) {
    lo = lo.cwiseMin(c - r);
    hi = hi.cwiseMax(c + r);
  };
  for (const Capsule& c : caps) grow(c.a, Vec::Constant(c.r)), grow(c.b, Vec::Constant(c.r));
  for (const Ellipsoid& e : ells) grow(e.c, e.radii);
  for (const Vec& h : pose.hands) grow(h, Vec::Constant(pose.hand_r));
  for (const Torus& t : pose.rings) grow(t.c, Vec::Constant(t.big_r + t.small_r));
  pose.cos_yaw = std::cos(yaw);
  pose.sin_yaw = std::sin(yaw);
  pose.lo = Vec::Constant(1e9);
  pose.hi = Vec::Constant(-1e9);
  for (int c = 0; c < 8; ++c) {
    const Vec corner(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
    const Vec w = pose.to_world(corner);
    pose.lo = pose.lo.cwiseMin(w);
    pose.hi = pose.hi.cwiseMax(w);
  }
  return pose;
}

// Marching tetrahedra over the Freudenthal subdivision of a regular grid.
TriMesh polygonize(const Pose& pose, const Vec& origin, double h, int nx, int ny, int nz) {
  const size_t sx = size_t(nx), sxy = size_t(nx) * size_t(ny);
  std::vector<double> f(sxy * size_t(nz));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double v = pose.field(origin + h * Vec(i, j, k));
        if (v == 0.0) v = 1e-12;  // no sample exactly on the level: the level set stays a manifold
        f[i + j * sx + k * sxy] = v;
      }
  auto pos = [&](size_t id) {
    const size_t k = id / sxy, j = (id % sxy) / sx, i = id % sx;
    return Vec(origin + h * Vec(double(i), double(j), double(k)));
  };

  TriMesh mesh;
  std::unordered_map<uint64_t, int> edge_vertex;
  edge_vertex.reserve(1 << 16);
  auto vertex_on = [&](size_t a, size_t b) {  // a inside, b outside
    const uint64_t key = std::min(a, b) * 0x100000000ull + std::max(a, b);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    // Keep vertices off the grid points: avoids zero-area triangles.
    const double t = std::clamp(f[a] / (f[a] - f[b]), 0.02, 0.98);
    const int id = int(mesh.V.size());
    mesh.V.push_back(pos(a) + t * (pos(b) - pos(a)));
    edge_vertex.emplace(key, id);
    return id;
  };
  auto emit = [&](int a, int b, int c, const Vec& outward) {
    const Vec n = (mesh.V[b] - mesh.V[a]).cross(mesh.V[c] - mesh.V[a]);
    if (n.dot(outward) >= 0)
      mesh.F.push_back({a, b, c});
    else
      mesh.F.push_back({a, c, b});
  };

  const size_t step[3] = {1, sx, sxy};
  static const int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const size_t base = i + j * sx + k * sxy;
        // Skip cubes entirely inside or outside (the common case).
        bool any_in = false, any_out = false;
        for (int c = 0; c < 8; ++c) {
          const size_t id =
              base + (c & 1 ? step[0] : 0) + (c & 2 ? step[1] : 0) + (c & 4 ? step[2] : 0);
          (f[id] < 0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out) continue;
        for (const auto& perm : kPerm) {
          size_t t[4];
          t[0] = base;
          t[1] = t[0] + step[perm[0]];
          t[2] = t[1] + step[perm[1]];
          t[3] = t[2] + step[perm[2]];
          int in[4], out[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) (f[t[q]] < 0 ? in[ni++] : out[no++]) = q;
          if (ni == 0 || no == 0) continue;
          const Vec outward = pos(t[out[0]]) - pos(t[in[0]]);
          if (ni == 1 || no == 1) {
            const bool lone_in = ni == 1;
            const size_t apex = t[lone_in ? in[0] : out[0]];
            int v[3], m = 0;
            for (int q = 0; q < 4; ++q) {
              if (t[q] == apex) continue;
              v[m++] = lone_in ? vertex_on(apex, t[q]) : vertex_on(t[q], apex);
            }
            emit(v[0], v[1], v[2], outward);
          } else {
            const size_t a = t[in[0]], b = t[in[1]], c = t[out[0]], d = t[out[1]];
            const int ac = vertex_on(a, c), ad = vertex_on(a, d), bd = vertex_on(b, d),
                      bc = vertex_on(b, c);
            // Quad ac-ad-bd-bc: split along its shorter diagonal.
            if ((mesh.V[ac] - mesh.V[bd]).squaredNorm() <=
                (mesh.V[ad] - mesh.V[bc]).squaredNorm()) {
              emit(ac, ad, bd, outward);
              emit(ac, bd, bc, outward);
            } else {
              emit(ad, bd, bc, outward);
              emit(ad, bc, ac, outward);
            }
          }
        }
      }
  return mesh;
}

}  // namespace

const char* synth_options_error(const SynthOptions& o) {
  if (o.frames < 1 || o.frames > 1000000) return "frames must be in 1..1000000";
  if (o.genus < 0 || o.genus > 2) return "genus must be 0, 1 or 2";
  if (o.resolution < 48 || o.resolution > 1024) return "resolution must be in 48..1024";
  if (!(o.fps > 0 && o.fps < 1000)) return "fps must be in (0, 1000)";
  return nullptr;
}

TriMesh synth_frame(const SynthOptions& options, int frame) {
  if (synth_options_error(options) != nullptr) return TriMesh();
  const Pose pose = make_pose(options, frame);
  // Per-frame grid: own cell size (+-2%) and own offset, as independent reconstructions would have.
  uint64_t rng = (options.seed ^ 0x5851F42D4C957F2Dull) + uint64_t(frame) * 0x9E3779B97F4A7C15ull;
  splitmix64(&rng);
  const double h = kHeight / options.resolution * (0.98 + 0.04 * uniform(&rng));
  const Vec jitter(uniform(&rng), uniform(&rng), uniform(&rng));
  const Vec origin = pose.lo - Vec::Constant(2 * h) - h * jitter;
  const Vec span = pose.hi - origin + Vec::Constant(2 * h);
  const int nx = int(std::ceil(span.x() / h)) + 1, ny = int(std::ceil(span.y() / h)) + 1,
            nz = int(std::ceil(span.z() / h)) + 1;
  return polygonize(pose, origin, h, nx, ny, nz);
}

}  // namespace giv::enc
