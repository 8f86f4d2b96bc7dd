add_subdirectory(schedule)
add_subdirectory(calibration)
# Tests of daemon/ (in-process; LCM only through memq://).
stewart_add_test(test_daemon_units LABELS unit
  SOURCES test_image_decode.cpp test_leg_buffer.cpp test_frame_queue.cpp test_config.cpp
          test_net_check.cpp test_latency.cpp test_image_view.cpp test_wire.cpp
  LIBS stewart_daemon INCLUDES ${PROJECT_SOURCE_DIR}/tests/vision)
# SANITIZE: also run under ASan + UBSan by scripts/test-sanitize (the daemon's LCM dispatch over memq).
stewart_add_test(test_daemon_pipeline SANITIZE LABELS integration
  SOURCES test_pipeline_memq.cpp
  LIBS stewart_dots_rig stewart_daemon)
stewart_add_test(test_daemon_coded_targets LABELS integration
  SOURCES test_coded_target_stage.cpp ${PROJECT_SOURCE_DIR}/tests/vision/stereo/reference_scene.cpp
          ${PROJECT_SOURCE_DIR}/tests/vision/stereo/rendered_source.cpp
  LIBS stewart_daemon stewart_sim INCLUDES ${PROJECT_SOURCE_DIR}/tests/vision/stereo)
# [D2] calibration loop in simulated time (sim/ controller), no LCM transport.
stewart_add_test(test_daemon_calibration_loop LABELS unit
  SOURCES test_calibration_loop.cpp test_calibration_feed.cpp
  LIBS stewart_daemon stewart_sim)
stewart_add_test(test_daemon_calibration_live SERIAL LABELS integration
  SOURCES test_calibration_live_memq.cpp
  LIBS stewart_dots_rig stewart_daemon stewart_sim)
# [R1] defect 1: malformed messages on every decoded channel, live and in replay.
stewart_add_test(test_daemon_malformed_messages LABELS unit
  SOURCES test_malformed_messages.cpp
  LIBS stewart_daemon)
# [D3] item 5: each thread entry point catches; losses to the calibration loop in the heartbeat.
stewart_add_test(test_daemon_thread_faults LABELS integration
  SOURCES test_thread_faults.cpp
  LIBS stewart_dots_rig stewart_daemon)
# [D3] item 1: replay reads every input layout live reads (one frame assembler).
stewart_add_test(test_daemon_replay_inputs LABELS integration
  SOURCES test_replay_inputs.cpp
  LIBS stewart_dots_rig stewart_daemon)
# [D4] item 1: images -> poses and images -> detect role -> stereo_detections_t -> poses, bit for bit (memq).
stewart_add_test(test_daemon_detections LABELS integration
  SOURCES test_detections_boundary.cpp ${PROJECT_SOURCE_DIR}/tests/vision/stereo/reference_scene.cpp
          ${PROJECT_SOURCE_DIR}/tests/vision/stereo/rendered_source.cpp
  LIBS stewart_daemon stewart_sim INCLUDES ${PROJECT_SOURCE_DIR}/tests/vision/stereo)
# [V3] item 4: the replay's mapped log reader against LCM's reader; damaged, growing and shrinking files.
stewart_add_test(test_daemon_log_reader LABELS unit
  SOURCES test_log_reader.cpp
  LIBS stewart_daemon)
