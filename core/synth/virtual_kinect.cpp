// The virtual Kinect's renderer. Three passes over the pixel grid, each parallel over rows and
// free of shared random state (every pixel draws from a counter RNG keyed by seed, scan index,
// pixel index and pass), so the output does not depend on thread count or scheduling:
//   1. colour: a ray through each pixel centre, shaded texture colour plus colour noise;
//   2. depth: near object edges a ray through a laterally jittered position (ragged edges, after
//      Nguyen et al. 2012), the surface point, incidence angles, and the projector-visibility
//      test (a shadow ray to the projector, 7.5 cm along +x: the Kinect's shadow bands);
//   3. the sensor: border, range, shadow, grazing-angle, material and depth-edge dropout, axial
//      noise (white plus a spatially correlated share) after Nguyen et al. 2012, 1/8-px
//      disparity quantisation, millimetre output, ground truth.
// Rays are only tested against the primitives whose bounding box projects onto the pixel's
// 16x16 tile (one tile grid for the sensor, one for the projector), which keeps a 640x480 scan
// of a tabletop scene at about 750 M instructions (~55 ms on two idle cores).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>

#include "core/synth/random.h"
#include "core/synth/scene_description.h"
#include "core/synth/virtual_kinect.h"

namespace rasor::synth {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kDeg = kDegToRadF;

// Random stream ids (the last hashKey argument), one per use, so streams never overlap.
enum Stream : std::uint64_t { kJitter = 1, kCast = 2, kSensor = 3, kField = 4, kColour = 5 };

struct Cast {
  int prim = -1;
  LocalHit hit;
};

/// Candidate primitives per 16x16-pixel tile of a pinhole view (the sensor, or the projector
/// seen as a camera), so a ray only tests the few primitives whose bounding box can project
/// onto its tile. Unbounded primitives and those reaching behind the view are in every tile.
class TileGrid {
 public:
  static constexpr int kTile = 16;

  /// `margin` px extends each primitive's footprint (lateral jitter); `pad` px extends the grid
  /// beyond the image (the projector sees points the camera sees, a little shifted).
  TileGrid(const SceneDescription& d, const Eigen::Vector3f& eye, const Eigen::Matrix3f& R, float margin, int pad) {
    const SensorModel& s = d.sensor;
    x0_ = -pad;
    y0_ = -pad;
    nx_ = (s.width + 2 * pad + kTile - 1) / kTile;
    ny_ = (s.height + 2 * pad + kTile - 1) / kTile;
    lists_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), {});
    for (int i = 0; i < static_cast<int>(d.primitives.size()); ++i) {
      const Primitive& p = d.primitives[static_cast<std::size_t>(i)];
      int tx0 = 0, ty0 = 0, tx1 = nx_ - 1, ty1 = ny_ - 1;
      if (p.bounded) {
        // Project the corners of the oriented bounding box: when all are in front of the view,
        // the image bounding box of the projected corners contains the primitive's image.
        float umin = 1e30f, umax = -1e30f, vmin = 1e30f, vmax = -1e30f, zmin = 1e30f, zmax = -1e30f;
        for (const Eigen::Vector3f& w : p.corners()) {
          const Eigen::Vector3f q = R.transpose() * (w - eye);
          zmin = std::min(zmin, q.z()), zmax = std::max(zmax, q.z());
          if (q.z() <= 1e-3f) continue;
          const float u = s.fx * q.x() / q.z() + s.cx, v = s.fy * q.y() / q.z() + s.cy;
          umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
        }
        if (zmax <= 0.f) continue;  // entirely behind the view
        if (zmin > 1e-3f) {
          tx0 = tileIndex(umin - margin, x0_), tx1 = tileIndex(umax + margin, x0_);
          ty0 = tileIndex(vmin - margin, y0_), ty1 = tileIndex(vmax + margin, y0_);
          if (tx1 < 0 || ty1 < 0 || tx0 >= nx_ || ty0 >= ny_) continue;  // never visible here
          tx0 = std::max(tx0, 0), ty0 = std::max(ty0, 0), tx1 = std::min(tx1, nx_ - 1), ty1 = std::min(ty1, ny_ - 1);
        }
      }
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) lists_[static_cast<std::size_t>(ty * nx_ + tx)].push_back(i);
    }
    all_.resize(d.primitives.size());
    for (std::size_t i = 0; i < all_.size(); ++i) all_[i] = static_cast<int>(i);
  }

  /// Candidates for image position (u, v) px; every primitive when outside the grid.
  const std::vector<int>& at(float u, float v) const {
    if (!std::isfinite(u) || !std::isfinite(v) || std::fabs(u) > 1e6f || std::fabs(v) > 1e6f) return all_;
    const int tx = tileIndex(u, x0_), ty = tileIndex(v, y0_);
    if (tx < 0 || ty < 0 || tx >= nx_ || ty >= ny_) return all_;
    return lists_[static_cast<std::size_t>(ty * nx_ + tx)];
  }

 private:
  static int tileIndex(float px, int origin) {
    return static_cast<int>(std::floor((std::clamp(px, -1e6f, 1e6f) - static_cast<float>(origin)) / static_cast<float>(kTile)));
  }
  int x0_ = 0, y0_ = 0, nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> lists_;
  std::vector<int> all_;
};

/// Nearest candidate primitive along o + t d, t in (tmin, tmax).
inline Cast castRay(const SceneDescription& d, const std::vector<int>& cand, const Eigen::Vector3f& o, const Eigen::Vector3f& dir,
                    float tmin, float tmax) {
  Cast c;
  c.hit.t = tmax;
  for (const int i : cand) {
    const Primitive& p = d.primitives[static_cast<std::size_t>(i)];
    if (!p.mayHit(o, dir)) continue;
    LocalHit h;
    if (p.intersect(o, dir, tmin, c.hit.t, h)) {
      c.hit = h;
      c.prim = i;
    }
  }
  return c;
}

/// True when a candidate other than `skip` crosses the segment o + t d, t in (tmin, tmax).
inline bool occluded(const SceneDescription& d, const std::vector<int>& cand, const Eigen::Vector3f& o, const Eigen::Vector3f& dir,
                     float tmin, float tmax, int skip) {
  for (const int i : cand) {
    if (i == skip) continue;
    const Primitive& p = d.primitives[static_cast<std::size_t>(i)];
    if (!p.mayHit(o, dir)) continue;
    LocalHit h;
    if (p.intersect(o, dir, tmin, tmax, h)) return true;
  }
  return false;
}

/// Per-pixel state between the passes.
struct PixelSample {
  float z = kNaN;              ///< true depth along the sensor's z (m); NaN when no surface
                               ///< (pass 1: of the centre hit; pass 2: of the depth sample)
  float cos_theta = 1.f;       ///< cosine of the incidence angle (pass 1: centre ray; 2: depth)
  float cos_theta_proj = 1.f;  ///< cosine of the projector ray's incidence angle
  Eigen::Vector3f normal{0, 0, 0};  ///< world normal of the centre hit, facing the sensor (pass 1)
  std::int16_t centre_prim = -1;  ///< primitive seen through the pixel centre (pass 1)
  std::int16_t prim = -1;      ///< primitive that gives the depth (pass 2)
  std::int8_t face = 0;        ///< its face (selects the material); pass 1: the centre hit's
  bool shadow = false;         ///< the projector cannot see the surface point
};

/// Round half up for non-negative values (std::round is a library call, this is one instruction).
inline float roundPositive(float x) { return static_cast<float>(static_cast<int>(x + 0.5f)); }

Rgb shade(const SceneDescription& d, const Primitive& p, const LocalHit& h, const Eigen::Vector3f& view_dir) {
  const Material& m = d.materials[static_cast<std::size_t>(p.material[static_cast<std::size_t>(h.face)])];
  const Eigen::Vector2f uv = p.surfaceCoords(h.face, h.point);
  const Rgb albedo = m.texture.eval(uv.x(), uv.y());
  const Eigen::Vector3f n = p.rotation * h.normal;
  const Eigen::Vector3f& l = d.lighting.direction;
  const float diffuse = std::max(0.f, n.dot(l));
  Rgb c = albedo * (d.lighting.ambient + d.lighting.diffuse * diffuse);
  if (m.specular > 0.f) {
    const Eigen::Vector3f half = (l - view_dir).normalized();
    const float s = std::pow(std::max(0.f, n.dot(half)), 24.f);
    c += Rgb::Constant(255.f * m.specular * s);
  }
  return c.cwiseMax(0.f).cwiseMin(255.f);
}

/// Per-pixel key of a per-scan stream: one mix instead of a full hashKey per pixel.
inline std::uint64_t pixelKey(std::uint64_t stream_key, std::size_t idx) {
  return mix64(stream_key ^ (static_cast<std::uint64_t>(idx) * 0xd1b54a32d192ed03ull));
}

/// acos on [0, 1] to 7e-5 rad (Abramowitz & Stegun 4.4.45), without the libm call.
inline float fastAcos(float x) {
  x = std::clamp(x, 0.f, 1.f);
  return std::sqrt(1.f - x) * (1.5707288f + x * (-0.2121144f + x * (0.0742610f - 0.0187293f * x)));
}

inline float smoothWeight(float t) { return t * t * (3.f - 2.f * t); }

}  // namespace

Scan renderScan(const SceneDescription& d, int scan_index, std::uint32_t seed) {
  const SensorModel& s = d.sensor;
  const int W = s.width, H = s.height;
  const auto scan_key = static_cast<std::uint64_t>(static_cast<std::uint32_t>(scan_index));

  // Per-scan sensor jitter: a small rotation (sensor frame) and translation of the nominal pose.
  CounterRng jr(hashKey(seed, scan_key, 0, kJitter));
  const Eigen::Vector3f dt(jr.gaussian(), jr.gaussian(), jr.gaussian());
  const Eigen::Vector3f dw(jr.gaussian(), jr.gaussian(), jr.gaussian());
  const Eigen::Vector3f rotvec = dw * (s.jitter_rotation_deg * kDeg);
  Eigen::Matrix3f R = d.camera.rotation;
  if (rotvec.norm() > 0.f) R = R * Eigen::AngleAxisf(rotvec.norm(), rotvec.normalized()).toRotationMatrix();
  const Eigen::Vector3f C = d.camera.position + d.camera.rotation * (dt * s.jitter_translation);
  const Eigen::Vector3f projector = C + R * Eigen::Vector3f(s.baseline, 0, 0);

  const std::size_t npix = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  // Lateral jitter is clamped to kMaxJitter px, so the camera tiles only need that margin.
  constexpr float kMaxJitter = 3.f;
  const TileGrid camera_tiles(d, C, R, kMaxJitter + 1.f, 0);
  const TileGrid projector_tiles(d, projector, R, 1.f, 8 * TileGrid::kTile);
  const float inf = std::numeric_limits<float>::infinity();
  const std::uint64_t key_colour = hashKey(seed, scan_key, 0, kColour), key_cast = hashKey(seed, scan_key, 0, kCast),
                      key_sensor = hashKey(seed, scan_key, 0, kSensor);
  auto pixelRay = [&](float u, float v) { return Eigen::Vector3f(R * Eigen::Vector3f((u - s.cx) / s.fx, (v - s.cy) / s.fy, 1.f)); };

  Scan scan;
  scan.cloud->width = static_cast<std::uint32_t>(W);
  scan.cloud->height = static_cast<std::uint32_t>(H);
  scan.cloud->is_dense = false;
  scan.cloud->points.resize(npix);
  scan.gt_labels.assign(npix, 0u);
  // Constructed by pass 1's threads, each on its own rows: a serial value-initialisation of these
  // 10 MB (and its page faults) was a tenth of a scan's time.
  static_assert(std::is_trivially_destructible_v<PixelSample>);
  const std::unique_ptr<PixelSample[], void (*)(PixelSample*)> storage(
      static_cast<PixelSample*>(::operator new[](npix * sizeof(PixelSample), std::align_val_t(alignof(PixelSample)))),
      [](PixelSample* p) { ::operator delete[](p, std::align_val_t(alignof(PixelSample))); });
  PixelSample* const px = storage.get();

  // ---- pass 1: colour rays through the pixel centres ----
  // Camera rays have sensor-frame z = 1, so the ray parameter t is the depth z.
#pragma omp parallel for schedule(dynamic, 8)
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
      const Eigen::Vector3f dir = pixelRay(static_cast<float>(u), static_cast<float>(v));
      const Cast c = castRay(d, camera_tiles.at(static_cast<float>(u), static_cast<float>(v)), C, dir, 1e-4f, inf);
      Rgb colour = d.background;
      PixelSample& cs = *new (&px[idx]) PixelSample();
      if (c.prim >= 0) {
        const Primitive& p = d.primitives[static_cast<std::size_t>(c.prim)];
        const Eigen::Vector3f view = dir.normalized();
        colour = shade(d, p, c.hit, view);
        cs.centre_prim = static_cast<std::int16_t>(c.prim);
        cs.z = c.hit.t;
        cs.face = static_cast<std::int8_t>(c.hit.face);
        cs.normal = p.rotation * c.hit.normal;
        if (cs.normal.dot(view) > 0.f) cs.normal = -cs.normal;  // two-sided planes seen from behind
        cs.cos_theta = -cs.normal.dot(view);
      }
      // Colour: every pixel has one, even without depth (as the Kinect's RGB camera).
      CounterRng rng(pixelKey(key_colour, idx));
      PointT& pt = (*scan.cloud)[idx];
      std::uint8_t rgb[3];
      for (int k = 0; k < 3; ++k)
        rgb[k] = static_cast<std::uint8_t>(roundPositive(std::clamp(colour[k] + s.colour_noise * rng.approxGaussian(), 0.f, 255.f)));
      pt.r = rgb[0];
      pt.g = rgb[1];
      pt.b = rgb[2];
      pt.a = 255;
    }
  }

  // ---- pass 2: depth rays and projector visibility ----
#pragma omp parallel for schedule(dynamic, 8)
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
      PixelSample& ps = px[idx];
      const int centre_prim = ps.centre_prim;
      // Lateral noise: the depth sample position wobbles by a fraction of a pixel. It only
      // matters where a different surface lies within reach, so the ray is re-cast only there.
      bool near_edge = false;
      const int reach = static_cast<int>(kMaxJitter);
      if (u >= reach && v >= reach && u < W - reach && v < H - reach) {
        const PixelSample* c = &ps;
        for (int k = 1; k <= reach && !near_edge; ++k)
          near_edge = c[-k].centre_prim != centre_prim || c[k].centre_prim != centre_prim ||
                      c[-k * W].centre_prim != centre_prim || c[k * W].centre_prim != centre_prim;
      } else {
        for (int k = 1; k <= reach && !near_edge; ++k) {
          const auto other = [&](int x, int y) {
            return x >= 0 && y >= 0 && x < W && y < H &&
                   px[static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x)].centre_prim != centre_prim;
          };
          near_edge = other(u - k, v) || other(u + k, v) || other(u, v - k) || other(u, v + k);
        }
      }
      int prim = centre_prim;
      float t = ps.z;
      int face = ps.face;
      Eigen::Vector3f n = ps.normal;
      Eigen::Vector3f dir = pixelRay(static_cast<float>(u), static_cast<float>(v));
      if (near_edge) {
        // Each pixel has its own stream, so drawing only here keeps every other pixel unchanged.
        CounterRng rng(pixelKey(key_cast, idx));
        const float sl = lateralNoiseSigmaPx(s, centre_prim >= 0 ? fastAcos(ps.cos_theta) : 0.f);
        const float fu = static_cast<float>(u) + std::clamp(sl * rng.approxGaussian(), -kMaxJitter, kMaxJitter);
        const float fv = static_cast<float>(v) + std::clamp(sl * rng.approxGaussian(), -kMaxJitter, kMaxJitter);
        const Cast c = castRay(d, camera_tiles.at(static_cast<float>(u), static_cast<float>(v)), C, pixelRay(fu, fv), 1e-4f, inf);
        if (c.prim != centre_prim) {
          prim = c.prim;
          if (prim >= 0) {
            // Take the depth of the jittered ray's surface along the pixel-centre ray when that
            // ray meets it too (the cloud's x, y come from the pixel grid), else the jittered point.
            const Primitive& p = d.primitives[static_cast<std::size_t>(prim)];
            LocalHit hit;
            if (!p.intersect(C, dir, 1e-4f, inf, hit)) {
              hit = c.hit;
              dir = pixelRay(fu, fv);
            }
            t = hit.t;
            face = hit.face;
            n = p.rotation * hit.normal;
          }
        }
      }
      if (prim < 0) {
        ps.z = kNaN;
        continue;
      }
      const Eigen::Vector3f X = C + t * dir;
      const Eigen::Vector3f to_eye = (C - X).normalized();
      if (n.dot(to_eye) < 0.f) n = -n;  // two-sided planes seen from behind
      PixelSample& ds = ps;
      ds.z = t;
      ds.prim = static_cast<std::int16_t>(prim);
      ds.face = static_cast<std::int8_t>(face);
      ds.cos_theta = n.dot(to_eye);

      // Projector visibility: the surface must face the projector and nothing may be in between.
      const Eigen::Vector3f to_proj = projector - X;
      const float facing = n.dot(to_proj);
      if (facing <= 0.f) {
        ds.shadow = true;
        continue;
      }
      ds.cos_theta_proj = facing / to_proj.norm();
      // Segment X -> projector, parameter in (0, 1); the own primitive is convex and faces the
      // projector, so it cannot occlude itself.
      const Eigen::Vector3f q = R.transpose() * (X - projector);
      const float qz = q.z() > 1e-6f ? q.z() : kNaN;  // NaN: test every primitive
      const std::vector<int>& pc = projector_tiles.at(s.fx * q.x() / qz + s.cx, s.fy * q.y() / qz + s.cy);
      ds.shadow = occluded(d, pc, X, to_proj, 1e-6f, 1.f - 1e-6f, prim);
    }
  }

  // Spatially correlated noise field: unit Gaussians on a coarse grid, smoothly interpolated.
  const float L = s.correlation_px;
  const int gw = static_cast<int>(std::ceil(static_cast<float>(W) / L)) + 2;
  const int gh = static_cast<int>(std::ceil(static_cast<float>(H) / L)) + 2;
  std::vector<float> grid(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = CounterRng(hashKey(seed, scan_key, i, kField)).gaussian();
  const float white_share = std::sqrt(1.f - s.correlated_fraction), corr_share = std::sqrt(s.correlated_fraction);
  const float cos_graze = std::cos(s.grazing_start_deg * kDeg);

  // ---- pass 3: the sensor ----
#pragma omp parallel for schedule(static)
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t idx = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
      const PixelSample& sm = px[idx];
      PointT& pt = (*scan.cloud)[idx];
      pt.x = pt.y = pt.z = kNaN;
      bool valid = sm.prim >= 0 && !sm.shadow && u >= s.border[0] && v >= s.border[1] && u < W - s.border[2] &&
                   v < H - s.border[3] && sm.z >= s.min_range && sm.z <= s.max_range;
      if (!valid) continue;
      CounterRng rng(pixelKey(key_sensor, idx));
      const float r_graze = rng.uniform(), r_mat = rng.uniform(), r_edge = rng.uniform();
      const float n_white = rng.gaussian();
      const float cos_min = std::min(sm.cos_theta, sm.cos_theta_proj);
      const float pg = cos_min < cos_graze ? grazingDropoutProbability(s, fastAcos(cos_min)) : 0.f;
      const Primitive& p = d.primitives[static_cast<std::size_t>(sm.prim)];
      const float md = d.materials[static_cast<std::size_t>(p.material[static_cast<std::size_t>(sm.face)])].dropout;
      if (r_graze < pg || r_mat < md) continue;
      if (s.edge_dropout > 0.f && r_edge < s.edge_dropout) {
        // Far side of a depth edge: the correlation window straddles the edge and fails.
        const float jump = std::max(s.edge_jump, 0.02f * sm.z);
        bool edge = false;
        for (const auto& [dx, dy] : {std::pair{-1, 0}, std::pair{1, 0}, std::pair{0, -1}, std::pair{0, 1}, std::pair{-2, 0}, std::pair{2, 0}}) {
          const int x = u + dx, y = v + dy;
          if (x < 0 || y < 0 || x >= W || y >= H) continue;
          const float zn = px[static_cast<std::size_t>(y) * static_cast<std::size_t>(W) + static_cast<std::size_t>(x)].z;
          edge = edge || (std::isfinite(zn) && zn < sm.z - jump);
        }
        if (edge) continue;
      }
      // Correlated share: smooth field value at this pixel, normalised to unit variance.
      const float gx = static_cast<float>(u) / L, gy = static_cast<float>(v) / L;
      const int ix = static_cast<int>(gx), iy = static_cast<int>(gy);  // gx, gy >= 0: truncation is floor
      const float tx = smoothWeight(gx - static_cast<float>(ix)), ty = smoothWeight(gy - static_cast<float>(iy));
      const float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
      const auto g = [&](int x, int y) { return grid[static_cast<std::size_t>(y) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(x)]; };
      const float field = (w00 * g(ix, iy) + w10 * g(ix + 1, iy) + w01 * g(ix, iy + 1) + w11 * g(ix + 1, iy + 1)) /
                          std::sqrt(w00 * w00 + w10 * w10 + w01 * w01 + w11 * w11);
      const float sigma = preQuantisationSigma(s, sm.z, fastAcos(sm.cos_theta));
      const float z = quantiseDepth(s, sm.z + sigma * (white_share * n_white + corr_share * field));
      pt.z = z;
      pt.x = (static_cast<float>(u) - s.cx) * z / s.fx;
      pt.y = (static_cast<float>(v) - s.cy) * z / s.fy;
      scan.gt_labels[idx] = p.label;
    }
  }

  scan.up = (R.transpose() * d.camera.world_up).normalized();
  scan.up_known = true;
  for (std::size_t k = 0; k < d.objects.size(); ++k) scan.object_names[static_cast<std::uint32_t>(k + 1)] = d.objects[k].name;
  return scan;
}

}  // namespace rasor::synth
