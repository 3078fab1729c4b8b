include(GoogleTest)

add_library(lvba_test_support
  support/random_reconstruction.cc
  support/run_command.cc
  support/temp_dir.cc
  support/data_dir.cc
  support/simulated_dataset.cc
)
target_compile_definitions(lvba_test_support PRIVATE
  LVBA_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
target_include_directories(lvba_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvba_test_support PUBLIC lvba_core lvba_dataset lvba_simulator)
# Support that runs pipeline stages, for the suites that link the pipeline anyway.
add_library(lvba_test_pipeline_support support/visual_street.cc)
target_link_libraries(lvba_test_pipeline_support PUBLIC lvba_test_support lvba_pipeline)

# One executable per area keeps link time low on 2 cores. `label` is the executable's ctest label:
# unit (no data, no binaries, seconds each: `scripts/test.sh --quick`), integration (whole runs,
# the CLI, scripts, the real colmap binary) or data (the shared KITTI drive).
# Each test has a TIMEOUT that catches a hang, not a slow machine: about ten times the slowest
# test of its label on 2 cores (unit 14 s, integration and data 139 s: build/Testing/Temporary/
# CTestCostData.txt), and five times that under the sanitizers (their slowest test, the 60-frame
# loop, took 3125 s).
if(LVBA_SANITIZE)
  set(LVBA_TEST_TIMEOUT_FACTOR 5)
else()
  set(LVBA_TEST_TIMEOUT_FACTOR 1)
endif()
function(lvba_add_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lvba_test_support lvba_colmap_io lvba_dataset lvba_lidar
                        lvba_image lvba_simulator lvba_evaluation nlohmann_json::nlohmann_json SQLite::SQLite3
                        GTest::gtest_main)
  if(label STREQUAL "unit")
    math(EXPR timeout "300 * ${LVBA_TEST_TIMEOUT_FACTOR}")
  else()
    math(EXPR timeout "1500 * ${LVBA_TEST_TIMEOUT_FACTOR}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label} TIMEOUT ${timeout})
endfunction()

# The fuzz targets' bodies: run by libFuzzer (tests/fuzz, LVBA_FUZZ=ON) and, on seeds, regression
# inputs and fixed mutations, by fuzz_regression_tests in every build.
add_library(lvba_fuzz_targets fuzz/fuzz_targets.cc)
target_link_libraries(lvba_fuzz_targets PUBLIC lvba_test_support lvba_colmap_io lvba_dataset lvba_lidar lvba_pipeline)
if(LVBA_FUZZ)
  add_subdirectory(fuzz)
endif()

# Every input kind broken every way, through the binary (tests/fault_matrix_test.cc; a minute: declared
# early so that ctest starts it early).
lvba_add_test(fault_matrix_tests integration fault_matrix_test.cc)
target_compile_definitions(fault_matrix_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>"
                           LVBA_WRITE_TEST_BAG="$<TARGET_FILE:lvba_write_test_bag>")
add_dependencies(fault_matrix_tests lvba lvba_write_test_bag)
lvba_add_test(core_tests unit geometry_test.cc camera_model_test.cc reconstruction_test.cc parallel_for_test.cc)
lvba_add_test(colmap_io_tests unit model_io_test.cc database_test.cc)
lvba_add_test(colmap_interop_tests integration colmap_interop_test.cc)
lvba_add_test(cli_tests integration cli_test.cc output_folder_test.cc)
target_compile_definitions(cli_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>")
add_dependencies(cli_tests lvba)
lvba_add_test(dataset_tests unit dataset_test.cc frame_cache_test.cc kitti_odometry_test.cc fastlivo2_test.cc ros_messages_test.cc)
# OpenCV writes the grey / 16-bit / resized images the loader must handle.
target_link_libraries(dataset_tests PRIVATE opencv_core opencv_imgcodecs opencv_imgproc)
lvba_add_test(simulator_tests integration simulator_test.cc)
lvba_add_test(kitti_raw_tests data kitti_raw_test.cc)
lvba_add_test(kitti_eval_tests data kitti_eval_test.cc kitti_lidar_ba_test.cc kitti_run_test.cc kitti_rig_test.cc)
target_link_libraries(kitti_eval_tests PRIVATE lvba_pipeline)
target_compile_definitions(kitti_eval_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>")
add_dependencies(kitti_eval_tests lvba)
lvba_add_test(evaluation_tests unit evaluation_test.cc image_metrics_test.cc map_renderer_test.cc)
# PCL's writers are the reference for our PCD/PLY readers (PCL only in this test).
lvba_add_test(point_cloud_format_tests unit point_cloud_formats_test.cc)
target_link_libraries(point_cloud_format_tests PRIVATE ${PCL_LIBRARIES})
target_include_directories(point_cloud_format_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(point_cloud_format_tests PRIVATE ${PCL_DEFINITIONS})
lvba_add_test(lidar_ba_tests unit lidar_ba_test.cc scan_normal_equations_test.cc sweep_deskew_test.cc)
target_link_libraries(lidar_ba_tests PRIVATE lvba_pipeline)
lvba_add_test(visual_tests unit direct_solver_test.cc photometric_cost_test.cc photometric_noise_test.cc pose_prior_test.cc
              rig_shots_test.cc)
# Ceres' manifold invariant checks (ceres/manifold_test_utils.h) are gmock matchers.
target_link_libraries(visual_tests PRIVATE GTest::gmock)
target_link_libraries(visual_tests PRIVATE lvba_visual lvba_pipeline lvba_test_pipeline_support)
# Whole visual BA runs on simulated streets (tens of seconds each).
lvba_add_test(visual_ba_tests integration photometric_adjuster_test.cc visual_ba_test.cc visual_rig_error_test.cc visual_loop_test.cc
              visual_rig_test.cc map_alignment_test.cc)
target_link_libraries(visual_ba_tests PRIVATE lvba_visual lvba_pipeline lvba_test_pipeline_support)
lvba_add_test(run_tests integration run_test.cc run_faults_test.cc run_signals_test.cc degenerate_scene_test.cc
              trainer_outputs_test.cc)
target_link_libraries(run_tests PRIVATE lvba_pipeline)
target_compile_definitions(run_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>")
add_dependencies(run_tests lvba)
lvba_add_test(colmap_pcd_tests integration colmap_pcd_test.cc)
target_link_libraries(colmap_pcd_tests PRIVATE lvba_interop)
target_compile_definitions(colmap_pcd_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>")
add_dependencies(colmap_pcd_tests lvba)
lvba_add_test(scripts_tests integration scripts_test.cc)
target_compile_definitions(scripts_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>" LVBA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(scripts_tests lvba)
target_compile_definitions(run_tests PRIVATE LVBA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lvba_add_test(fuzz_regression_tests unit fuzz_regression_test.cc)
target_link_libraries(fuzz_regression_tests PRIVATE lvba_fuzz_targets)
target_compile_definitions(fuzz_regression_tests PRIVATE LVBA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lvba_add_test(chunked_run_tests integration chunked_run_test.cc)
target_link_libraries(chunked_run_tests PRIVATE lvba_pipeline)
target_compile_definitions(chunked_run_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>" LVBA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(chunked_run_tests lvba)

# Bags of every message kind and time convention, written by rosbag_storage's writer.
add_executable(lvba_write_test_bag tools/write_test_bag.cc)
target_link_libraries(lvba_write_test_bag PRIVATE lvba_dataset lvba_lidar lvba_image opencv_core opencv_imgcodecs
                      opencv_imgproc ${LVBA_ROS_LIBRARIES})
target_include_directories(lvba_write_test_bag SYSTEM PRIVATE ${LVBA_ROS_INCLUDE_DIRS})
lvba_add_test(rosbag_tests integration rosbag_test.cc)
target_compile_definitions(rosbag_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>"
                           LVBA_WRITE_TEST_BAG="$<TARGET_FILE:lvba_write_test_bag>")
add_dependencies(rosbag_tests lvba lvba_write_test_bag)
lvba_add_test(kitti_rosbag_tests data kitti_rosbag_test.cc)
target_compile_definitions(kitti_rosbag_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>"
                           LVBA_WRITE_TEST_BAG="$<TARGET_FILE:lvba_write_test_bag>")
add_dependencies(kitti_rosbag_tests lvba lvba_write_test_bag)
# A single-node Slurm cluster of the test's own runs scripts/slurm/ (slurm-wlm and munge).
lvba_add_test(slurm_tests integration slurm_test.cc)
target_compile_definitions(slurm_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>" LVBA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(slurm_tests lvba)

