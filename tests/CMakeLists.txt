include(GoogleTest)

add_library(lvba_test_support
  support/random_reconstruction.cc
  support/run_command.cc
  support/temp_dir.cc
)
target_include_directories(lvba_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lvba_test_support PUBLIC lvba_core)

# One executable per area keeps link time low on 2 cores.
function(lvba_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lvba_test_support lvba_colmap_io SQLite::SQLite3
                        GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "LVBA_DATA_DIR=$ENV{LVBA_DATA_DIR}")
endfunction()

lvba_add_test(core_tests geometry_test.cc camera_model_test.cc reconstruction_test.cc)
lvba_add_test(colmap_io_tests model_io_test.cc database_test.cc)
lvba_add_test(colmap_interop_tests colmap_interop_test.cc)
lvba_add_test(cli_tests cli_test.cc)
target_compile_definitions(cli_tests PRIVATE LVBA_BINARY="$<TARGET_FILE:lvba>")
add_dependencies(cli_tests lvba)
