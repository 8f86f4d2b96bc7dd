stewart_add_test(test_cli LABELS integration SOURCES test_cli.cpp LIBS stewart_kinematics nlohmann_json::nlohmann_json)
add_dependencies(test_cli stewart)
