// What every Ipopt user in the project shares: the one process-wide lock (MUMPS, Ipopt's linear
// solver, keeps global state, so one solve at a time per process) and the names of Ipopt's return
// statuses.
#pragma once

#include <coin/IpIpoptApplication.hpp>

#include <mutex>

namespace pendubench {

std::mutex& IpoptMutex();
// A new application for one solve (console output or none). The first call also keeps glibc from
// returning freed heap to the kernel below 32 MiB: MUMPS allocates and frees its workspace at every
// factorisation and solve, and trimming the heap and faulting the pages back in was a large share of
// an ipopt.shooting run's CPU time (results/performance/README.md has the measurement).
Ipopt::SmartPtr<Ipopt::IpoptApplication> NewIpoptApplication(bool console);
const char* IpoptStatusName(Ipopt::ApplicationReturnStatus s);

}  // namespace pendubench
