# common/: the ground floor every folder stands on, below kinematics/:
#   stewart_common       YAML helpers with file:line errors (yaml_util), configuration errors (config_error),
#                        atomic files (atomic_file), the exit-code table of every executable (exit_codes.hpp).
#                        yaml-cpp and Eigen (header-only, for the vector readers) only.
#   stewart_common_json  JSON of the kinematics results (above kinematics/: tools/ and daemon/ use it).
add_library(stewart_common STATIC atomic_file.cpp rig_wiring.cpp yaml_util.cpp)
target_include_directories(stewart_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_common PUBLIC Eigen3::Eigen yaml-cpp)
stewart_target_defaults(stewart_common)

add_library(stewart_common_json STATIC kinematics_json.cpp)
target_include_directories(stewart_common_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_common_json PUBLIC stewart_kinematics nlohmann_json::nlohmann_json)
stewart_target_defaults(stewart_common_json)
