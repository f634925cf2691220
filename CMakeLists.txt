# slambot: a simulation testbed for monocular SLAM in dynamic scenes.
cmake_minimum_required(VERSION 3.22)
project(slambot VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLAMBOT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SLAMBOT_BENCHMARKS "Build the Google Benchmark programs in tools/bench" ON)
option(SLAMBOT_TESTS "Build the tests (tests/) and the corpus replays of the fuzz targets" ON)
# libFuzzer targets (tools/fuzz/run configures build-fuzz/ with it): clang only; every library is
# instrumented for coverage and built with ASan+UBSan so that the fuzzer sees into them.
option(SLAMBOT_FUZZ "Build the libFuzzer targets of tools/fuzz (needs clang)" OFF)

# -march=native: Eigen then uses the machine's vector units (AVX, FMA) instead of SSE2. A native
# binary's numbers differ in their last bits from the default build's, so its version string
# says ".native" (outputs, and merge refuses to mix shards of the two); each binary is still
# bit-identical with itself at any thread count. tools/build --native builds one in build-native/.
option(SLAMBOT_NATIVE "Compile for this machine's CPU (-march=native)" OFF)

# Python bindings (python/, docs/python.md): pybind11 and numpy from Debian.
option(SLAMBOT_PYTHON "Build the Python module slambot (pybind11) into build/python" ON)
# Position-independent code everywhere: the static libraries are linked into shared objects, the
# media plugin (media/) and the Python module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_compile_options(-Wall -Wextra -pedantic)
if(SLAMBOT_NATIVE)
  add_compile_options(-march=native)
endif()
if(SLAMBOT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SLAMBOT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SLAMBOT_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ (tools/fuzz/run)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d 2.4 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Boost.Math (header-only): chi-square quantiles; Boost.Graph (libboost-graph-dev): the
# Boykov-Kolmogorov max-flow of slam/detection (header-only, but found as a component so that a
# missing package fails here).
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
# OSMesa (Mesa's off-screen software rasteriser) for render/gl; libOSMesa exports the GL
# entry points itself, so no libGL is linked (the GL headers come from libgl-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_path(GL_HEADER_DIR GL/gl.h REQUIRED)
# libzip: the .npz archives of real datasets (sim/io/npz).
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# OpenCV: the image front end slam/frontend (imgproc, features2d, video), PNG files of `slambot render`
# (imgcodecs, in viz/), overlays and Motion-JPEG videos of viz/ (imgproc, videoio) and reference
# implementations in the tests. Debian's CMake config for OpenCV comes with the whole libopencv-dev; the per-module
# -dev packages suffice here.
set(SLAMBOT_OPENCV_MODULES core imgproc features2d imgcodecs calib3d video videoio)
find_package(OpenCV QUIET COMPONENTS ${SLAMBOT_OPENCV_MODULES})
if(NOT OpenCV_FOUND)
  find_path(OpenCV_INCLUDE_DIRS opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_LIBS)
  foreach(m ${SLAMBOT_OPENCV_MODULES})
    find_library(OPENCV_${m}_LIB opencv_${m} REQUIRED)
    list(PREPEND OpenCV_LIBS ${OPENCV_${m}_LIB})
  endforeach()
endif()
# The modules as link items, by name: the programs link the light ones only; imgcodecs and videoio
# (with GDAL, FFmpeg, GStreamer behind them) are the media plugin's.
foreach(m ${SLAMBOT_OPENCV_MODULES})
  if(TARGET opencv_${m})
    set(SLAMBOT_OPENCV_${m} opencv_${m})
  else()
    set(SLAMBOT_OPENCV_${m} ${OPENCV_${m}_LIB})
  endif()
endforeach()
set(SLAMBOT_OPENCV_LIGHT ${SLAMBOT_OPENCV_video} ${SLAMBOT_OPENCV_features2d} ${SLAMBOT_OPENCV_imgproc} ${SLAMBOT_OPENCV_core})
include(GNUInstallDirs)

# Version string compiled into outputs (summary.json): project version plus the git commit
# (and ".dirty" when tracked files differ from it), refreshed at every build by
# cmake/write_version.cmake so that outputs never carry a stale commit.
set(SLAMBOT_VERSION_FILE ${CMAKE_BINARY_DIR}/generated/slambot_version.inc)
add_custom_target(slambot_version ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${SLAMBOT_VERSION_FILE}
          -DPROJECT_VERSION=${PROJECT_VERSION} -DNATIVE=${SLAMBOT_NATIVE} -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${SLAMBOT_VERSION_FILE}
  COMMENT "slambot version string")

# One library per folder; the link lines enforce slam <- render <- sim <- tools.
file(GLOB_RECURSE SLAM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/slam/*.cpp)
list(FILTER SLAM_SOURCES EXCLUDE REGEX "/slam/frontend/")
add_library(slam STATIC ${SLAM_SOURCES})
target_include_directories(slam PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include/slambot>)
# Boost.Math (header-only) for chi-square quantiles; otherwise Eigen only.
target_link_libraries(slam PUBLIC Eigen3::Eigen PRIVATE Boost::headers)
# The image front end, the one part of slam/ that uses OpenCV (privately: its header is Eigen only).
file(GLOB SLAM_FRONTEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/slam/frontend/*.cpp)
add_library(slam_frontend STATIC ${SLAM_FRONTEND_SOURCES})
target_link_libraries(slam_frontend PUBLIC slam PRIVATE ${SLAMBOT_OPENCV_LIGHT})
target_include_directories(slam_frontend PRIVATE ${OpenCV_INCLUDE_DIRS})

# The scene, the projection sensor and GlRenderer's public half. OSMesa's half, PNG encoding and
# video files are in the media plugin, libslambot_media.so (media/), which render/gl/media_plugin.cpp
# loads on first use: a verb that renders nothing and touches no image or video file never loads
# OSMesa, imgcodecs or videoio (docs/results.md, "Start-up time").
set(SLAMBOT_MEDIA_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/slambot)
file(GLOB_RECURSE RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/render/*.cpp)
add_library(render STATIC ${RENDER_SOURCES})
target_link_libraries(render PUBLIC slam PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(render PRIVATE ${CMAKE_BINARY_DIR}/generated)
set_source_files_properties(${CMAKE_SOURCE_DIR}/render/gl/media_plugin.cpp PROPERTIES COMPILE_DEFINITIONS
  "SLAMBOT_MEDIA_BUILD_PATH=\"${CMAKE_BINARY_DIR}/libslambot_media.so\";SLAMBOT_MEDIA_INSTALL_PATH=\"${CMAKE_INSTALL_FULL_LIBDIR}/slambot/libslambot_media.so\"")
add_dependencies(render slambot_version)

# Overlays drawn on images (imgproc) and the image and video files, through the media plugin.
file(GLOB VIZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/viz/*.cpp)
add_library(viz STATIC ${VIZ_SOURCES})
target_link_libraries(viz PUBLIC slam PRIVATE render ${SLAMBOT_OPENCV_LIGHT})
target_include_directories(viz PRIVATE ${OpenCV_INCLUDE_DIRS})

# The media plugin. Its copies of the static libraries stay private to it (hidden, excluded from
# its dynamic symbols): the one entry point is slambot_media_plugin.
file(GLOB MEDIA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/media/*.cpp)
add_library(slambot_media MODULE ${MEDIA_SOURCES})
target_link_libraries(slambot_media PRIVATE render PkgConfig::OSMESA ${SLAMBOT_OPENCV_imgcodecs}
  ${SLAMBOT_OPENCV_videoio} ${SLAMBOT_OPENCV_LIGHT})
target_include_directories(slambot_media PRIVATE ${GL_HEADER_DIR} ${OpenCV_INCLUDE_DIRS} ${CMAKE_BINARY_DIR}/generated)
target_link_options(slambot_media PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(slambot_media PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} PREFIX "lib")

file(GLOB_RECURSE SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/sim/*.cpp)
add_library(sim STATIC ${SIM_SOURCES})
# viz (privately) for the PNG files and the overlay video of `slambot render` (sim/render_output).
target_link_libraries(sim PUBLIC render slam_frontend nlohmann_json::nlohmann_json Boost::headers PRIVATE viz box2d::box2d yaml-cpp PkgConfig::LIBZIP)
target_include_directories(sim PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(sim slambot_version)

file(GLOB SLAMBOT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/slambot/*.cpp)
add_executable(slambot ${SLAMBOT_CLI_SOURCES})
target_link_libraries(slambot PRIVATE sim viz CLI11::CLI11 nlohmann_json::nlohmann_json ${SLAMBOT_OPENCV_LIGHT})
target_include_directories(slambot PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(slambot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(slambot slambot_media)

# The installed CMake package (find_package(slambot)): the libraries as slambot::slam (Eigen
# only), slambot::sim and what sim needs (render, slam_frontend, viz), the headers under
# include/slambot with their paths ("slam/geometry/se3.hpp"), and the slambot binary.
# tools/package/test builds an outside project against an install tree (docs/architecture.md).
include(CMakePackageConfigHelpers)
set(SLAMBOT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/slambot)
install(TARGETS slam slam_frontend viz render sim EXPORT slambotTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS slambot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS slambot_media LIBRARY DESTINATION ${SLAMBOT_MEDIA_INSTALL_DIR})
install(DIRECTORY slam sim render viz DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slambot
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT slambotTargets NAMESPACE slambot:: DESTINATION ${SLAMBOT_CMAKE_DIR})
if(TARGET opencv_core)
  set(SLAMBOT_OPENCV_CONFIG ON)  # OpenCV_LIBS are the targets of OpenCV's CMake config
else()
  set(SLAMBOT_OPENCV_CONFIG OFF)  # OpenCV_LIBS are library paths
endif()
configure_package_config_file(cmake/slambotConfig.cmake.in ${CMAKE_BINARY_DIR}/slambotConfig.cmake
                              INSTALL_DESTINATION ${SLAMBOT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/slambotConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/slambotConfig.cmake ${CMAKE_BINARY_DIR}/slambotConfigVersion.cmake
        DESTINATION ${SLAMBOT_CMAKE_DIR})

if(SLAMBOT_PYTHON)
  # Debian's interpreter, not the first python3 on PATH (which may be another installation).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 REQUIRED CONFIG)
  add_subdirectory(python)
endif()

enable_testing()
if(SLAMBOT_TESTS)
  add_subdirectory(tests)
endif()
if(SLAMBOT_TESTS OR SLAMBOT_FUZZ)
  add_subdirectory(tools/fuzz)
endif()
if(SLAMBOT_BENCHMARKS)
  add_subdirectory(tools/bench)
endif()
