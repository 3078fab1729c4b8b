#include "visual/map_alignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include <Eigen/Dense>

#include "geometry/voxel_key.h"
#include "image/gaussian_blur.h"
#include "image/image_pyramid.h"
#include "util/progress.h"
#include "visual/pose_manifold.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// An image stops when a step lowers its cost by less than this fraction (a hundredth of a dB).
constexpr double kFunctionTolerance = 1e-4;

// Voxel centroids of every scan point, and each point's voxel. Ids follow first appearance in scan
// order, so they, and everything summed per voxel, do not depend on threads.
struct VoxelGrid {
  std::vector<Eigen::Vector3d> centre;
  std::vector<Eigen::Vector3f> centre_f;  // the same, for the fast field-of-view cull
  std::vector<std::vector<uint32_t>> voxel_of;  // per scan, per point
  // Bounding boxes of each run of kChunk consecutive voxels. Voxels are numbered as the scans
  // first hit them, so a run is a narrow sector of one sweep, and a camera sees few of them: a
  // run wholly outside its view is skipped without testing its voxels.
  static constexpr size_t kChunk = 1024;
  std::vector<Eigen::AlignedBox3f> chunks;
};

VoxelGrid BuildGrid(const MapAlignmentInput& input, double voxel_size) {
  VoxelGrid grid;
  std::unordered_map<VoxelKey, uint32_t, VoxelKeyHash> ids;
  std::vector<int> counts;
  grid.voxel_of.resize(input.scans_world.size());
  for (size_t s = 0; s < input.scans_world.size(); ++s) {
    const std::vector<Eigen::Vector3f>& scan = *input.scans_world[s];
    grid.voxel_of[s].reserve(scan.size());
    for (const Eigen::Vector3f& p : scan) {
      const Eigen::Vector3d x = p.cast<double>();
      auto [it, added] = ids.emplace(VoxelKeyOf(x, voxel_size), static_cast<uint32_t>(grid.centre.size()));
      if (added) grid.centre.push_back(Eigen::Vector3d::Zero()), counts.push_back(0);
      grid.centre[it->second] += x;
      ++counts[it->second];
      grid.voxel_of[s].push_back(it->second);
    }
  }
  for (size_t v = 0; v < grid.centre.size(); ++v) grid.centre[v] /= counts[v];
  for (const Eigen::Vector3d& c : grid.centre) grid.centre_f.push_back(c.cast<float>());
  for (size_t v = 0; v < grid.centre_f.size(); ++v) {
    if (v % VoxelGrid::kChunk == 0) grid.chunks.emplace_back(grid.centre_f[v], grid.centre_f[v]);
    grid.chunks.back().extend(grid.centre_f[v]);
  }
  return grid;
}

// A conservative cone around the image grown by `margin` pixels, as bounds on x/z and y/z: most
// map voxels are behind or beside a camera, and this test is cheaper than projecting them.
class FieldOfView {
 public:
  FieldOfView(const Camera& camera, double margin) {
    const double w = camera.width, h = camera.height;
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-margin, -margin), Eigen::Vector2d(w + margin, -margin),
                                         Eigen::Vector2d(-margin, h + margin), Eigen::Vector2d(w + margin, h + margin),
                                         Eigen::Vector2d(w / 2, -margin), Eigen::Vector2d(w / 2, h + margin),
                                         Eigen::Vector2d(-margin, h / 2), Eigen::Vector2d(w + margin, h / 2)}) {
      const Eigen::Vector3d ray = camera.CamFromImg(corner);
      x_min_ = std::min(x_min_, float(ray.x() / ray.z())), x_max_ = std::max(x_max_, float(ray.x() / ray.z()));
      y_min_ = std::min(y_min_, float(ray.y() / ray.z())), y_max_ = std::max(y_max_, float(ray.y() / ray.z()));
    }
  }
  bool Contains(const Eigen::Vector3f& pc, double min_depth) const {
    const float z = pc.z();
    return z >= min_depth && pc.x() >= x_min_ * z && pc.x() <= x_max_ * z && pc.y() >= y_min_ * z && pc.y() <= y_max_ * z;
  }
  // False only when no point of the world box can pass Contains: the cone is the intersection of
  // five half-spaces, and a box whose eight corners all lie outside one of them lies outside it.
  bool MayContain(const Eigen::AlignedBox3f& box, const Eigen::Matrix3f& rotation, const Eigen::Vector3f& translation,
                  double min_depth) const {
    bool in[5] = {false, false, false, false, false};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3f pc = rotation * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)) + translation;
      const float z = pc.z();
      in[0] |= z >= min_depth;
      in[1] |= pc.x() >= x_min_ * z, in[2] |= pc.x() <= x_max_ * z;
      in[3] |= pc.y() >= y_min_ * z, in[4] |= pc.y() <= y_max_ * z;
    }
    return in[0] && in[1] && in[2] && in[3] && in[4];
  }

 private:
  float x_min_ = 1e9f, x_max_ = -1e9f, y_min_ = 1e9f, y_max_ = -1e9f;
};

FloatImage Blurred(const ImageRgb8& image, double sigma) {
  FloatImage out;
  out.width = image.width, out.height = image.height;
  out.rgb.assign(image.data.begin(), image.data.end());
  if (sigma > 0) GaussianBlurInPlace(&out.rgb, out.width, out.height, 3, sigma);
  return out;
}

// Radiance sums per voxel over every coloured point, and each image's own share of them, so that
// an image's target leaves its own colours out.
struct MapColours {
  std::vector<Eigen::Vector3d> sum;
  std::vector<uint32_t> count;
  struct Share {
    uint32_t voxel = 0;
    uint32_t count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  };
  std::vector<std::vector<Share>> own;  // per image, sorted by voxel (walked alongside the voxels)
};

// Each scan's images are blurred as the scan needs them (and dropped after): holding every image
// of a level blurred in floats was the stage's largest memory (285 MB on KITTI's 51 images).
MapColours ColourMap(const MapAlignmentInput& input, const VoxelGrid& grid, double blur_sigma,
                     const std::vector<Rigid3d>& cam_from_world, const MapAlignmentOptions& options) {
  struct Sample {
    uint32_t voxel, image;
    Eigen::Vector3d radiance;
  };
  const long scans = static_cast<long>(input.scans_world.size());
  std::vector<std::vector<Sample>> per_scan(scans);
  ParallelFor(scans, [&](long s) {
    const std::vector<Eigen::Vector3f>& scan = *input.scans_world[s];
    const std::vector<size_t>& shot = input.scan_images[s];
    std::vector<FloatImage> images;  // the shot's, blurred
    for (size_t c : shot) images.push_back(Blurred(*input.images[c], blur_sigma));
    for (size_t k = 0; k < scan.size(); ++k) {
      const Eigen::Vector3d x = scan[k].cast<double>();
      for (size_t j = 0; j < shot.size(); ++j) {
        const size_t c = shot[j];
        const Eigen::Vector3d pc = cam_from_world[c] * x;
        if (pc.z() < options.min_depth) continue;
        const Eigen::Vector2d px = input.cameras[c]->ImgFromCam(pc);
        Eigen::Vector3d value;
        if (!images[j].Sample(px.x(), px.y(), &value)) continue;
        per_scan[s].push_back({grid.voxel_of[s][k], static_cast<uint32_t>(c), value / input.exposures[c]});
        break;
      }
    }
  });
  MapColours colours;
  colours.sum.assign(grid.centre.size(), Eigen::Vector3d::Zero());
  colours.count.assign(grid.centre.size(), 0);
  const size_t n = input.images.size();
  std::vector<std::vector<const Sample*>> of_image(n);
  for (const std::vector<Sample>& samples : per_scan) {
    for (const Sample& p : samples) {
      colours.sum[p.voxel] += p.radiance;
      ++colours.count[p.voxel];
      of_image[p.image].push_back(&p);
    }
  }
  colours.own.resize(n);
  ParallelFor(static_cast<long>(n), [&](long i) {
    std::vector<const Sample*>& samples = of_image[i];
    // Stable: equal voxels keep scan order, so each share sums in the same order as `sum`.
    std::stable_sort(samples.begin(), samples.end(), [](const Sample* a, const Sample* b) { return a->voxel < b->voxel; });
    std::vector<MapColours::Share>& own = colours.own[i];
    for (const Sample* p : samples) {
      if (own.empty() || own.back().voxel != p->voxel) own.push_back({p->voxel, 0, Eigen::Vector3d::Zero()});
      own.back().sum += p->radiance;
      ++own.back().count;
    }
  });
  return colours;
}

// Huber cost of a residual norm, and its IRLS weight.
double HuberCost(double norm, double k) { return norm <= k ? norm * norm : 2 * k * norm - k * k; }
double HuberWeight(double norm, double k) { return norm <= k ? 1.0 : k / norm; }

struct Target {
  Eigen::Vector3d xyz;       // world
  Eigen::Vector3d radiance;  // the other images' mean
};

// The mean radiance of voxel v over the images other than `image`.
Eigen::Vector3d OthersRadiance(const MapColours& colours, size_t image, uint32_t v) {
  uint32_t count = colours.count[v];
  Eigen::Vector3d sum = colours.sum[v];
  const std::vector<MapColours::Share>& own = colours.own[image];
  auto it = std::lower_bound(own.begin(), own.end(), v, [](const MapColours::Share& a, uint32_t b) { return a.voxel < b; });
  if (it != own.end() && it->voxel == v) count -= it->count, sum -= it->sum;
  return sum / count;
}

// Positions into `voxels` of the voxels nearest the camera per pixel (the judge's one-pixel
// z-buffer).
std::vector<uint32_t> VisibleTargets(const std::vector<uint32_t>& voxels, const VoxelGrid& grid, const Camera& camera,
                                     const Rigid3d& cam_from_world, double min_depth, int stride, std::vector<float>* depth,
                                     std::vector<int>* winner) {
  const int w = static_cast<int>(camera.width), h = static_cast<int>(camera.height);
  depth->assign(size_t(w) * h, std::numeric_limits<float>::infinity());
  winner->assign(size_t(w) * h, -1);
  const Eigen::Matrix3d rotation = cam_from_world.rotation.toRotationMatrix();
  for (size_t i = 0; i < voxels.size(); ++i) {
    const Eigen::Vector3d pc = rotation * grid.centre[voxels[i]] + cam_from_world.translation;
    if (pc.z() < min_depth) continue;
    const Eigen::Vector2d px = camera.ImgFromCam(pc);
    if (!(px.x() >= 0 && px.y() >= 0 && px.x() < w && px.y() < h)) continue;
    const size_t k = size_t(px.y()) * w + size_t(px.x());
    const float z = static_cast<float>(pc.z());
    if (z < (*depth)[k]) (*depth)[k] = z, (*winner)[k] = static_cast<int>(i);
  }
  std::vector<uint32_t> visible;
  for (int y = 0; y < h; y += stride) {
    for (int x = 0; x < w; x += stride) {
      const int k = (*winner)[size_t(y) * w + x];
      if (k >= 0) visible.push_back(static_cast<uint32_t>(k));
    }
  }
  return visible;
}

// Cost of `visible` at a pose; with `h`/`g`, also the Gauss-Newton system of the left perturbation
// (phi, rho) of cam_from_world; with `squared_norms`, each in-image residual's |r|^2. A target
// that leaves the image costs as a residual of 2 * huber.
double Linearise(const std::vector<Target>& visible, const FloatImage& image, const Camera& camera, double exposure,
                 const Rigid3d& cam_from_world, const MapAlignmentOptions& options, Matrix6d* h, Vector6d* g,
                 std::vector<double>* squared_norms = nullptr) {
  const double k = options.huber;
  const double outside = HuberCost(2 * k, k);
  if (h != nullptr) h->setZero(), g->setZero();
  double cost = 0;
  const Eigen::Matrix3d rotation = cam_from_world.rotation.toRotationMatrix();
  for (const Target& target : visible) {
    const Eigen::Vector3d pc = rotation * target.xyz + cam_from_world.translation;
    if (pc.z() < options.min_depth) {
      cost += outside;
      continue;
    }
    Eigen::Matrix<double, 2, 3> d_px_d_pc;
    const Eigen::Vector2d px = camera.ImgFromCam(pc, h != nullptr ? &d_px_d_pc : nullptr);
    Eigen::Vector3d value, dx, dy;
    if (!image.Sample(px.x(), px.y(), &value, &dx, &dy)) {
      cost += outside;
      continue;
    }
    const Eigen::Vector3d r = value - exposure * target.radiance;
    const double norm = r.norm();
    cost += HuberCost(norm, k);
    if (squared_norms != nullptr) squared_norms->push_back(norm * norm);
    if (h == nullptr) continue;
    // The three channels share the projection's Jacobian p = d px / d (phi, rho) (2 x 6; its
    // rotation part -d_px_d_pc [pc]x row by row is pc x row), so J = [dx dy] p and
    // J^T J = p^T (G^T G) p with the 2 x 2 G^T G of the image gradients: a third of the products.
    Eigen::Matrix<double, 2, 6> p;
    p.rightCols<3>() = d_px_d_pc;
    p.block<1, 3>(0, 0) = pc.cross(Eigen::Vector3d(d_px_d_pc.row(0).transpose())).transpose();
    p.block<1, 3>(1, 0) = pc.cross(Eigen::Vector3d(d_px_d_pc.row(1).transpose())).transpose();
    const double w = HuberWeight(norm, k);
    Eigen::Matrix2d gtg;
    gtg(0, 0) = w * dx.squaredNorm(), gtg(1, 1) = w * dy.squaredNorm();
    gtg(0, 1) = gtg(1, 0) = w * dx.dot(dy);
    const Eigen::Vector2d gtr(w * dx.dot(r), w * dy.dot(r));
    h->noalias() += p.transpose().lazyProduct(gtg.lazyProduct(p));
    g->noalias() += p.transpose().lazyProduct(gtr);
  }
  return cost;
}


// One image of a shot that moves as one (a rigid rig's shot; or an image alone).
struct ShotMember {
  size_t image = 0;
  // The voxels in front of it that other images colour (their colours: OthersRadiance); ids,
  // not the voxels themselves, since a camera's view cone holds about a million of them.
  std::vector<uint32_t> candidates;
  Rigid3d from_leader;  // its cam_from_world = from_leader * the leader's
  FloatImage blurred;   // its image at the level's blur
};

struct ShotOutcome {
  Rigid3d pose;                 // the leader's
  std::vector<size_t> visible;  // per member
  std::vector<double> cost_before, cost_after;  // per member: mean Huber cost per seen voxel
  int iterations = 0;
};

// The pose prior's residual (phi, rho): the rotation from the prior and the camera centre's offset
// from the prior's, both in the camera's axes, each divided by its sigma; its Jacobian in the
// left perturbation is diagonal, 1 / sigma, to first order (the cross term rho x dphi is dropped).
Vector6d PriorResidual(const Rigid3d& pose, const Rigid3d& prior, const MapAlignmentOptions& options) {
  Vector6d r;
  const Eigen::AngleAxisd turn(pose.rotation * prior.rotation.inverse());
  r.head<3>() = turn.angle() * turn.axis() / (options.prior_rotation_deg * M_PI / 180);
  r.tail<3>() = -(pose.rotation * (pose.OriginInSource() - prior.OriginInSource())) / options.prior_translation_m;
  return r;
}

// LM on the leader's pose over every member's voxels (a member's Gauss-Newton system reaches the
// leader through LeftPerturbationAdjoint), with the leader's prior.
ShotOutcome AlignShot(const std::vector<ShotMember>& members, const MapAlignmentInput& input, const VoxelGrid& grid,
                      const MapColours& colours, const Rigid3d& start, const Rigid3d* prior, double blur_sigma,
                      const MapAlignmentOptions& options) {
  ShotOutcome out;
  out.pose = start;
  const size_t m = members.size();
  out.visible.assign(m, 0), out.cost_before.assign(m, 0), out.cost_after.assign(m, 0);
  // Which voxel is nearest per pixel is decided once, at the round's start: the steps are of a
  // pixel or less, and a fixed set keeps the LM's costs comparable.
  // A blurred level's neighbouring pixels repeat each other: every stride-th pixel (stride the
  // blur sigma, rounded down) carries the same information at a fraction of the cost. Measured,
  // not taken: every second pixel at blur 1 on KITTI scores the same (16.2739 dB) at 60 % of the
  // stage's time, but from a bad start the worst frame ends 2.3 cm from the unperturbed run
  // instead of 1.5, and on the simulator's 320 x 240 images 0.58 cm from the truth instead of 0.37.
  const int stride = std::max(1, static_cast<int>(blur_sigma));
  struct Active {
    const ShotMember* member;
    size_t index;
    const FloatImage* image;
    const Camera* camera;
    double exposure, weight;
    Matrix6d adjoint;
    // The voxels it sees, copied in pixel order: every LM pass reads them in sequence (read
    // through their indices, the scattered loads of the voxels took a third of the stage).
    std::vector<Target> visible;
  };
  std::vector<Active> active;
  for (size_t k = 0; k < m; ++k) {
    const ShotMember& member = members[k];
    const size_t i = member.image;
    std::vector<float> depth;
    std::vector<int> winner;
    Active a{&member, k, &member.blurred, input.cameras[i], input.exposures[i], 1.0,
             LeftPerturbationAdjoint(member.from_leader), {}};
    const std::vector<uint32_t> visible = VisibleTargets(member.candidates, grid, *a.camera, member.from_leader * out.pose,
                                                         options.min_depth, stride, &depth, &winner);
    a.visible.reserve(visible.size());
    for (uint32_t t : visible) {
      const uint32_t v = member.candidates[t];
      a.visible.push_back({grid.centre[v], OthersRadiance(colours, i, v)});
    }
    out.visible[k] = a.visible.size();
    if (a.visible.size() < size_t(options.min_voxels)) continue;
    // The photometric term in units of its own noise: the measured residual variance per channel
    // (median of a 3-channel chi-square is 2.37 sigma^2) times the pixels one blurred sample spans,
    // since neighbouring voxels' residuals are not independent. Only then can the prior weigh
    // against it: it holds the directions the map does not observe (along a straight street).
    if (prior != nullptr) {
      std::vector<double> squared;
      Linearise(a.visible, *a.image, *a.camera, a.exposure, member.from_leader * out.pose, options, nullptr, nullptr,
                &squared);
      if (squared.empty()) continue;
      std::nth_element(squared.begin(), squared.begin() + squared.size() / 2, squared.end());
      const double variance = std::max(squared[squared.size() / 2] / 2.37, 1.0);
      const double footprint = std::pow(2 * std::max(blur_sigma, 0.5) + 1, 2);
      a.weight = stride * stride / (variance * footprint);
    }
    active.push_back(std::move(a));
  }
  if (active.empty()) return out;
  Vector6d prior_jacobian;  // diagonal: the whitened residual's
  prior_jacobian << Eigen::Vector3d::Constant(180 / M_PI / options.prior_rotation_deg),
      Eigen::Vector3d::Constant(1 / options.prior_translation_m);
  // The weighted photometric cost at a leader pose, each member's mean per voxel, and with `h`/`g`
  // the leader's Gauss-Newton system.
  auto photometric = [&](const Rigid3d& pose, std::vector<double>* per_member, Matrix6d* h, Vector6d* g) {
    double c = 0;
    if (h != nullptr) h->setZero(), g->setZero();
    for (const Active& a : active) {
      Matrix6d hk;
      Vector6d gk;
      const double ck = Linearise(a.visible, *a.image, *a.camera, a.exposure, a.member->from_leader * pose, options,
                                  h != nullptr ? &hk : nullptr, &gk);
      c += a.weight * ck;
      if (per_member != nullptr) (*per_member)[a.index] = ck / a.visible.size();
      if (h == nullptr) continue;
      *h += a.weight * a.adjoint.transpose() * hk * a.adjoint;
      *g += a.weight * a.adjoint.transpose() * gk;
    }
    return c;
  };
  auto total = [&](double weighted, const Rigid3d& pose) {
    return prior != nullptr ? weighted + PriorResidual(pose, *prior, options).squaredNorm() : weighted;
  };
  // Each trial is linearised as it is evaluated: an accepted trial's system is the next
  // iteration's, so every accepted step costs one pass over the voxels instead of two.
  double lambda = 1e-4;
  Matrix6d h;
  Vector6d g;
  std::vector<double> per_member(m, 0);
  // Without iterations (the start's measurement) the cost is all that is needed.
  double cost = total(photometric(out.pose, &per_member, options.max_iterations > 0 ? &h : nullptr, &g), out.pose);
  out.cost_before = out.cost_after = per_member;
  for (int it = 0; it < options.max_iterations; ++it) {
    Matrix6d system = h;
    Vector6d gradient = g;
    if (prior != nullptr) {
      system.diagonal() += prior_jacobian.cwiseAbs2();
      gradient += prior_jacobian.cwiseProduct(PriorResidual(out.pose, *prior, options));
    }
    ++out.iterations;
    bool accepted = false;
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Matrix6d damped = system;
      damped.diagonal() += lambda * system.diagonal();
      const Vector6d delta = -damped.ldlt().solve(gradient);
      if (!delta.allFinite()) break;
      const Rigid3d trial = PerturbCamFromWorld(out.pose, delta);
      std::vector<double> trial_per_member(m, 0);
      Matrix6d trial_h;
      Vector6d trial_g;
      const double trial_cost = total(photometric(trial, &trial_per_member, &trial_h, &trial_g), trial);
      if (trial_cost < cost) {
        const bool converged = cost - trial_cost < kFunctionTolerance * cost;
        out.pose = trial, cost = trial_cost, h = trial_h, g = trial_g;
        out.cost_after = trial_per_member;
        lambda = std::max(lambda * 0.3, 1e-7);
        accepted = true;
        if (converged) return out;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) break;
  }
  return out;
}

// Removes the mean of the cameras' deviations from their priors (left perturbations, camera
// axes) over each image's window of +-window/2 images (all images when window is 0): turns each
// camera about its centre by minus the window's mean rotation, then shifts it by minus the mean
// centre offset. Colour consistency barely sees cameras moving together (the colours move with
// them), so small biases (the blur of far views against near ones) accumulate there over the
// rounds; the LiDAR and the extrinsic calibration know where the cameras are as a group.
void HoldMeanDeviation(const std::vector<Rigid3d>& priors, bool rotation, bool translation, int window,
                       std::vector<Rigid3d>* cam_from_world) {
  const long n = static_cast<long>(priors.size());
  const long half = window > 0 ? window / 2 : n;
  auto window_mean = [&](const std::vector<Eigen::Vector3d>& values, long i) {
    const long first = std::max(0l, i - half), last = std::min(n - 1, i + half);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (long k = first; k <= last; ++k) mean += values[k];
    return Eigen::Vector3d(mean / double(last - first + 1));
  };
  if (rotation) {
    std::vector<Eigen::Vector3d> turns;
    for (long i = 0; i < n; ++i) {
      const Eigen::AngleAxisd turn((*cam_from_world)[i].rotation * priors[i].rotation.inverse());
      turns.push_back(turn.angle() * turn.axis());
    }
    for (long i = 0; i < n; ++i) {
      Vector6d undo = Vector6d::Zero();
      undo.head<3>() = -window_mean(turns, i);
      (*cam_from_world)[i] = PerturbCamFromWorld((*cam_from_world)[i], undo);
    }
  }
  if (translation) {
    std::vector<Eigen::Vector3d> offsets;
    for (long i = 0; i < n; ++i) {
      const Rigid3d& pose = (*cam_from_world)[i];
      offsets.push_back(pose.rotation * (pose.OriginInSource() - priors[i].OriginInSource()));
    }
    // A centre moved by -R^T mean in the world is a translation changed by +mean in camera axes.
    for (long i = 0; i < n; ++i) (*cam_from_world)[i].translation += window_mean(offsets, i);
  }
}

}  // namespace

std::string MapAlignmentOptions::Check() const {
  if (!(voxel_size > 0)) return "alignment.voxel_size must be positive";
  if (!(min_depth > 0)) return "alignment.min_depth must be positive";
  if (blur_sigmas.empty()) return "alignment.blur_sigmas needs at least one level";
  for (double s : blur_sigmas) {
    if (!(s >= 0)) return "alignment.blur_sigmas must be >= 0";
  }
  if (rounds_per_level < 1) return "alignment.rounds_per_level must be >= 1";
  if (max_iterations < 1) return "alignment.max_iterations must be >= 1";
  if (min_voxels < 1) return "alignment.min_voxels must be >= 1";
  if (hold_window < 0) return "alignment.hold_window must be >= 0 (0: all images)";
  if (!(huber > 0)) return "alignment.huber must be positive";
  if (!(prior_translation_m > 0) || !(prior_rotation_deg > 0)) return "alignment.prior_translation_m and prior_rotation_deg must be positive";
  if (!(max_translation > 0) || !(max_rotation_deg > 0)) return "alignment.max_translation and max_rotation_deg must be positive";
  return "";
}

MapAlignmentResult AlignToColouredMap(const MapAlignmentInput& input, const std::vector<Rigid3d>& cam_from_world,
                                      const MapAlignmentOptions& options) {
  const size_t n = input.images.size();
  MapAlignmentResult result;
  result.cam_from_world = cam_from_world;
  result.voxels_seen.assign(n, 0);
  std::vector<std::vector<size_t>> groups = input.groups;
  if (groups.empty()) {
    for (size_t i = 0; i < n; ++i) groups.push_back({i});
  }
  // A shot keeps its images' relative poses as the stage found them.
  std::vector<Rigid3d> from_leader(n);
  for (const std::vector<size_t>& group : groups) {
    for (size_t i : group) from_leader[i] = cam_from_world[i] * cam_from_world[group[0]].Inverse();
  }
  auto follow = [&](std::vector<Rigid3d>* poses) {
    for (const std::vector<size_t>& group : groups) {
      for (size_t i : group) (*poses)[i] = from_leader[i] * (*poses)[group[0]];
    }
  };
  const VoxelGrid grid = BuildGrid(input, options.voxel_size);
  result.map_voxels = grid.centre.size();
  const int levels = static_cast<int>(options.blur_sigmas.size());
  std::vector<double> cost_before(n, 0), cost_after(n, 0);
  Progress progress("alignment: shots aligned to the coloured map", groups.size() * levels * options.rounds_per_level);
  // Aligns every shot, from `poses`, to the map they coloured at the level's blur.
  auto align_all = [&](int level, const std::vector<Rigid3d>& poses, const MapColours& colours,
                       const MapAlignmentOptions& round_options, bool tick) {
    // The voxels in front of camera i that other images colour.
    auto candidates_of = [&](size_t i) {
      std::vector<uint32_t> candidates;
      const Eigen::Matrix3d rotation = poses[i].rotation.toRotationMatrix();
      const Camera& camera = *input.cameras[i];
      const double margin = 0.1 * std::max(camera.width, camera.height);
      const FieldOfView fov(camera, 2 * margin);
      const Eigen::Matrix3f rotation_f = rotation.cast<float>();
      const Eigen::Vector3f translation_f = poses[i].translation.cast<float>();
      const std::vector<MapColours::Share>& own = colours.own[i];
      size_t next_own = 0;  // the first own share with voxel >= v
      for (size_t v = 0; v < grid.centre.size(); ++v) {
        if (v % VoxelGrid::kChunk == 0 &&
            !fov.MayContain(grid.chunks[v / VoxelGrid::kChunk], rotation_f, translation_f, options.min_depth)) {
          v += VoxelGrid::kChunk - 1;
          continue;
        }
        if (colours.count[v] == 0) continue;
        if (!fov.Contains(rotation_f * grid.centre_f[v] + translation_f, options.min_depth)) continue;
        const Eigen::Vector3d pc = rotation * grid.centre[v] + poses[i].translation;
        const Eigen::Vector2d px = camera.ImgFromCam(pc);
        if (px.x() < -margin || px.y() < -margin || px.x() > camera.width + margin || px.y() > camera.height + margin) continue;
        uint32_t count = colours.count[v];
        while (next_own < own.size() && own[next_own].voxel < v) ++next_own;
        if (next_own < own.size() && own[next_own].voxel == v) count -= own[next_own].count;
        if (count > 0) candidates.push_back(static_cast<uint32_t>(v));
      }
      return candidates;
    };
    std::vector<ShotOutcome> outcomes(groups.size());
    ParallelFor(static_cast<long>(groups.size()), [&](long s) {
      const std::vector<size_t>& group = groups[s];
      std::vector<ShotMember> members;
      for (size_t i : group) {
        members.push_back({i, candidates_of(i), from_leader[i], Blurred(*input.images[i], options.blur_sigmas[level])});
      }
      const Rigid3d* prior = input.prior_cam_from_world.empty() ? nullptr : &input.prior_cam_from_world[group[0]];
      outcomes[s] = AlignShot(members, input, grid, colours, poses[group[0]], prior,
                              options.blur_sigmas[level], round_options);
      if (tick) progress.Tick();
    });
    return outcomes;
  };
  std::optional<MapColours> ready_colours;
  if (options.prior_start && !input.prior_cam_from_world.empty()) {
    // Whichever of the given poses and the priors the map's colours agree with better is where
    // the stage starts: the mean cost per seen voxel of each set against the map it colours.
    MapAlignmentOptions measure = options;
    measure.max_iterations = 0;
    std::vector<Rigid3d> priors = input.prior_cam_from_world;
    follow(&priors);
    double mean[2] = {0, 0};
    for (int k : {0, 1}) {
      const std::vector<Rigid3d>& poses = k == 0 ? result.cam_from_world : priors;
      MapColours colours = ColourMap(input, grid, options.blur_sigmas[0], poses, options);
      const std::vector<ShotOutcome> outcomes = align_all(0, poses, colours, measure, false);
      size_t counted = 0;
      for (size_t s = 0; s < groups.size(); ++s) {
        for (size_t j = 0; j < groups[s].size(); ++j) {
          if (outcomes[s].visible[j] < size_t(options.min_voxels)) continue;
          mean[k] += outcomes[s].cost_before[j];
          ++counted;
        }
      }
      if (counted > 0) mean[k] /= counted;
      // The priors' map is the first round's when they win (one map held at a time: each is
      // tens of MB; the given poses' is coloured again when they win).
      if (k == 1 && mean[1] < mean[0]) ready_colours = std::move(colours);
    }
    result.start_compared = true;
    result.start_cost_given = mean[0], result.start_cost_prior = mean[1];
    if (mean[1] < mean[0]) {
      result.cam_from_world = priors;
      result.started_at_prior = true;
    }
  }
  for (int level = 0; level < levels; ++level) {
    for (int round = 0; round < options.rounds_per_level; ++round) {
      if (!ready_colours) ready_colours = ColourMap(input, grid, options.blur_sigmas[level], result.cam_from_world, options);
      const std::vector<ShotOutcome> outcomes = align_all(level, result.cam_from_world, *ready_colours, options, true);
      ready_colours.reset();
      for (size_t s = 0; s < groups.size(); ++s) {
        result.cam_from_world[groups[s][0]] = outcomes[s].pose;
        result.iterations += outcomes[s].iterations;
        for (size_t k = 0; k < groups[s].size(); ++k) {
          const size_t i = groups[s][k];
          result.voxels_seen[i] = outcomes[s].visible[k];
          if (level == levels - 1 && round == 0) cost_before[i] = outcomes[s].cost_before[k];
          if (level == levels - 1) cost_after[i] = outcomes[s].cost_after[k];
        }
      }
      if (!input.prior_cam_from_world.empty()) {
        // Over the shots' leaders: a rigid shot's other images follow.
        std::vector<Rigid3d> leader_priors, leaders;
        for (const std::vector<size_t>& group : groups) {
          leader_priors.push_back(input.prior_cam_from_world[group[0]]);
          leaders.push_back(result.cam_from_world[group[0]]);
        }
        HoldMeanDeviation(leader_priors, options.hold_mean_rotation, options.hold_mean_translation, options.hold_window,
                          &leaders);
        for (size_t s = 0; s < groups.size(); ++s) result.cam_from_world[groups[s][0]] = leaders[s];
      }
      follow(&result.cam_from_world);
    }
  }
  // A shot is judged and kept as one: its largest motion, and none of its images seeing enough.
  double before = 0, after = 0;
  size_t counted = 0;
  for (const std::vector<size_t>& group : groups) {
    bool too_far = false, seen = false;
    for (size_t i : group) {
      const Rigid3d& start = cam_from_world[i];
      const Rigid3d& end = result.cam_from_world[i];
      too_far = too_far || (end.OriginInSource() - start.OriginInSource()).norm() > options.max_translation ||
                RotationDifferenceDeg(end.rotation, start.rotation) > options.max_rotation_deg;
      seen = seen || result.voxels_seen[i] >= size_t(options.min_voxels);
    }
    for (size_t i : group) {
      if (too_far || !seen) {
        result.cam_from_world[i] = cam_from_world[i];
        result.kept_at_input.push_back(i);
      } else if (result.voxels_seen[i] >= size_t(options.min_voxels)) {
        before += cost_before[i], after += cost_after[i];
        ++counted;
      }
    }
  }
  std::sort(result.kept_at_input.begin(), result.kept_at_input.end());
  for (size_t i = 0; i < n; ++i) {
    result.moved_m.push_back((result.cam_from_world[i].OriginInSource() - cam_from_world[i].OriginInSource()).norm());
    result.turned_deg.push_back(RotationDifferenceDeg(result.cam_from_world[i].rotation, cam_from_world[i].rotation));
  }
  if (counted > 0) result.cost_before = before / counted, result.cost_after = after / counted;
  return result;
}

}  // namespace lvba
