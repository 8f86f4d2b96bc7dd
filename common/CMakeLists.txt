# common/: the ground floor shared by tools/ and daemon/ that kinematics/ (Eigen + yaml-cpp only) must not
# hold: JSON of the kinematics results.
add_library(stewart_common_json STATIC kinematics_json.cpp)
target_include_directories(stewart_common_json PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stewart_common_json PUBLIC stewart_kinematics nlohmann_json::nlohmann_json)
stewart_target_defaults(stewart_common_json)
