# Multi-process tests over udpm: each runs inside scripts/netns-run (private network namespace,
# loopback only), so no multicast ever leaves the machine.
set(_py ${STEWART_VENV}/bin/python)
foreach(mode session bad-inputs)
  # session also runs under ASan + UBSan (scripts/test-sanitize: the daemon binary's LCM paths over udpm);
  # bad-inputs does not: its checker listens for a fixed wall time and the ASan-built publisher renders
  # slower than real time (the daemon itself survived every bad input under ASan with exit 0).
  set(_labels integration)
  if(mode STREQUAL session)
    set(_labels "integration;sanitize")
  endif()
  add_test(NAME integration_netns_${mode}
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/netns_session.py
                   --mode ${mode} --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(integration_netns_${mode} PROPERTIES LABELS "${_labels}" TIMEOUT 180 RUN_SERIAL TRUE)
endforeach()
# [D2] the calibration loop across processes: live run with stewart-sim, late controller, replay of the
# logger's log, lcm-logplayer into a second daemon, 20 kill -9 / --resume points (calibration_netns.py);
# [R1] item 3's full disk during the live run (its session on a tmpfs: a private mount namespace too).
add_test(NAME integration_netns_calibration
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run unshare -m --propagation private
                 ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/calibration_netns.py
                 --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR})
set_tests_properties(integration_netns_calibration PROPERTIES LABELS "integration;slow" TIMEOUT 1200 RUN_SERIAL TRUE)
# [E1] scripts/demo --quick (without its setup) and its report.json against the issue's bounds.
add_test(NAME integration_demo_quick COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/demo_quick.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(integration_demo_quick PROPERTIES LABELS "integration;slow" TIMEOUT 900 RUN_SERIAL TRUE)
# [E2] item 3: the same with --realistic (effects outside the paper's model) against its bounds.
add_test(NAME integration_demo_quick_realistic
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/demo_quick.sh ${PROJECT_SOURCE_DIR} realistic)
set_tests_properties(integration_demo_quick_realistic PROPERTIES LABELS "integration;slow" TIMEOUT 900 RUN_SERIAL TRUE)
# [D2] passive mode end to end: the simulator moves on its own (--log), the daemon's replay detects the dwells.
add_test(NAME integration_passive_replay
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/passive_replay.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(integration_passive_replay PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
# [R1] item 3: faults a rig has (controller restart, legs pause, clock step, a camera stopping / late / out of
# order, two daemons on one URL and session root) against the real daemon (faults_netns.py).
add_test(NAME integration_netns_faults
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/faults_netns.py
                 --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR})
set_tests_properties(integration_netns_faults PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
# [R1] item 4: the soak, 3 minutes in CI (the issue's figure) (bench/soak_daemon.py; 30 minutes by hand, figures in daemon/README.md).
add_test(NAME integration_soak_3min
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${_py} ${PROJECT_SOURCE_DIR}/bench/soak_daemon.py
                 --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR} --minutes 3)
set_tests_properties(integration_soak_3min PROPERTIES LABELS "integration;slow" TIMEOUT 400 RUN_SERIAL TRUE)
# [P1] acceptance 1: cmake --install into a temporary prefix, examples/controller_shim built against it only, and
# the shim as the controller of the installed stewart-calibd and stewart-sim through the quick schedule (netns).
add_test(NAME integration_install_kit
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/install_kit.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(integration_install_kit PROPERTIES LABELS "integration;slow" TIMEOUT 600 RUN_SERIAL TRUE)
# [P1] item 3: the safe bring-up of docs/bringup.md with its own commands on the simulated rig — survey, dry run
# against the safety envelope, --confirm-each with stewart-command continue, the watchdog when the rig freezes (≈ 18 s).
add_test(NAME integration_bringup
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/bringup_netns.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} 2)
set_tests_properties(integration_bringup PROPERTIES LABELS integration TIMEOUT 180 RUN_SERIAL TRUE)
# [D4] item 3: the rig on three hosts (network namespaces joined by veth links and a bridge, ttl=1): the same
# schedule as on one host, with images over the link, split at the detections (--role detect on the rig host), and
# split with 1 % loss + 5 ms delay + reordering (tc netem, or impair_relay.py without it); parameters within the
# run-to-run spread (multihost_netns.py; ≈ 125 s).
add_test(NAME integration_multihost
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run unshare -m --propagation private
                 ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/multihost_netns.py
                 --build ${CMAKE_BINARY_DIR} --source ${PROJECT_SOURCE_DIR})
set_tests_properties(integration_multihost PROPERTIES LABELS "integration;slow" TIMEOUT 300 RUN_SERIAL TRUE)
