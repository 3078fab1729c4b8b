#include "simulator/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lvba {

int Scene::AddMaterial(const Material& material) {
  materials.push_back(material);
  return static_cast<int>(materials.size()) - 1;
}

void Scene::AddWall(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double z_min, double z_max, int material) {
  const Eigen::Vector2d d = to - from;
  Quad q;
  // u runs from `to` back to `from` and v up, so the normal u x v points left of from -> to.
  q.origin = Eigen::Vector3d(to.x(), to.y(), z_min);
  q.u_axis = Eigen::Vector3d(-d.x(), -d.y(), 0).normalized();
  q.v_axis = Eigen::Vector3d::UnitZ();
  q.u_length = d.norm();
  q.v_length = z_max - z_min;
  q.material = material;
  quads.push_back(q);
}

void Scene::AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int material) {
  // Each face runs so that its left, the facing side, is outside the box.
  AddWall({hi.x(), lo.y()}, {lo.x(), lo.y()}, lo.z(), hi.z(), material);  // faces -y
  AddWall({hi.x(), hi.y()}, {hi.x(), lo.y()}, lo.z(), hi.z(), material);  // faces +x
  AddWall({lo.x(), hi.y()}, {hi.x(), hi.y()}, lo.z(), hi.z(), material);  // faces +y
  AddWall({lo.x(), lo.y()}, {lo.x(), hi.y()}, lo.z(), hi.z(), material);  // faces -x
  Quad top;
  top.origin = Eigen::Vector3d(lo.x(), lo.y(), hi.z());
  top.u_axis = Eigen::Vector3d::UnitX();
  top.v_axis = Eigen::Vector3d::UnitY();
  top.u_length = hi.x() - lo.x();
  top.v_length = hi.y() - lo.y();
  top.material = material;
  quads.push_back(top);
}

Eigen::Vector3f Scene::Shade(const Material& material, double s, double t, const Eigen::Vector3d& normal) const {
  const Eigen::Vector3f albedo = material.texture < 0
                                     ? material.flat_color
                                     : textures[material.texture]->Lookup(s + material.texture_offset.x(),
                                                                          t + material.texture_offset.y());
  // A fixed sun: faces differ in brightness, independent of the viewer.
  static const Eigen::Vector3d kSun = Eigen::Vector3d(0.4, 0.3, 0.87).normalized();
  const float light = static_cast<float>(0.65 + 0.35 * std::abs(normal.dot(kSun)));
  return albedo * light;
}

void Scene::Finalize() {
  quad_normals_.clear();
  for (const Quad& q : quads) quad_normals_.push_back(q.u_axis.cross(q.v_axis));
  const int n = static_cast<int>(quads.size() + cylinders.size());
  std::vector<Eigen::Vector3d> lo(n), hi(n);
  for (int p = 0; p < n; ++p) {
    if (p < static_cast<int>(quads.size())) {
      const Quad& q = quads[p];
      const Eigen::Vector3d corners[4] = {q.origin, q.origin + q.u_length * q.u_axis, q.origin + q.v_length * q.v_axis,
                                          q.origin + q.u_length * q.u_axis + q.v_length * q.v_axis};
      lo[p] = hi[p] = corners[0];
      for (const auto& c : corners) lo[p] = lo[p].cwiseMin(c), hi[p] = hi[p].cwiseMax(c);
    } else {
      const Cylinder& c = cylinders[p - quads.size()];
      lo[p] = Eigen::Vector3d(c.center_xy.x() - c.radius, c.center_xy.y() - c.radius, c.z_min);
      hi[p] = Eigen::Vector3d(c.center_xy.x() + c.radius, c.center_xy.y() + c.radius, c.z_max);
    }
    lo[p] -= Eigen::Vector3d::Constant(1e-6);
    hi[p] += Eigen::Vector3d::Constant(1e-6);
  }
  order_.resize(n);
  for (int p = 0; p < n; ++p) order_[p] = p;
  nodes_.clear();
  if (n > 0) BuildNode(0, n, &lo, &hi);
}

int Scene::BuildNode(int first, int count, std::vector<Eigen::Vector3d>* lo, std::vector<Eigen::Vector3d>* hi) {
  Node node;
  node.lo = (*lo)[order_[first]];
  node.hi = (*hi)[order_[first]];
  for (int i = first; i < first + count; ++i) {
    node.lo = node.lo.cwiseMin((*lo)[order_[i]]);
    node.hi = node.hi.cwiseMax((*hi)[order_[i]]);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split along the widest axis of the box centres.
  int axis;
  (node.hi - node.lo).maxCoeff(&axis);
  std::sort(order_.begin() + first, order_.begin() + first + count, [&](int a, int b) {
    return (*lo)[a][axis] + (*hi)[a][axis] < (*lo)[b][axis] + (*hi)[b][axis];
  });
  const int half = count / 2;
  const int left = BuildNode(first, half, lo, hi);
  const int right = BuildNode(first + half, count - half, lo, hi);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

double Scene::IntersectPrimitive(int p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double best, double* s,
                                 double* t) const {
  constexpr double kMiss = std::numeric_limits<double>::infinity();
  if (p < static_cast<int>(quads.size())) {
    const Quad& q = quads[p];
    const Eigen::Vector3d& n = quad_normals_[p];
    const double denom = n.dot(d);
    if (std::abs(denom) < 1e-12) return kMiss;
    const double dist = n.dot(q.origin - o) / denom;
    if (dist <= 1e-6 || dist >= best) return kMiss;
    const Eigen::Vector3d local = o + dist * d - q.origin;
    *s = local.dot(q.u_axis);
    *t = local.dot(q.v_axis);
    if (*s < 0 || *t < 0 || *s > q.u_length || *t > q.v_length) return kMiss;
    return dist;
  }
  const Cylinder& c = cylinders[p - quads.size()];
  const Eigen::Vector2d oc(o.x() - c.center_xy.x(), o.y() - c.center_xy.y());
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-12) return kMiss;
  const double b = oc.x() * d.x() + oc.y() * d.y();
  const double disc = b * b - a * (oc.squaredNorm() - c.radius * c.radius);
  if (disc < 0) return kMiss;
  const double dist = (-b - std::sqrt(disc)) / a;
  if (dist <= 1e-6 || dist >= best) return kMiss;
  const double z = o.z() + dist * d.z();
  if (z < c.z_min || z > c.z_max) return kMiss;
  const Eigen::Vector2d p2(oc.x() + dist * d.x(), oc.y() + dist * d.y());
  *s = std::atan2(p2.y(), p2.x()) * c.radius + M_PI * c.radius;
  *t = z;
  return dist;
}

bool Scene::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_distance, RayHit* hit) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  double best = max_distance, best_s = 0, best_t = 0;
  int best_primitive = -1;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    // Slab test against the node's box, pruned by the best hit so far.
    const Eigen::Vector3d t0 = (node.lo - o).cwiseProduct(inv), t1 = (node.hi - o).cwiseProduct(inv);
    const double enter = t0.cwiseMin(t1).maxCoeff(), leave = t0.cwiseMax(t1).minCoeff();
    if (!(enter <= leave) || leave < 0 || enter > best) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        double s, t;
        const double dist = IntersectPrimitive(order_[i], o, d, best, &s, &t);
        if (dist < best) best = dist, best_s = s, best_t = t, best_primitive = order_[i];
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  if (best_primitive < 0) return false;
  hit->distance = best;
  hit->point = o + best * d;
  if (best_primitive < static_cast<int>(quads.size())) {
    hit->normal = quad_normals_[best_primitive];
    hit->radiance = Shade(materials[quads[best_primitive].material], best_s, best_t, hit->normal);
  } else {
    const Cylinder& c = cylinders[best_primitive - quads.size()];
    hit->normal = Eigen::Vector3d(hit->point.x() - c.center_xy.x(), hit->point.y() - c.center_xy.y(), 0).normalized();
    hit->radiance = Shade(materials[c.material], best_s, best_t, hit->normal);
  }
  return true;
}

Eigen::Vector3f Scene::Sky(const Eigen::Vector3d& direction) const {
  const float up = static_cast<float>(std::max(0.0, direction.z()));
  return Eigen::Vector3f(0.55f, 0.65f, 0.75f) + up * Eigen::Vector3f(-0.15f, -0.1f, 0.0f);
}

}  // namespace lvba
