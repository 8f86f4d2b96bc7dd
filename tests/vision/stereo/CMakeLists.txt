# Tests of vision/stereo/ ([V2]).
stewart_add_test(test_stereo_calibration LABELS integration SOURCES test_stereo_calibration.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_camera LABELS unit SOURCES test_camera_model.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_pose_accuracy LABELS integration
  SOURCES test_pose_accuracy.cpp reference_scene.cpp accuracy_procedure.cpp LIBS stewart_sim)
stewart_add_test(test_stereo_centre_noise LABELS unit SOURCES test_centre_noise.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_frames LABELS unit SOURCES test_target_frames.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_layout LABELS unit SOURCES test_target_layout.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_triangulation LABELS unit
  SOURCES test_triangulation.cpp reference_scene.cpp LIBS stewart_sim)
stewart_add_test(test_stereo_pose_chain LABELS unit
  SOURCES test_pose_chain.cpp reference_scene.cpp accuracy_procedure.cpp LIBS stewart_sim)
stewart_add_test(test_stereo_pose LABELS unit
  SOURCES test_stereo_pose.cpp reference_scene.cpp rendered_source.cpp allocation_count.cpp LIBS stewart_sim)
stewart_add_test(test_stereo_cli LABELS integration
  SOURCES test_stereo_cli.cpp reference_scene.cpp rendered_source.cpp LIBS stewart_sim nlohmann_json::nlohmann_json DEPENDS stewart)
stewart_add_test(test_stereo_charuco LABELS integration SOURCES test_charuco_stereo.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_pose_accuracy_rendered LABELS slow
  SOURCES test_pose_accuracy_rendered.cpp test_centre_errors_rendered.cpp reference_scene.cpp accuracy_procedure.cpp rendered_source.cpp
  LIBS stewart_sim)
