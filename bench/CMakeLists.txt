
# bench_daemon: stewart-calibd latency / drops / sustained rate / RSS over udpm (run inside scripts/netns-run).
if(TARGET stewart_daemon)
  add_executable(bench_daemon bench_daemon.cpp)
  target_link_libraries(bench_daemon PRIVATE stewart_daemon CLI11::CLI11)
  stewart_target_defaults(bench_daemon)
endif()
