# Core: utilities, geometry, camera models and the scene model.
add_library(lvba_core
  util/error.cc
  util/atomic_file.cc
  util/text_lines.cc
  util/nearest_name.cc
  util/file_list.cc
  util/progress.cc
  util/atomic_directory.cc
  util/output_folder.cc
  util/peak_memory.cc
  util/run_log.cc
  util/process_pool.cc
  util/parallel_for.cc
  util/readable_file.cc
  util/termination.cc
  util/output_lock.cc
  geometry/pose_noise.cc
  geometry/rigid3.cc
  geometry/timed_pose.cc
  geometry/twist.cc
  camera/camera_model.cc
  scene/camera.cc
  scene/reconstruction.cc
  image/image.cc
)
target_include_directories(lvba_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvba_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE nlohmann_json::nlohmann_json)

# Images (OpenCV stays inside image_io.cc).
add_library(lvba_image image/image_io.cc)
target_link_libraries(lvba_image PUBLIC lvba_core PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)

# Datasets: the rig, frames and poses of every input format, and frame selection.
add_library(lvba_dataset
  dataset/dataset.cc
  dataset/dataset_loader.cc
  dataset/fastlivo2.cc
  dataset/frame_cache.cc
  dataset/frame_scan.cc
  dataset/folder_format.cc
  dataset/kitti_calib.cc
  dataset/kitti_odometry.cc
  dataset/kitti_raw.cc
  dataset/ros_image.cc
  dataset/ros_message_definition.cc
  dataset/ros_point_cloud.cc
  dataset/rosbag_dataset.cc
)
target_link_libraries(lvba_dataset PUBLIC lvba_core lvba_lidar PRIVATE lvba_image yaml-cpp nlohmann_json::nlohmann_json
                      opencv_core opencv_imgproc opencv_imgcodecs)  # dataset.h uses lidar/
# ROS1 bags (rosbag_dataset.cc only): Debian's rosbag_storage and the message headers; its bag.h
# includes the ROS 2 pluginlib, whose headers live one folder deeper than usual.
target_include_directories(lvba_dataset SYSTEM PRIVATE ${LVBA_ROS_INCLUDE_DIRS})
target_link_libraries(lvba_dataset PRIVATE ${LVBA_ROS_LIBRARIES})

# The rig simulator (scene, textures, trajectories, sensors) with ground truth.
add_library(lvba_simulator
  simulator/lidar_model.cc
  simulator/scene.cc
  simulator/simulator.cc
  simulator/texture.cc
  simulator/world_builder.cc
)
target_link_libraries(lvba_simulator PUBLIC lvba_core PRIVATE lvba_dataset lvba_lidar lvba_image OpenMP::OpenMP_CXX)

# The paper's colorize-and-render evaluation, pose and exposure metrics.
add_library(lvba_evaluation
  evaluation/eval_dump.cc
  evaluation/evaluator.cc
  evaluation/shot_windows.cc
  evaluation/image_metrics.cc
  evaluation/map_renderer.cc
  evaluation/pose_metrics.cc
  evaluation/radiance_map.cc
)
target_link_libraries(lvba_evaluation PUBLIC lvba_core lvba_dataset PRIVATE lvba_lidar lvba_image
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)

# Image pyramids (core types only, no OpenCV).
target_sources(lvba_image PRIVATE image/image_pyramid.cc image/gaussian_blur.cc image/undistort.cc)

# Stage 2: photometric visual BA (scene points, visibility, cost, adjuster, coarse to fine).
add_library(lvba_visual
  visual/correction_evidence.cc
  visual/direct_solver.cc
  visual/photometric_cost.cc
  visual/photometric_noise.cc
  visual/plane_support.cc
  visual/pose_manifold.cc
  visual/pose_prior.cc
  visual/rig_shots.cc
  visual/scene_points.cc
  visual/visual_ba.cc
  visual/visual_ba_options.cc
  visual/map_alignment.cc
)
target_link_libraries(lvba_visual PUBLIC lvba_core lvba_lidar lvba_image Ceres::ceres PRIVATE OpenMP::OpenMP_CXX)

# Pipeline stages on a Dataset.
add_library(lvba_pipeline
  pipeline/lidar_stage.cc
  pipeline/pipeline.cc
  pipeline/run_config.cc
  pipeline/run_html_report.cc
  pipeline/run_options.cc
  pipeline/run_outputs.cc
  pipeline/map_output.cc
  pipeline/trainer_outputs.cc
  pipeline/run_report.cc
  pipeline/run_steps.cc
  pipeline/chunk_plan.cc
  pipeline/chunk_merge.cc
  pipeline/chunk_hierarchy.cc
  pipeline/chunk_extrinsic.cc
  pipeline/chunked_run.cc
  pipeline/visual_stage.cc
  pipeline/alignment_stage.cc
)
target_link_libraries(lvba_pipeline PUBLIC lvba_core lvba_dataset lvba_lidar lvba_visual lvba_evaluation PRIVATE lvba_image
                      lvba_colmap_io yaml-cpp nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)

# Interop with Colmap-PCD (frames, map export, result import).
add_library(lvba_interop
  interop/colmap_pcd_export.cc
  interop/colmap_pcd_frames.cc
  interop/colmap_pcd_import.cc
)
target_link_libraries(lvba_interop PUBLIC lvba_core lvba_dataset PRIVATE lvba_lidar OpenMP::OpenMP_CXX)

# The command-line front end; main.cc only dispatches.
add_library(lvba_cli
  cli/commands.cc
  cli/dataset_args.cc
  cli/output_args.cc
  cli/interop_commands.cc
  cli/model_commands.cc
  cli/run_commands.cc
)
target_compile_definitions(lvba_cli PRIVATE LVBA_VERSION="${PROJECT_VERSION}")
target_link_libraries(lvba_cli PUBLIC lvba_core lvba_colmap_io lvba_dataset lvba_simulator lvba_evaluation lvba_pipeline lvba_interop
                      nlohmann_json::nlohmann_json CLI11::CLI11 OpenMP::OpenMP_CXX)
