# Tests of vision/stereo/ ([V2]).
stewart_add_test(test_stereo_calibration LABELS integration SOURCES test_stereo_calibration.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_camera LABELS unit SOURCES test_camera_model.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_pose_accuracy LABELS integration
  SOURCES test_pose_accuracy.cpp reference_scene.cpp accuracy_procedure.cpp LIBS stewart_vision)
stewart_add_test(test_stereo_centre_noise LABELS unit SOURCES test_centre_noise.cpp LIBS stewart_vision)
