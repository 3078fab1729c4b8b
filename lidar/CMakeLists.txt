# LiDAR side: scans and their files (voxel map, LiDAR BA and the visibility map follow).
add_library(lvba_lidar
  camera_pose_update.cc
  lidar_ba.cc
  scan_normal_equations.cc
  plane_cost.cc
  plane_points.cc
  plane_voxel_map.cc
  point_cloud_formats.cc
  point_cluster.cc
  scan_io.cc
  sweep_deskew.cc
  visibility_map.cc
)
target_include_directories(lvba_lidar PUBLIC ${PROJECT_SOURCE_DIR})
# CHOLMOD (SuiteSparse, which Ceres uses too): the LiDAR BA's sparse normal equations.
find_path(LVBA_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(LVBA_CHOLMOD_LIB cholmod REQUIRED)
target_include_directories(lvba_lidar PRIVATE ${LVBA_CHOLMOD_INCLUDE})
target_link_libraries(lvba_lidar PUBLIC lvba_core OpenMP::OpenMP_CXX PRIVATE ${LVBA_CHOLMOD_LIB})
