stewart_add_test(test_calibration LABELS unit SOURCES test_journal.cpp test_calibration_job.cpp
                 LIBS stewart_calibration stewart_sim)
