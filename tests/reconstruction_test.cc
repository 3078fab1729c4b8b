#include <gtest/gtest.h>

#include "scene/reconstruction.h"
#include "support/random_reconstruction.h"

namespace lvba {
namespace {

Reconstruction TwoImageModel() {
  Reconstruction rec;
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 500, 320, 240};
  rec.AddCamera(camera);
  for (image_t id : {5u, 2u}) {
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id) + ".png";
    image.camera_id = 1;
    image.points2D.resize(3);
    rec.AddImage(image);
  }
  return rec;
}

TEST(Reconstruction, AddPoint3DLinksObservations) {
  Reconstruction rec = TwoImageModel();
  Point3D point;
  point.track = {{5, 1}, {2, 0}};
  const point3D_t id = rec.AddPoint3D(point);
  EXPECT_EQ(rec.GetImage(5).points2D[1].point3D_id, id);
  EXPECT_EQ(rec.GetImage(2).points2D[0].point3D_id, id);
  EXPECT_FALSE(rec.GetImage(2).points2D[1].HasPoint3D());
  EXPECT_EQ(rec.NumObservations(), 2u);
  EXPECT_DOUBLE_EQ(rec.MeanTrackLength(), 2.0);
  EXPECT_DOUBLE_EQ(rec.MeanObservationsPerImage(), 1.0);
  EXPECT_EQ(rec.Validate(), "");
  EXPECT_EQ(rec.FindImageWithName("img2.png")->image_id, 2u);
  EXPECT_EQ(rec.FindImageWithName("nope.png"), nullptr);
}

TEST(Reconstruction, ValidateCatchesBrokenReferences) {
  {
    Reconstruction rec = TwoImageModel();
    Point3D point;
    point.track = {{9, 0}};
    rec.InsertPoint3D(1, point);
    EXPECT_NE(rec.Validate().find("missing image 9"), std::string::npos) << rec.Validate();
  }
  {
    Reconstruction rec = TwoImageModel();
    Point3D point;
    point.track = {{5, 7}};
    rec.InsertPoint3D(1, point);
    EXPECT_NE(rec.Validate().find("point2D 7"), std::string::npos) << rec.Validate();
  }
  {
    Reconstruction rec = TwoImageModel();
    rec.GetImage(5).points2D[0].point3D_id = 42;
    EXPECT_NE(rec.Validate().find("missing point3D 42"), std::string::npos) << rec.Validate();
  }
  {
    Reconstruction rec = TwoImageModel();
    Point3D point;
    point.track = {{5, 0}};
    rec.InsertPoint3D(1, point);  // inserted as read: no back link
    EXPECT_NE(rec.Validate().find("does not point back"), std::string::npos) << rec.Validate();
  }
}

TEST(Reconstruction, RandomReconstructionsAreConsistent) {
  for (uint32_t seed = 0; seed < 20; ++seed) {
    const Reconstruction rec = testing::MakeRandomReconstruction(seed);
    EXPECT_EQ(rec.Validate(), "") << "seed " << seed;
    EXPECT_GT(rec.NumObservations(), 0u);
  }
}

}  // namespace
}  // namespace lvba
