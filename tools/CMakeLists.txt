add_executable(stewart
  main.cpp
)
target_link_libraries(stewart PRIVATE stewart_kinematics CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(stewart PRIVATE STEWART_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
stewart_target_defaults(stewart)
