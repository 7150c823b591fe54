cmake_minimum_required(VERSION 3.16)
# C is needed: PCL's CMake config pulls VTK, whose MPI_C lookup requires the C language.
project(trolleybot VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(TROLLEYBOT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TROLLEYBOT_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wshadow -Wno-unused-parameter)

# AddressSanitizer + UndefinedBehaviorSanitizer: cmake -DTROLLEYBOT_SANITIZE=ON
# (CI runs the bt, common and skills tests built this way).
option(TROLLEYBOT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(TROLLEYBOT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned allocator; Debian's PCL was
  # built without ASan and uses malloc, so memory allocated in PCL and freed
  # here (a hull's vertex cloud) would be freed the wrong way. glibc's and
  # ASan's malloc are 16-byte aligned, which is what Eigen needs here.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# libFuzzer targets (fuzz/, docs/RELIABILITY.md "Fuzzed inputs"): with clang,
# cmake -DTROLLEYBOT_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14
# (scripts/setup with TROLLEYBOT_FUZZ=ON; bench/fuzz builds and runs them).
# Everything is instrumented for coverage and built with ASan and UBSan.
# Without it the targets' kept corpora and crash reproducers still run as
# tests (fuzz/regression_main.cpp).
option(TROLLEYBOT_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(TROLLEYBOT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TROLLEYBOT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
# PCL is used privately (PCD I/O, KD-trees, hulls) from .cpp files only.
find_package(PCL 1.10 REQUIRED COMPONENTS common io surface)
# OctoMap (liboctomap-dev): the 3D occupancy behind the 2D map M_o, private to world_model.
find_package(octomap REQUIRED)
# OMPL 1.5 (libompl-dev): Reeds–Shepp and Dubins curves, private to skills; no imported target.
find_package(ompl REQUIRED)
# Ipopt 3.11 (coinor-libipopt-dev): the NMPC's solver, private to skills (headers coin/IpTNLP.hpp).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# CGAL 5.5 (libcgal-dev, header-only with GMP/MPFR): the obstacle layer's polygon booleans, in one .cpp.
find_package(CGAL REQUIRED)

# The ROS 1 bridge (hw/ros, apps/ros): TROLLEYBOT_ROS=AUTO (built when Debian's
# ROS 1 packages are found), ON (required) or OFF. Found through pkg-config and
# plain find_path/find_library: no catkin, no Python at configure time.
set(TROLLEYBOT_ROS AUTO CACHE STRING "Build the ROS 1 bridge: AUTO, ON or OFF")
set_property(CACHE TROLLEYBOT_ROS PROPERTY STRINGS AUTO ON OFF)
set(TROLLEYBOT_HAS_ROS OFF)
if(NOT TROLLEYBOT_ROS STREQUAL "OFF")
  pkg_check_modules(ROS1 QUIET IMPORTED_TARGET roscpp tf2_ros std_msgs std_srvs sensor_msgs nav_msgs
    geometry_msgs visualization_msgs diagnostic_msgs rosgraph_msgs)
  # rosbag's own .pc asks for a pluginlib.pc that Debian does not ship: its
  # headers and libraries are found directly.
  find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
  find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  find_path(CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATH_SUFFIXES class_loader)
  find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
  find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
  find_path(AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_resource.hpp PATH_SUFFIXES ament_index_cpp)
  find_library(ROSBAG_LIBRARY rosbag)
  find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage)
  find_library(ROSLZ4_LIBRARY roslz4)
  find_library(CLASS_LOADER_LIBRARY class_loader)
  find_program(ROSCORE_PROGRAM roscore)
  set(_ros_missing "")
  if(NOT ROS1_FOUND)
    list(APPEND _ros_missing "roscpp/tf2_ros/messages (pkg-config)")
  endif()
  foreach(v ROSBAG_INCLUDE_DIR PLUGINLIB_INCLUDE_DIR CLASS_LOADER_INCLUDE_DIR RCPPUTILS_INCLUDE_DIR RCUTILS_INCLUDE_DIR
            AMENT_INDEX_INCLUDE_DIR ROSBAG_LIBRARY ROSBAG_STORAGE_LIBRARY ROSLZ4_LIBRARY CLASS_LOADER_LIBRARY ROSCORE_PROGRAM)
    if(NOT ${v})
      list(APPEND _ros_missing ${v})
    endif()
  endforeach()
  if(_ros_missing STREQUAL "")
    set(TROLLEYBOT_HAS_ROS ON)
    add_library(ros1_libraries INTERFACE)
    target_link_libraries(ros1_libraries INTERFACE PkgConfig::ROS1 ${ROSBAG_LIBRARY} ${ROSBAG_STORAGE_LIBRARY}
      ${ROSLZ4_LIBRARY} ${CLASS_LOADER_LIBRARY})
    target_include_directories(ros1_libraries SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR}
      ${CLASS_LOADER_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR} ${AMENT_INDEX_INCLUDE_DIR})
  elseif(TROLLEYBOT_ROS STREQUAL "ON")
    message(FATAL_ERROR "TROLLEYBOT_ROS=ON but ROS 1 is incomplete, missing: ${_ros_missing} (scripts/setup installs it)")
  endif()
endif()
if(TROLLEYBOT_HAS_ROS)
  message(STATUS "trolleybot: ROS 1 bridge ON (TROLLEYBOT_ROS=${TROLLEYBOT_ROS}): hw/ros, trolleybot_node, trolleybot_sim_node, map --bag, ROS tests")
else()
  set(_why "")
  if(NOT "${_ros_missing}" STREQUAL "")
    set(_why ", missing: ${_ros_missing}")
  endif()
  message(STATUS "trolleybot: ROS 1 bridge OFF (TROLLEYBOT_ROS=${TROLLEYBOT_ROS}${_why}): no hw/ros, map --bag says so")
endif()

# Where tests and benchmarks find the shared, read-only test data (../shared/data).
set(TROLLEYBOT_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

add_subdirectory(common)
add_subdirectory(bt)
add_subdirectory(world_model)
add_subdirectory(skills)
add_subdirectory(hw)
add_subdirectory(nodes)
add_subdirectory(eval)
add_subdirectory(apps)

if(TROLLEYBOT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TROLLEYBOT_BUILD_TESTS OR TROLLEYBOT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(TROLLEYBOT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
