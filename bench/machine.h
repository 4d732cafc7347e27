// What machine a benchmark ran on, for the printed figures.
#pragma once
#include <string>

namespace jenga::bench {
// e.g. "Intel(R) Xeon(R) ... x 2 cores, Linux 6.1"
std::string machine_description();
}  // namespace jenga::bench
