// What every Ipopt user in the project shares: the one process-wide lock (MUMPS, Ipopt's linear
// solver, keeps global state, so one solve at a time per process) and the names of Ipopt's return
// statuses.
#pragma once

#include <coin/IpIpoptApplication.hpp>

#include <mutex>

namespace pendubench {

std::mutex& IpoptMutex();
const char* IpoptStatusName(Ipopt::ApplicationReturnStatus s);

}  // namespace pendubench
