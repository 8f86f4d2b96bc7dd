# vision/: OpenCV + ViSP over kinematics/ — camera model, coded targets, stereo,
# triangulation, target frames, pose measurement. Knows nothing of LCM or the schedule.
# Each module folder adds its files through its own sources.cmake:
#   vision/targets/sources.cmake   ([V1] coded targets: generate / detect / decode / track)
#   vision/stereo/sources.cmake    ([V2] cameras, stereo calibration, triangulation, frames, pose)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d aruco)
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_blob visp_detection)

add_library(stewart_vision STATIC grey_image.cpp image_header.cpp)
target_include_directories(stewart_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(stewart_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${VISP_INCLUDE_DIRS})
target_link_libraries(stewart_vision PUBLIC stewart_kinematics ${OpenCV_LIBS} ${VISP_LIBRARIES})
stewart_target_defaults(stewart_vision)

include(${CMAKE_CURRENT_SOURCE_DIR}/targets/sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/stereo/sources.cmake OPTIONAL)
