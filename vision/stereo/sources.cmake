# [V2] stereo: camera model and files, stereo calibration, triangulation, target clusters and
# frames, pose measurement and "stereo pair → pose" (§4, Eq. 15-19), metrology procedures (ASME B89.4.22, Eq. 20).
target_sources(stewart_vision PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/camera_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/triangulation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/eccentricity.cpp
  ${CMAKE_CURRENT_LIST_DIR}/target_layout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/target_frames.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cluster_registration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pose_measurement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_pose.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrology.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render_view.cpp
)
