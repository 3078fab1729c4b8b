#pragma once
// A sparse model mirroring COLMAP's Reconstruction: cameras, registered images and 3D points with
// tracks. Containers are ordered by id so writers and reports are deterministic.

#include <map>
#include <string>

#include "scene/camera.h"
#include "scene/image.h"
#include "scene/point3d.h"

namespace lvba {

class Reconstruction {
 public:
  const std::map<camera_t, Camera>& Cameras() const { return cameras_; }
  const std::map<image_t, Image>& Images() const { return images_; }
  const std::map<point3D_t, Point3D>& Points3D() const { return points3D_; }

  const Camera& GetCamera(camera_t id) const { return cameras_.at(id); }
  const Image& GetImage(image_t id) const { return images_.at(id); }
  Image& GetImage(image_t id) { return images_.at(id); }
  const Point3D& GetPoint3D(point3D_t id) const { return points3D_.at(id); }
  Point3D& GetPoint3D(point3D_t id) { return points3D_.at(id); }
  bool ExistsCamera(camera_t id) const { return cameras_.count(id) > 0; }
  bool ExistsImage(image_t id) const { return images_.count(id) > 0; }
  bool ExistsPoint3D(point3D_t id) const { return points3D_.count(id) > 0; }
  // nullptr when no image has that name.
  const Image* FindImageWithName(const std::string& name) const;

  // Insert as given (ids chosen by the caller, e.g. the database's). Assert on duplicate ids.
  void AddCamera(Camera camera);
  void AddImage(Image image);
  // Inserts a point with the next free id and links every track element's 2D point to it.
  point3D_t AddPoint3D(Point3D point);
  // Inserts with a given id, as read from a file: links are taken as the file states them.
  void InsertPoint3D(point3D_t id, Point3D point);

  size_t NumObservations() const;
  double MeanTrackLength() const;
  double MeanObservationsPerImage() const;

  // Empty when every reference resolves: each image's camera exists, each track element names an
  // existing image and 2D point that points back at this 3D point, and vice versa. Else the first
  // inconsistency found.
  std::string Validate() const;

 private:
  std::map<camera_t, Camera> cameras_;
  std::map<image_t, Image> images_;
  std::map<point3D_t, Point3D> points3D_;
  point3D_t next_point3D_id_ = 1;
};

}  // namespace lvba
