# fuzz/: libFuzzer harnesses ([R1]); configured by scripts/fuzz only (STEWART_FUZZ=ON, clang 14 from Debian,
# build-fuzz/). Each harness compiles the few project sources it exercises (not the whole libraries: CI time),
# with -fsanitize=fuzzer-no-link,address,undefined from scripts/fuzz; the harness links -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "fuzz/ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz)")
endif()
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
set(src ${PROJECT_SOURCE_DIR})

function(stewart_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${src} ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  stewart_target_defaults(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY STEWART_FUZZERS ${name})
endfunction()

set(image_sources ${src}/daemon/image_decode.cpp ${src}/daemon/image_view.cpp ${src}/daemon/reasons.cpp
                  ${src}/vision/image_header.cpp)
stewart_fuzzer(fuzz_image_decode SOURCES ${image_sources} LIBS stewart_lcmtypes ${OpenCV_LIBS})
stewart_fuzzer(fuzz_lcm_messages SOURCES ${image_sources} LIBS stewart_lcmtypes ${OpenCV_LIBS})
stewart_fuzzer(fuzz_lcm_log LIBS stewart_lcmtypes)
# The loaders and parsers of kinematics/, without its solvers: the whole library (identification, pose design:
# Eigen's dense decompositions) was three quarters of this tree's compile time. Compiled once, for two users.
add_library(fuzz_kinematics_io STATIC
  ${src}/kinematics/dataset.cpp ${src}/kinematics/geometry.cpp ${src}/kinematics/geometry_yaml.cpp
  ${src}/common/yaml_util.cpp ${src}/kinematics/error_model.cpp ${src}/kinematics/robust_loss.cpp
  ${src}/kinematics/jacobians.cpp ${src}/kinematics/inverse_kinematics.cpp ${src}/kinematics/pose.cpp
  ${src}/common/atomic_file.cpp ${src}/common/rig_wiring.cpp
  ${src}/kinematics/safety_envelope.cpp ${src}/kinematics/safety_envelope_yaml.cpp)
target_include_directories(fuzz_kinematics_io PUBLIC ${src})
target_link_libraries(fuzz_kinematics_io PUBLIC Eigen3::Eigen yaml-cpp)
stewart_target_defaults(fuzz_kinematics_io)
# daemon/config.cpp checks the identification options (error model, robust loss).
stewart_fuzzer(fuzz_config_files
  SOURCES ${src}/vision/stereo/target_layout.cpp ${src}/vision/stereo/target_frames.cpp
          ${src}/vision/stereo/camera_model.cpp ${src}/daemon/config.cpp ${src}/vision/targets/ring_code.cpp
  LIBS fuzz_kinematics_io ${OpenCV_LIBS} stewart_lcmtypes)
stewart_fuzzer(fuzz_ring_patch
  SOURCES ${src}/vision/targets/detector.cpp ${src}/vision/targets/detector_candidates.cpp
          ${src}/vision/targets/detector_refine.cpp ${src}/vision/targets/detector_ring.cpp
          ${src}/vision/targets/pencil_fit.cpp ${src}/vision/targets/ring_code.cpp ${src}/vision/targets/ellipse.cpp
          ${src}/vision/targets/dot_fit.cpp ${src}/vision/targets/ring_geometry.cpp
  LIBS Eigen3::Eigen ${OpenCV_LIBS})
add_dependencies(fuzz_image_decode stewart_lcmtypes_gen)
add_dependencies(fuzz_lcm_messages stewart_lcmtypes_gen)

# The seed corpus writer (plain executable, no libFuzzer main): real messages, images and project files.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${src})
target_include_directories(fuzz_seeds SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(fuzz_seeds PRIVATE stewart_lcmtypes fuzz_kinematics_io ${OpenCV_LIBS})
stewart_target_defaults(fuzz_seeds)
set_target_properties(fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_dependencies(fuzz_seeds stewart_lcmtypes_gen)
get_property(fuzzers GLOBAL PROPERTY STEWART_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers} fuzz_seeds)
