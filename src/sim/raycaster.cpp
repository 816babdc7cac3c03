#include <array>
#include <atomic>

#include <embree3/rtcore.h>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/raycaster.hpp>

namespace hylivo::sim {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  mutable std::atomic<std::uint64_t> rays{0};
};

RayCaster::RayCaster(const Mesh& mesh) : mesh_(mesh), impl_(std::make_unique<Impl>()) {
  if (mesh.triangles.empty()) fail(ErrorCode::kInternal, "sim: the world mesh is empty");
  impl_->device = rtcNewDevice("verbose=0");
  if (impl_->device == nullptr) fail(ErrorCode::kInternal, "sim: Embree device creation failed");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    vb[3 * i] = mesh.vertices[i].x();
    vb[3 * i + 1] = mesh.vertices[i].y();
    vb[3 * i + 2] = mesh.vertices[i].z();
  }
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE) {
    fail(ErrorCode::kInternal, "sim: Embree scene build failed");
  }
}

RayCaster::~RayCaster() {
  if (impl_->scene != nullptr) rtcReleaseScene(impl_->scene);
  if (impl_->device != nullptr) rtcReleaseDevice(impl_->device);
}

namespace {

void to_embree(const Ray& r, RTCRayHit& rh) {
  rh.ray.org_x = r.origin.x();
  rh.ray.org_y = r.origin.y();
  rh.ray.org_z = r.origin.z();
  rh.ray.dir_x = r.dir.x();
  rh.ray.dir_y = r.dir.y();
  rh.ray.dir_z = r.dir.z();
  rh.ray.tnear = r.tnear;
  rh.ray.tfar = r.tfar;
  rh.ray.time = 0.F;
  rh.ray.mask = 0xFFFFFFFFU;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

Hit from_embree(const RTCRayHit& rh, const Eigen::Vector3f& dir) {
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.t = rh.ray.tfar;
  h.triangle = rh.hit.primID;
  Eigen::Vector3f n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  n.normalize();
  if (n.dot(dir) > 0.F) n = -n;
  h.normal = n;
  return h;
}

}  // namespace

void RayCaster::intersect(const Ray* rays, Hit* hits, std::size_t n) const {
  constexpr std::size_t kBatch = 64;
  std::array<RTCRayHit, kBatch> buf{};
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (std::size_t start = 0; start < n; start += kBatch) {
    const std::size_t m = std::min(kBatch, n - start);
    for (std::size_t i = 0; i < m; ++i) to_embree(rays[start + i], buf[i]);
    rtcIntersect1M(impl_->scene, &ctx, buf.data(), static_cast<unsigned>(m), sizeof(RTCRayHit));
    for (std::size_t i = 0; i < m; ++i) hits[start + i] = from_embree(buf[i], rays[start + i].dir);
  }
  impl_->rays.fetch_add(n, std::memory_order_relaxed);
}

Hit RayCaster::intersect(const Ray& ray) const {
  RTCRayHit rh{};
  to_embree(ray, rh);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(impl_->scene, &ctx, &rh);
  impl_->rays.fetch_add(1, std::memory_order_relaxed);
  return from_embree(rh, ray.dir);
}

bool RayCaster::occluded(const Ray& ray) const {
  RTCRayHit rh{};
  to_embree(ray, rh);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcOccluded1(impl_->scene, &ctx, &rh.ray);
  impl_->rays.fetch_add(1, std::memory_order_relaxed);
  return rh.ray.tfar < 0.F;
}

std::uint64_t RayCaster::rays_cast() const { return impl_->rays.load(); }

}  // namespace hylivo::sim
