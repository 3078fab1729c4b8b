# lvba: LiDAR-Visual Bundle Adjustment (Li et al. 2024), a COLMAP-integrated extension.
cmake_minimum_required(VERSION 3.18)
# Debian 12's PCL pulls VTK, whose CMake config needs the C language enabled.
project(lvba VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)

option(LVBA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LVBA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(LVBA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(MPI COMPONENTS C)  # must precede PCL on Debian 12 (VTK's config asks for it)
find_package(PCL REQUIRED COMPONENTS common io)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_subdirectory(src)
add_subdirectory(colmap_io)
add_subdirectory(lidar)
add_subdirectory(bench/micro)


add_executable(lvba src/cli/main.cc)
target_link_libraries(lvba PRIVATE lvba_cli)
set_target_properties(lvba PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(LVBA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
