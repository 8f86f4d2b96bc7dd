# [V1] ring-coded targets: code, renderer, detector, tracker, AprilTag path, sheets.
target_sources(stewart_vision PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ring_code.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ellipse.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dot_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detector_candidates.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detector_refine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/detector_ring.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pencil_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/parallel_detect.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tracker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sheet.cpp
  ${CMAKE_CURRENT_LIST_DIR}/apriltag.cpp
  ${CMAKE_CURRENT_LIST_DIR}/target_config.cpp
)
