// stewart-calibd: the calibration daemon (daemon/README.md; command line and exit codes: daemon/calibd.hpp).
#include "daemon/calibd.hpp"

int main(int argc, char** argv) { return stewart::daemon::runCalibd(argc, argv); }
