// Embree 3 as a peer, two ways: one box per occupied voxel as user geometry (our own slab test
// in the callbacks), and the boundary faces of the occupied set, merged into rectangles, as a
// triangle mesh. rtcIntersect1 gives the first hit, rtcOccluded1 the any-hit query; for the boxes
// an intersect callback that counts and never shortens the ray gives the traversal count.
#include "raycast_peers.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_set>

namespace bench {

namespace {

std::atomic<long long> g_embreeBytes{0};

bool monitor(void*, ssize_t bytes, bool) {
  g_embreeBytes += bytes;
  return true;
}

struct Device {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Device() {
    device = rtcNewDevice("threads=1");
    if (!device) {
      throw std::runtime_error("embree: cannot create a device");
    }
    rtcSetDeviceMemoryMonitorFunction(device, monitor, nullptr);
    scene = rtcNewScene(device);
  }
  ~Device() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
};

RTCRay makeRay(const PeerRay& r) {
  RTCRay ray{};
  ray.org_x = static_cast<float>(r.origin.x());
  ray.org_y = static_cast<float>(r.origin.y());
  ray.org_z = static_cast<float>(r.origin.z());
  ray.dir_x = static_cast<float>(r.direction.x());
  ray.dir_y = static_cast<float>(r.direction.y());
  ray.dir_z = static_cast<float>(r.direction.z());
  ray.tnear = 0.0F;
  ray.tfar = static_cast<float>(r.maxRangeM);
  ray.mask = 0xFFFFFFFFU;
  return ray;
}

// The nearest hit of a ray in a committed scene (geomID RTC_INVALID_GEOMETRY_ID when none).
RTCRayHit intersectNearest(RTCScene scene, const PeerRay& r) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray = makeRay(r);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  return rh;
}

// The ray's interval inside a voxel box (closed), float arithmetic as Embree's rays are.
bool slab(const float org[3], const float dir[3], float tnear, float tfar, const float lo[3], const float hi[3],
          float& t0, float& t1) {
  t0 = tnear;
  t1 = tfar;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0F) {
      if (org[a] < lo[a] || org[a] > hi[a]) {
        return false;
      }
      continue;
    }
    const float inv = 1.0F / dir[a];
    float ta = (lo[a] - org[a]) * inv, tb = (hi[a] - org[a]) * inv;
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

struct Boxes {
  const PeerVoxels* v = nullptr;
  void box(unsigned prim, float lo[3], float hi[3]) const {
    const auto& p = v->voxels[prim];
    for (int a = 0; a < 3; ++a) {
      lo[a] = static_cast<float>(p[a] * v->voxelSizeM);
      hi[a] = static_cast<float>((p[a] + 1) * v->voxelSizeM);
    }
  }
};

struct CountContext {
  RTCIntersectContext context;
  long long count = 0;
};
// The context of the counting query on this thread, so the callback can tell it from others.
thread_local const RTCIntersectContext* g_counting = nullptr;

void boundsFn(const RTCBoundsFunctionArguments* args) {
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  float lo[3], hi[3];
  b->box(args->primID, lo, hi);
  *args->bounds_o = {lo[0], lo[1], lo[2], 0.0F, hi[0], hi[1], hi[2], 0.0F};
}

void intersectFn(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) {
    return;
  }
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
  float lo[3], hi[3];
  b->box(args->primID, lo, hi);
  const float org[3] = {rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
  const float dir[3] = {rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
  float t0, t1;
  if (!slab(org, dir, rh->ray.tnear, rh->ray.tfar, lo, hi, t0, t1)) {
    return;
  }
  if (args->context == g_counting) {
    // The counting context: every box counts once and the ray is never shortened.
    reinterpret_cast<CountContext*>(args->context)->count++;
    return;
  }
  rh->ray.tfar = t0;
  rh->hit.geomID = args->geomID;
  rh->hit.primID = args->primID;
  rh->hit.Ng_x = rh->hit.Ng_y = rh->hit.Ng_z = 0.0F;
  rh->hit.u = rh->hit.v = 0.0F;
}

void occludedFn(const RTCOccludedFunctionNArguments* args) {
  if (!args->valid[0]) {
    return;
  }
  const auto* b = static_cast<const Boxes*>(args->geometryUserPtr);
  auto* ray = reinterpret_cast<RTCRay*>(args->ray);
  float lo[3], hi[3];
  b->box(args->primID, lo, hi);
  const float org[3] = {ray->org_x, ray->org_y, ray->org_z};
  const float dir[3] = {ray->dir_x, ray->dir_y, ray->dir_z};
  float t0, t1;
  if (slab(org, dir, ray->tnear, ray->tfar, lo, hi, t0, t1)) {
    ray->tfar = -std::numeric_limits<float>::infinity();
  }
}

class EmbreeBoxPeer final : public Peer {
public:
  std::string name() const override { return "Embree 3.13, a box per voxel"; }
  std::string firstHitQuery() const override { return "rtcIntersect1"; }
  std::string traversalQuery() const override { return "rtcIntersect1, counting callback"; }

  std::size_t build(const PeerVoxels& v) override {
    g_embreeBytes = 0;
    m_voxels = &v;
    m_boxes.v = &v;
    m_dev = std::make_unique<Device>();
    RTCGeometry g = rtcNewGeometry(m_dev->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(v.voxels.size()));
    rtcSetGeometryUserData(g, &m_boxes);
    rtcSetGeometryBoundsFunction(g, boundsFn, &m_boxes);
    rtcSetGeometryIntersectFunction(g, intersectFn);
    rtcSetGeometryOccludedFunction(g, occludedFn);
    rtcCommitGeometry(g);
    rtcAttachGeometry(m_dev->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(m_dev->scene);
    return static_cast<std::size_t>(g_embreeBytes.load());
  }

  PeerHit firstHit(const PeerRay& r) override {
    const RTCRayHit rh = intersectNearest(m_dev->scene, r);
    PeerHit h;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      h.hit = true;
      h.voxel = m_voxels->voxels[rh.hit.primID];
    }
    return h;
  }

  int occluded(const PeerRay& r) override {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = makeRay(r);
    rtcOccluded1(m_dev->scene, &ctx, &ray);
    return ray.tfar < 0.0F ? 1 : 0;
  }

  long long countOccupied(const PeerRay& r) override {
    CountContext cc;
    rtcInitIntersectContext(&cc.context);
    g_counting = &cc.context;
    RTCRayHit rh{};
    rh.ray = makeRay(r);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_dev->scene, &cc.context, &rh);
    g_counting = nullptr;
    return cc.count;
  }

private:
  const PeerVoxels* m_voxels = nullptr;
  Boxes m_boxes;
  std::unique_ptr<Device> m_dev;
};

// The boundary faces of the occupied set, merged greedily into rectangles in each plane.
class EmbreeMeshPeer final : public Peer {
public:
  std::string name() const override { return "Embree 3.13, merged voxel faces"; }
  std::string firstHitQuery() const override { return "rtcIntersect1 (blocked or not)"; }
  std::string traversalQuery() const override { return "-"; }
  bool comparesVoxel() const override { return false; }

  std::size_t build(const PeerVoxels& v) override {
    g_embreeBytes = 0;
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t nx = v.max[0] - v.min[0] + 3, ny = v.max[1] - v.min[1] + 3;
    const auto key = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      return static_cast<std::uint64_t>(((k - v.min[2] + 1) * ny + (j - v.min[1] + 1)) * nx + (i - v.min[0] + 1));
    };
    std::unordered_set<std::uint64_t> occupied;
    occupied.reserve(v.voxels.size() * 2);
    for (const auto& p : v.voxels) {
      occupied.insert(key(p[0], p[1], p[2]));
    }
    // Faces as packed (axis, side, plane, w, u), u and w the other two axes in order.
    std::vector<std::uint64_t> faces;
    for (const auto& p : v.voxels) {
      for (int a = 0; a < 3; ++a) {
        for (int side = 0; side < 2; ++side) {
          std::array<std::int64_t, 3> n = {p[0], p[1], p[2]};
          n[static_cast<std::size_t>(a)] += side ? 1 : -1;
          if (occupied.count(key(n[0], n[1], n[2]))) {
            continue;
          }
          const int ua = (a + 1) % 3, wa = (a + 2) % 3;
          const std::uint64_t plane =
              static_cast<std::uint64_t>(p[static_cast<std::size_t>(a)] + side - v.min[static_cast<std::size_t>(a)]);
          const std::uint64_t u =
              static_cast<std::uint64_t>(p[static_cast<std::size_t>(ua)] - v.min[static_cast<std::size_t>(ua)]);
          const std::uint64_t w =
              static_cast<std::uint64_t>(p[static_cast<std::size_t>(wa)] - v.min[static_cast<std::size_t>(wa)]);
          faces.push_back((static_cast<std::uint64_t>(a) << 62) | (static_cast<std::uint64_t>(side) << 61) |
                          (plane << 41) | (w << 20) | u);
        }
      }
    }
    occupied = {};
    std::sort(faces.begin(), faces.end());
    m_faces = faces.size();
    std::vector<float> verts;
    std::vector<unsigned> tris;
    const double s = v.voxelSizeM;
    const auto emit = [&](int a, std::uint64_t plane, std::uint64_t u0, std::uint64_t u1, std::uint64_t w0,
                          std::uint64_t w1) {
      const int ua = (a + 1) % 3, wa = (a + 2) % 3;
      const auto base = static_cast<unsigned>(verts.size() / 3);
      for (int c = 0; c < 4; ++c) {
        double xyz[3];
        xyz[a] = (static_cast<double>(plane) + v.min[static_cast<std::size_t>(a)]) * s;
        xyz[ua] = (static_cast<double>(c & 1 ? u1 : u0) + v.min[static_cast<std::size_t>(ua)]) * s;
        xyz[wa] = (static_cast<double>(c & 2 ? w1 : w0) + v.min[static_cast<std::size_t>(wa)]) * s;
        for (double x : xyz) {
          verts.push_back(static_cast<float>(x));
        }
      }
      tris.insert(tris.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
      ++m_quads;
    };
    std::size_t n = 0;
    while (n < faces.size()) {
      const std::uint64_t group = faces[n] >> 41;
      const int a = static_cast<int>(faces[n] >> 62);
      const std::uint64_t plane = (faces[n] >> 41) & ((1ULL << 20) - 1);
      // Runs of consecutive u in each row w, then runs with the same span merged across rows.
      std::map<std::pair<std::uint64_t, std::uint64_t>, std::pair<std::uint64_t, std::uint64_t>>
          open; // span -> w0, wLast
      std::uint64_t row = ~0ULL;
      std::vector<std::pair<std::uint64_t, std::uint64_t>> rowRuns;
      const auto closeRow = [&](std::uint64_t w) {
        for (auto it = open.begin(); it != open.end();) {
          if (it->second.second + 1 < w) {
            emit(a, plane, it->first.first, it->first.second, it->second.first, it->second.second + 1);
            it = open.erase(it);
          } else {
            ++it;
          }
        }
      };
      const auto flushRuns = [&] {
        for (const auto& span : rowRuns) {
          auto it = open.find(span);
          if (it != open.end() && it->second.second + 1 == row) {
            it->second.second = row;
          } else {
            if (it != open.end()) {
              emit(a, plane, span.first, span.second, it->second.first, it->second.second + 1);
              open.erase(it);
            }
            open[span] = {row, row};
          }
        }
        rowRuns.clear();
      };
      while (n < faces.size() && (faces[n] >> 41) == group) {
        const std::uint64_t w = (faces[n] >> 20) & ((1ULL << 21) - 1);
        const std::uint64_t u0 = faces[n] & ((1ULL << 20) - 1);
        std::uint64_t u1 = u0 + 1;
        ++n;
        while (n < faces.size() && (faces[n] >> 41) == group && ((faces[n] >> 20) & ((1ULL << 21) - 1)) == w &&
               (faces[n] & ((1ULL << 20) - 1)) == u1) {
          ++u1;
          ++n;
        }
        if (w != row) {
          if (row != ~0ULL) {
            flushRuns();
          }
          closeRow(w);
          row = w;
        }
        rowRuns.emplace_back(u0, u1);
      }
      flushRuns();
      for (const auto& [span, ws] : open) {
        emit(a, plane, span.first, span.second, ws.first, ws.second + 1);
      }
    }
    faces = {};
    m_meshSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    m_dev = std::make_unique<Device>();
    RTCGeometry g = rtcNewGeometry(m_dev->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), verts.size() / 3));
    std::copy(verts.begin(), verts.end(), vb);
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size() / 3));
    std::copy(tris.begin(), tris.end(), ib);
    rtcCommitGeometry(g);
    rtcAttachGeometry(m_dev->scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(m_dev->scene);
    return static_cast<std::size_t>(g_embreeBytes.load());
  }

  PeerHit firstHit(const PeerRay& r) override {
    const RTCRayHit rh = intersectNearest(m_dev->scene, r);
    PeerHit h;
    h.hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    return h;
  }

  int occluded(const PeerRay& r) override {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray = makeRay(r);
    rtcOccluded1(m_dev->scene, &ctx, &ray);
    return ray.tfar < 0.0F ? 1 : 0;
  }

  long long countOccupied(const PeerRay&) override { return -1; }

  std::string notes() const override {
    return "mesh: " + std::to_string(m_faces) + " boundary faces merged into " + std::to_string(m_quads) +
           " rectangles (" + std::to_string(2 * m_quads) + " triangles) in " + std::to_string(m_meshSeconds) +
           " s; the build time above includes that";
  }

private:
  std::unique_ptr<Device> m_dev;
  std::size_t m_faces = 0;
  std::size_t m_quads = 0;
  double m_meshSeconds = 0.0;
};

} // namespace

std::unique_ptr<Peer> makeEmbreeBoxPeer() { return std::make_unique<EmbreeBoxPeer>(); }
std::unique_ptr<Peer> makeEmbreeMeshPeer() { return std::make_unique<EmbreeMeshPeer>(); }

} // namespace bench
