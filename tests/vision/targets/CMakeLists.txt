# Tests of vision/targets/ ([V1]).
stewart_add_test(test_targets_code LABELS unit SOURCES test_ring_code.cpp test_renderer.cpp LIBS stewart_vision)
stewart_add_test(test_targets_accuracy LABELS slow SOURCES test_detector_accuracy.cpp LIBS stewart_vision)
stewart_add_test(test_targets_tracker LABELS integration SOURCES test_tracker.cpp LIBS stewart_vision)
stewart_add_test(test_targets_robustness LABELS unit SOURCES test_detector_robustness.cpp LIBS stewart_vision)
stewart_add_test(test_targets_dot_fit LABELS unit SOURCES test_dot_fit.cpp LIBS stewart_vision)
stewart_add_test(test_targets_sheet LABELS integration SOURCES test_sheet_roundtrip.cpp LIBS stewart_vision)
stewart_add_test(test_targets_apriltag LABELS unit SOURCES test_apriltag.cpp LIBS stewart_vision)
stewart_add_test(test_targets_config LABELS unit SOURCES test_target_config.cpp LIBS stewart_vision)
stewart_add_test(test_targets_cli LABELS integration SOURCES test_cli_roundtrip.cpp
                 LIBS stewart_vision nlohmann_json::nlohmann_json DEPENDS stewart)
