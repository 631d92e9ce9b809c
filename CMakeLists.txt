cmake_minimum_required(VERSION 3.25)
project(frustum3d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(FRUSTUM3D_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FRUSTUM3D_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FRUSTUM3D_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer harnesses of every parser of outside input (tests/fuzz/; Clang only, see build.sh fuzz).
option(FRUSTUM3D_BUILD_FUZZ "Build the libFuzzer harnesses (needs Clang)" OFF)
if(FRUSTUM3D_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FRUSTUM3D_BUILD_FUZZ needs Clang (configure with CXX=clang++-14)")
endif()
# The Python module (python/): on when pybind11, Python 3's headers and numpy are found.
include(python/Frustum3dPython.cmake)
option(FRUSTUM3D_BUILD_PYTHON "Build the frustum3d Python module (python/)" ${FRUSTUM3D_PYTHON_FOUND})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(LIBSVM REQUIRED)
find_package(XGBoostLib MODULE REQUIRED)
find_package(simdjson REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)

include(Frustum3dWarnings)

# Pure computation core: Eigen + nanoflann + libsvm + XGBoost, no file I/O, no printing. XGBoost
# fits the boosted trees (its model leaves through an in-memory JSON buffer, hence nlohmann_json).
file(GLOB FRUSTUM3D_CORE_SOURCES CONFIGURE_DEPENDS src/core/*/*.cpp)
add_library(frustum3d_core ${FRUSTUM3D_CORE_SOURCES})
target_include_directories(frustum3d_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(frustum3d_core PUBLIC Eigen3::Eigen nanoflann::nanoflann PRIVATE LIBSVM::LIBSVM
                      XGBoost::XGBoost nlohmann_json::nlohmann_json)
frustum3d_target_options(frustum3d_core)

# File formats: whole-file helpers, point clouds, model files, nuScenes submissions. Below the
# datasets: io includes only core.
file(GLOB FRUSTUM3D_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
add_library(frustum3d_io ${FRUSTUM3D_IO_SOURCES})
target_link_libraries(frustum3d_io PUBLIC frustum3d_core PRIVATE simdjson::simdjson
                      nlohmann_json::nlohmann_json)
frustum3d_target_options(frustum3d_io)

# Datasets (KITTI, nuScenes schema, the tiny fixture) on top of io.
file(GLOB FRUSTUM3D_DATASETS_SOURCES CONFIGURE_DEPENDS src/datasets/*.cpp)
add_library(frustum3d_datasets ${FRUSTUM3D_DATASETS_SOURCES})
target_link_libraries(frustum3d_datasets PUBLIC frustum3d_io frustum3d_core PRIVATE
                      simdjson::simdjson nlohmann_json::nlohmann_json)
frustum3d_target_options(frustum3d_datasets)

# The LiDAR + camera simulator writing nuScenes-schema datasets (PNG through libdeflate).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
file(GLOB FRUSTUM3D_SYNTH_SOURCES CONFIGURE_DEPENDS src/synth/*.cpp)
add_library(frustum3d_synth ${FRUSTUM3D_SYNTH_SOURCES})
target_link_libraries(frustum3d_synth PUBLIC frustum3d_core frustum3d_datasets PRIVATE
                      nlohmann_json::nlohmann_json PkgConfig::LIBDEFLATE Threads::Threads)
frustum3d_target_options(frustum3d_synth)

# Proposals: 2D boxes per camera and their LiDAR frustums.
file(GLOB FRUSTUM3D_PROPOSALS_SOURCES CONFIGURE_DEPENDS src/proposals/*.cpp)
add_library(frustum3d_proposals ${FRUSTUM3D_PROPOSALS_SOURCES})
target_link_libraries(frustum3d_proposals PUBLIC frustum3d_core frustum3d_datasets
                      PRIVATE nlohmann_json::nlohmann_json)
frustum3d_target_options(frustum3d_proposals)

# 2D detectors on OpenCV DNN (YOLO: Darknet and ONNX) and the proposal source factory. OpenCV stays
# out of every other library target.
file(GLOB FRUSTUM3D_DETECTORS2D_SOURCES CONFIGURE_DEPENDS src/detectors2d/*.cpp)
add_library(frustum3d_detectors2d ${FRUSTUM3D_DETECTORS2D_SOURCES})
target_include_directories(frustum3d_detectors2d SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(frustum3d_detectors2d PUBLIC frustum3d_proposals frustum3d_datasets
                      frustum3d_core ${OpenCV_LIBS})
frustum3d_target_options(frustum3d_detectors2d)

# Evaluation: dataset statistics and metrics.
file(GLOB FRUSTUM3D_EVAL_SOURCES CONFIGURE_DEPENDS src/eval/*.cpp)
add_library(frustum3d_eval ${FRUSTUM3D_EVAL_SOURCES})
target_link_libraries(frustum3d_eval PUBLIC frustum3d_core frustum3d_proposals PRIVATE
                      nlohmann_json::nlohmann_json)
frustum3d_target_options(frustum3d_eval)

# Dataset-level workflows: observe, train, evaluate, split.
file(GLOB FRUSTUM3D_WORKFLOWS_SOURCES CONFIGURE_DEPENDS src/workflows/*.cpp)
add_library(frustum3d_workflows ${FRUSTUM3D_WORKFLOWS_SOURCES})
target_link_libraries(frustum3d_workflows PRIVATE nlohmann_json::nlohmann_json PUBLIC frustum3d_eval frustum3d_proposals
                      frustum3d_datasets)
frustum3d_target_options(frustum3d_workflows)

# Visualization: camera and bird's-eye views, plots, the HTML report (OpenCV for drawing and PNG).
file(GLOB FRUSTUM3D_VIZ_SOURCES CONFIGURE_DEPENDS src/viz/*.cpp)
add_library(frustum3d_viz ${FRUSTUM3D_VIZ_SOURCES})
target_link_libraries(frustum3d_viz PUBLIC frustum3d_workflows opencv_core PRIVATE opencv_imgproc
                      opencv_imgcodecs nlohmann_json::nlohmann_json)
# The 3D viewer's script (viewer/, three.js bundled by esbuild), embedded in frustum3d_viz.
include(Frustum3dViewer)
target_sources(frustum3d_viz PRIVATE ${FRUSTUM3D_VIEWER_BUNDLE_CPP})
frustum3d_target_options(frustum3d_viz)

# Command-line tool.
file(GLOB FRUSTUM3D_APP_SOURCES CONFIGURE_DEPENDS apps/*.cpp)
add_executable(frustum3d ${FRUSTUM3D_APP_SOURCES})
target_link_libraries(frustum3d PRIVATE frustum3d_viz frustum3d_detectors2d frustum3d_workflows frustum3d_eval
                      frustum3d_proposals frustum3d_synth
                      frustum3d_datasets
                      CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
frustum3d_target_options(frustum3d)

if(FRUSTUM3D_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(FRUSTUM3D_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(FRUSTUM3D_BUILD_FUZZ)
    add_subdirectory(tests/fuzz)
endif()
if(FRUSTUM3D_BUILD_PYTHON)
    add_subdirectory(python)
endif()
