add_subdirectory(schedule)
add_subdirectory(calibration)
