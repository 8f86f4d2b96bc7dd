stewart_add_test(test_cli LABELS integration SOURCES test_cli.cpp LIBS stewart_vision nlohmann_json::nlohmann_json
                 INCLUDES ${PROJECT_SOURCE_DIR}/tests/vision DEPENDS stewart)
