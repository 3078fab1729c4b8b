# LiDAR side: scans and their files (voxel map, LiDAR BA and the visibility map follow).
add_library(lvba_lidar
  point_cloud_formats.cc
  scan_io.cc
)
target_include_directories(lvba_lidar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lvba_lidar PUBLIC lvba_core)
