#include "visual/scene_points.h"

#include "image/gaussian_blur.h"
#include "visual/plane_support.h"
#include "util/parallel_for.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace lvba {
namespace {

// |G(sigma 1) - G(sigma 2)| of the level's luminance, separable, clamped borders.
std::vector<float> DogImage(const FloatImage& image) {
  const int w = image.width, h = image.height;
  std::vector<float> grey(size_t(w) * h);
  for (size_t k = 0; k < grey.size(); ++k) {
    grey[k] = 0.299f * image.rgb[3 * k] + 0.587f * image.rgb[3 * k + 1] + 0.114f * image.rgb[3 * k + 2];
  }
  auto blur = [&](double sigma) {
    std::vector<float> out = grey;
    GaussianBlurInPlace(&out, w, h, 1, sigma);
    return out;
  };
  const std::vector<float> a = blur(1.0), b = blur(2.0);
  std::vector<float> dog(grey.size());
  for (size_t k = 0; k < dog.size(); ++k) dog[k] = std::abs(a[k] - b[k]);
  return dog;
}

// Eq. (3) geometry: view direction against the optical axis and the normal; centre inside.
bool ViewChecks(const ScenePoint& sp, const Rigid3d& cam_from_world, const Camera& camera, int level, double margin,
                const VisualBAOptions& o) {
  const Eigen::Vector3d centre = cam_from_world.OriginInSource();
  const Eigen::Vector3d d = (sp.point - centre).normalized();
  const Eigen::Vector3d z_axis = cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  if (std::abs(d.dot(z_axis)) <= o.alpha1 || std::abs(d.dot(sp.normal)) <= o.alpha2) return false;
  const Eigen::Vector3d pc = cam_from_world * sp.point;
  if (pc.z() < 0.3) return false;
  const Eigen::Vector2d px = camera.ImgFromCam(pc) / std::pow(2.0, level);
  const double w = camera.width / std::pow(2.0, level), h = camera.height / std::pow(2.0, level);
  return px.x() > margin && px.y() > margin && px.x() < w - margin && px.y() < h - margin;
}

}  // namespace

bool MakeReferencePatch(const ScenePoint& sp, const Rigid3d& ref_from_world, const VisualFrames& frames, int level,
                        int patch_size, ReferencePatch* patch) {
  const Camera& camera = frames.CameraOf(sp.reference);
  const double scale = std::pow(2.0, level);
  const Eigen::Vector3d pc = ref_from_world * sp.point;
  if (pc.z() < 0.3) return false;
  const Eigen::Vector2d centre = camera.ImgFromCam(pc) / scale;
  const FloatImage& image = frames.pyramids[sp.reference].Level(level);
  const int r = patch_size / 2;
  patch->rays.clear();
  patch->colors.clear();
  patch->point = sp.point;
  patch->normal = sp.normal;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2d u = centre + Eigen::Vector2d(dx, dy);
      Eigen::Vector3d color;
      if (!image.Sample(u.x(), u.y(), &color)) return false;
      patch->rays.push_back(camera.CamFromImg(u * scale));
      patch->colors.push_back(color);
    }
  }
  return true;
}

double PatchNcc(const ReferencePatch& patch, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                const VisualFrames& frames, uint32_t target, int level) {
  const FloatImage& image = frames.pyramids[target].Level(level);
  const PatchWarp warp(patch, ref_from_world, target_from_world, frames.CameraOf(target), level);
  // Sums in one pass (no buffers: this runs for every candidate target of every scene point), of
  // values shifted by the first pixel's so that flat patches do not lose their variance to
  // cancellation.
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, shift_a = 0, shift_b = 0;
  for (size_t i = 0; i < patch.rays.size(); ++i) {
    Eigen::Vector2d u;
    Eigen::Vector3d value;
    if (!warp.Warp(i, &u) || !image.Sample(u.x(), u.y(), &value)) return -1;
    if (i == 0) shift_a = patch.colors[0][0], shift_b = value[0];
    for (int c = 0; c < 3; ++c) {
      const double x = patch.colors[i][c] - shift_a, y = value[c] - shift_b;
      sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
    }
  }
  const double m = 3.0 * static_cast<double>(patch.rays.size());
  saa -= sa * sa / m, sbb -= sb * sb / m, sab -= sa * sb / m;
  if (saa < 1e-9 || sbb < 1e-9) return -1;
  return sab / std::sqrt(saa * sbb);
}

std::vector<ScenePoint> GenerateScenePoints(const VisualFrames& frames, const std::vector<Rigid3d>& cam_from_world,
                                            int level, const VisualBAOptions& o) {
  const int n = static_cast<int>(cam_from_world.size());
  const double scale = std::pow(2.0, level);
  const double margin = o.patch_size / 2 + 2;
  // Plane points per LiDAR scan.
  std::unordered_map<uint32_t, std::vector<uint32_t>> by_scan;
  for (size_t k = 0; k < frames.plane_points->size(); ++k) {
    for (uint32_t s : (*frames.plane_points)[k].scans) by_scan[s].push_back(static_cast<uint32_t>(k));
  }
  const PlaneSupport support(*frames.plane_points, o.support_radius);
  std::vector<std::vector<ScenePoint>> per_frame(n);
  ParallelFor(n, [&](int i) {
    const Camera& camera = frames.CameraOf(i);
    const FloatImage& image = frames.pyramids[i].Level(level);
    const int w = image.width, h = image.height;
    // The plane points of the scans in the window, each once, in id order. A mark per point drops
    // the repeats (a point is seen by many scans; sorting them was 9 % of the run), and only the
    // window's points are visited: a pass over every plane point per frame made the stage
    // quadratic in the recording's length (400 frames, BENCHMARKS.md).
    thread_local std::vector<uint8_t> in_window;  // all zero between uses
    if (in_window.size() != frames.plane_points->size()) in_window.assign(frames.plane_points->size(), 0);
    std::vector<uint32_t> candidates;
    const int nl = static_cast<int>(frames.nearest_lidar[i]);
    for (int s = nl - o.lidar_window; s <= nl + o.lidar_window; ++s) {
      auto it = by_scan.find(static_cast<uint32_t>(s));
      if (s < 0 || it == by_scan.end()) continue;
      for (uint32_t id : it->second) {
        if (!in_window[id]) in_window[id] = 1, candidates.push_back(id);
      }
    }
    for (uint32_t id : candidates) in_window[id] = 0;
    std::sort(candidates.begin(), candidates.end());
    const Eigen::Vector3d centre = cam_from_world[i].OriginInSource();
    struct Projected {
      uint32_t id;
      Eigen::Vector2d px;
      double depth;
    };
    std::vector<Projected> projected;
    // Occlusion: the nearest plane point per 2x2-pixel cell hides farther ones behind it.
    const int zw = w / 2 + 1, zh = h / 2 + 1;
    std::vector<float> zbuffer(size_t(zw) * zh, std::numeric_limits<float>::infinity());
    for (uint32_t id : candidates) {
      const PlanePoint& pp = (*frames.plane_points)[id];
      const Eigen::Vector3d pc = cam_from_world[i] * pp.xyz;
      if (pc.z() < 0.3) continue;
      const Eigen::Vector2d px = camera.ImgFromCam(pc) / scale;
      if (px.x() < margin || px.y() < margin || px.x() > w - margin || px.y() > h - margin) continue;
      const Eigen::Vector3d view = pp.xyz - centre;
      if (std::abs(pp.normal.dot(view)) / view.norm() <= o.alpha0) continue;  // eq. (2)
      projected.push_back({id, px, pc.z()});
      float& z = zbuffer[size_t(px.y() / 2) * zw + size_t(px.x() / 2)];
      z = std::min(z, static_cast<float>(pc.z()));
    }
    // Surfaces that are not planes (trees, poles, people) hide planes too: without them a wall
    // patch behind a tree passes the tests below and its texture, nearer than its plane, biases
    // the poses.
    if (frames.scan_points != nullptr) {
      for (int s = nl - o.lidar_window; s <= nl + o.lidar_window; ++s) {
        if (s < 0 || s >= static_cast<int>(frames.scan_points->size())) continue;
        for (const Eigen::Vector3f& x : (*frames.scan_points)[s]) {
          const Eigen::Vector3d pc = cam_from_world[i] * x.cast<double>();
          if (pc.z() < 0.3) continue;
          const Eigen::Vector2d px = camera.ImgFromCam(pc) / scale;
          if (!(px.x() >= 0 && px.y() >= 0 && px.x() < w && px.y() < h)) continue;
          float& z = zbuffer[size_t(px.y() / 2) * zw + size_t(px.x() / 2)];
          z = std::min(z, static_cast<float>(pc.z()));
        }
      }
    }
    const std::vector<float> dog = DogImage(image);
    const int cells_x = (w + o.grid_cell - 1) / o.grid_cell;
    // A patch must lie on its point's plane: every z-buffer cell under it holds LiDAR depth that
    // agrees with the plane's depth along that cell's ray. DoG loves depth edges (an object's
    // outline on its background), where a single-plane warp is wrong and would bias the poses.
    const int reach = (o.patch_size / 2 + 1 + 1) / 2 + 1;  // patch half-size in z-buffer cells
    auto on_one_plane = [&](const Projected& p) {
      const PlanePoint& pp = (*frames.plane_points)[p.id];
      const Eigen::Vector3d n_cam = cam_from_world[i].rotation * pp.normal;
      const Eigen::Vector3d p_cam = cam_from_world[i] * pp.xyz;
      const int cx = int(p.px.x() / 2), cy = int(p.px.y() / 2);
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dx = -reach; dx <= reach; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= zw || y >= zh) return false;
          const float z = zbuffer[size_t(y) * zw + x];
          if (!std::isfinite(z)) continue;  // no LiDAR sample there: nothing to contradict
          const Eigen::Vector3d ray = camera.CamFromImg(Eigen::Vector2d(2 * x + 1, 2 * y + 1) * scale);
          const double denom = n_cam.dot(ray);
          if (std::abs(denom) < 1e-6) return false;
          const double z_plane = n_cam.dot(p_cam) / denom;
          if (std::abs(z - z_plane) > 0.03 * z_plane + 0.05) return false;
        }
      }
      // The patch's outline (corners and edge midpoints) must be on mapped plane, not sky.
      const double edge = o.patch_size / 2 + 0.5;
      const Eigen::Vector3d centre_world = cam_from_world[i].OriginInSource();
      const Eigen::Matrix3d world_from_cam_rotation = cam_from_world[i].rotation.conjugate().toRotationMatrix();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const Eigen::Vector2d spot_px = p.px + edge * Eigen::Vector2d(dx, dy);
          const Eigen::Vector3d ray = world_from_cam_rotation * camera.CamFromImg(spot_px * scale);
          const double denom = pp.normal.dot(ray);
          if (std::abs(denom) < 1e-6) return false;
          const double t = pp.normal.dot(pp.xyz - centre_world) / denom;
          if (!(t > 0) || !support.Supports(centre_world + t * ray, pp.xyz, pp.normal)) return false;
        }
      }
      return true;
    };
    std::map<int, std::pair<double, const Projected*>> best;
    for (const Projected& p : projected) {
      if (p.depth > 1.03 * zbuffer[size_t(p.px.y() / 2) * zw + size_t(p.px.x() / 2)] + 0.05) continue;
      const double score = dog[size_t(p.px.y()) * w + size_t(p.px.x())];
      if (score < o.min_dog_score) continue;
      const int cell = int(p.px.y() / o.grid_cell) * cells_x + int(p.px.x() / o.grid_cell);
      auto it = best.find(cell);
      if (it != best.end() && score <= it->second.first) continue;
      if (!on_one_plane(p)) continue;
      best[cell] = {score, &p};
    }
    for (const auto& [cell, entry] : best) {
      ScenePoint sp;
      const PlanePoint& pp = (*frames.plane_points)[entry.second->id];
      sp.point = pp.xyz;
      sp.normal = pp.normal;
      sp.reference = static_cast<uint32_t>(i);
      sp.dog_score = entry.first;
      per_frame[i].push_back(sp);
    }
  });
  // Visibility: local window, then global points from the visibility voxel map.
  std::vector<ScenePoint> points;
  for (auto& v : per_frame) points.insert(points.end(), v.begin(), v.end());
  std::vector<int> global_of_voxel;
  if (o.global_points && frames.visibility != nullptr) {
    std::unordered_map<uint64_t, std::pair<double, size_t>> best;
    for (size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d view = points[k].point - cam_from_world[points[k].reference].OriginInSource();
      const double s = std::abs(points[k].normal.dot(view)) / view.squaredNorm();  // eq. (4)
      const uint64_t key = frames.visibility->KeyOf(points[k].point);
      auto it = best.find(key);
      if (it == best.end() || s > it->second.first) best[key] = {s, k};
    }
    for (const auto& [key, entry] : best) points[entry.second].global = true;
  }
  ParallelFor(static_cast<long>(points.size()), [&](long k) {
    ScenePoint& sp = points[k];
    ReferencePatch patch;
    if (!MakeReferencePatch(sp, cam_from_world[sp.reference], frames, level, o.patch_size, &patch)) return;
    std::vector<uint32_t> candidates;
    const int ref_shot = static_cast<int>(frames.shots[sp.reference]);
    auto in_window = [&](uint32_t t) { return std::abs(int(frames.shots[t]) - ref_shot) <= o.window; };
    // Shots are sorted with the frames, so the window is a contiguous run of frames around the
    // reference.
    int lo = static_cast<int>(sp.reference), hi = lo;
    while (lo > 0 && in_window(uint32_t(lo - 1))) --lo;
    while (hi + 1 < n && in_window(uint32_t(hi + 1))) ++hi;
    const Camera* ref_camera = frames.cameras[sp.reference];
    for (int t = lo; t <= hi; ++t) {
      const bool other_camera = frames.cameras[t] != ref_camera;
      if (t == int(sp.reference) || (other_camera && std::abs(int(frames.shots[t]) - ref_shot) > o.rig_window)) continue;
      candidates.push_back(uint32_t(t));
    }
    if (sp.global) {
      for (uint32_t t : frames.visibility->CamerasSeeing(sp.point)) {
        if (!in_window(t)) candidates.push_back(t);
      }
    }
    for (uint32_t t : candidates) {
      if (!ViewChecks(sp, cam_from_world[t], frames.CameraOf(t), level, margin, o)) continue;
      if (PatchNcc(patch, cam_from_world[sp.reference], cam_from_world[t], frames, t, level) <= o.alpha3) continue;
      sp.targets.push_back(t);
    }
  }, 64);
  std::vector<ScenePoint> kept;
  for (ScenePoint& sp : points) {
    if (!sp.targets.empty()) kept.push_back(std::move(sp));
  }
  return kept;
}

}  // namespace lvba
