#include "scene/reconstruction.h"

#include <cassert>

namespace lvba {

size_t Image::NumObservations() const {
  size_t n = 0;
  for (const Point2D& p : points2D) n += p.HasPoint3D() ? 1 : 0;
  return n;
}

const Image* Reconstruction::FindImageWithName(const std::string& name) const {
  for (const auto& [id, image] : images_) {
    if (image.name == name) return &image;
  }
  return nullptr;
}

void Reconstruction::AddCamera(Camera camera) {
  const camera_t id = camera.camera_id;
  const bool inserted = cameras_.emplace(id, std::move(camera)).second;
  assert(inserted && "duplicate camera id");
  (void)inserted;
}

void Reconstruction::AddImage(Image image) {
  const image_t id = image.image_id;
  const bool inserted = images_.emplace(id, std::move(image)).second;
  assert(inserted && "duplicate image id");
  (void)inserted;
}

point3D_t Reconstruction::AddPoint3D(Point3D point) {
  const point3D_t id = next_point3D_id_;
  for (const TrackElement& el : point.track) {
    images_.at(el.image_id).points2D.at(el.point2D_idx).point3D_id = id;
  }
  InsertPoint3D(id, std::move(point));
  return id;
}

void Reconstruction::InsertPoint3D(point3D_t id, Point3D point) {
  const bool inserted = points3D_.emplace(id, std::move(point)).second;
  assert(inserted && "duplicate point3D id");
  (void)inserted;
  if (id >= next_point3D_id_) next_point3D_id_ = id + 1;
}

size_t Reconstruction::NumObservations() const {
  size_t n = 0;
  for (const auto& [id, point] : points3D_) n += point.track.size();
  return n;
}

double Reconstruction::MeanTrackLength() const {
  return points3D_.empty() ? 0.0 : static_cast<double>(NumObservations()) / points3D_.size();
}

double Reconstruction::MeanObservationsPerImage() const {
  return images_.empty() ? 0.0 : static_cast<double>(NumObservations()) / images_.size();
}

std::string Reconstruction::Validate() const {
  for (const auto& [id, image] : images_) {
    if (!ExistsCamera(image.camera_id)) {
      return "image " + std::to_string(id) + " refers to missing camera " +
             std::to_string(image.camera_id);
    }
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      const point3D_t p = image.points2D[i].point3D_id;
      if (p == kInvalidPoint3DId) continue;
      auto it = points3D_.find(p);
      if (it == points3D_.end()) {
        return "image " + std::to_string(id) + " point2D " + std::to_string(i) +
               " refers to missing point3D " + std::to_string(p);
      }
      bool found = false;
      for (const TrackElement& el : it->second.track) {
        found = found || (el.image_id == id && el.point2D_idx == i);
      }
      if (!found) {
        return "image " + std::to_string(id) + " point2D " + std::to_string(i) +
               " is not in the track of point3D " + std::to_string(p);
      }
    }
  }
  for (const auto& [id, point] : points3D_) {
    for (const TrackElement& el : point.track) {
      auto it = images_.find(el.image_id);
      if (it == images_.end()) {
        return "point3D " + std::to_string(id) + " track refers to missing image " +
               std::to_string(el.image_id);
      }
      if (el.point2D_idx >= it->second.points2D.size()) {
        return "point3D " + std::to_string(id) + " track refers to point2D " +
               std::to_string(el.point2D_idx) + " of image " + std::to_string(el.image_id) +
               ", which has " + std::to_string(it->second.points2D.size());
      }
      if (it->second.points2D[el.point2D_idx].point3D_id != id) {
        return "point3D " + std::to_string(id) + " track element (" +
               std::to_string(el.image_id) + ", " + std::to_string(el.point2D_idx) +
               ") does not point back at it";
      }
    }
  }
  return "";
}

}  // namespace lvba
