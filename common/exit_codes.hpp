// The exit codes of every executable of the project (stewart, stewart-calibd, stewart-sim, the test rig),
// one table (README "Exit codes"). A script may rely on them: a code keeps its meaning in every executable.
#pragma once

namespace stewart::exit_code {

inline constexpr int kOk = 0;            ///< done: the work finished, or stopped by SIGINT/SIGTERM
inline constexpr int kFailed = 1;        ///< the work itself failed: a computation did not converge, no usable
                                         ///< data, a result not reached, LCM failed while running
inline constexpr int kBadInput = 2;      ///< bad command line, input file or configuration (file:line: key: what)
inline constexpr int kLcmUnavailable = 3;///< LCM (or an LCM log) could not be opened, or its URL was refused
                                         ///< for network safety
inline constexpr int kInternal = 4;      ///< internal error (a defect: the message says where), also a daemon
                                         ///< thread that failed
inline constexpr int kReplayFailed = 5;  ///< stewart-calibd --replay: a log failed (its summary line says why)

}  // namespace stewart::exit_code
