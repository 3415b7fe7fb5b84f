// What every Ipopt user in the project shares: the one process-wide lock (MUMPS, Ipopt's linear
// solver, keeps global state, so one solve at a time per process) and the names of Ipopt's return
// statuses.
#pragma once

#include <coin/IpIpoptApplication.hpp>

#include <mutex>

namespace pendubench {

std::mutex& IpoptMutex();
// A fresh application for one solve, to be called with IpoptMutex held. It shares the registered
// options (Ipopt registers its ~300 options in every new application: about a tenth of a short
// solve) and the journalist of one per process (console output or none), with its own options list.
// The first call also keeps glibc from returning freed heap to the kernel below 32 MiB: MUMPS
// allocates and frees its workspace at every factorisation and solve, and trimming and faulting
// it back in took about a third of an ipopt.shooting run's CPU time (perf, Case A).
Ipopt::SmartPtr<Ipopt::IpoptApplication> NewIpoptApplication(bool console);
const char* IpoptStatusName(Ipopt::ApplicationReturnStatus s);

}  // namespace pendubench
