// Parts 3 and 4 of the web load benchmark (bench/web_load_bench.cpp): a
// server's limits under half-open connections from one address, and room and
// viewer create/close cycles for thread, memory and descriptor growth.
#pragma once

#include <string>

#include "bench/web_load_server.h"

namespace jenga::bench {

// `args.half_open` stalled connections from 127.0.0.2, at once and then
// sustained for `args.flood` s, while another client GETs /api/state; printed
void run_half_open(const Args& args, const std::string& sessions);
// `args.room_cycles` POST /api/rooms + DELETE, then `args.cycles` viewers
// that connect, read a frame and leave; printed
void run_cycles(const Args& args, const std::string& sessions);

}  // namespace jenga::bench
