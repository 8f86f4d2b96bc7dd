add_executable(stewart
  main.cpp
  common.cpp
  cmd_fk.cpp
  cmd_evaluate.cpp
  cmd_identify.cpp
  cmd_ik.cpp
  cmd_schedule.cpp
  cmd_simulate.cpp
  cmd_targets.cpp
  stereo_common.cpp
  cmd_stereo.cpp
  cmd_stereo_measure.cpp
  cmd_metrology.cpp
)
target_include_directories(stewart PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stewart PRIVATE stewart_kinematics stewart_common_json stewart_vision CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(stewart PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
stewart_target_defaults(stewart)
