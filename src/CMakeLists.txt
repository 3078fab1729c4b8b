# Core: utilities, geometry, camera models and the scene model.
add_library(lvba_core
  util/error.cc
  util/atomic_file.cc
  util/text_lines.cc
  geometry/rigid3.cc
  geometry/timed_pose.cc
  camera/camera_model.cc
  scene/camera.cc
  scene/reconstruction.cc
)
target_include_directories(lvba_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvba_core PUBLIC Eigen3::Eigen)

# The command-line front end; main.cc only dispatches.
add_library(lvba_cli
  cli/commands.cc
)
target_link_libraries(lvba_cli PUBLIC lvba_core lvba_colmap_io CLI11::CLI11)
