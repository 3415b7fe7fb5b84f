#include "optimizers/ipopt_common.h"

#include <malloc.h>

#include <cmath>

// Ipopt's vector norms (DenseVector::Nrm2, Asum) call the Fortran BLAS dnrm2 and dasum. ATLAS's
// (Debian's default libblas.so.3, and libf77blas, which the link pulls in first) sum in an order
// that depends on whether the array is 32-byte aligned, and malloc guarantees 16 bytes only: the
// last bit of a norm, hence Ipopt's iterates, then depended on the heap's history (the length of
// an --out path, what other runs had allocated) rather than on the seed. These definitions take
// the place of the library's for every caller in the process (the dynamic linker binds the
// executable's symbols first) and sum in index order, whatever the addresses.
extern "C" {

__attribute__((visibility("default"))) double dnrm2_(const int* n, const double* x, const int* incx) {
  if (*n < 1 || *incx < 1) return 0.0;
  // Scaled sum of squares (reference BLAS before 3.10): no overflow or underflow on the way.
  double scale = 0.0, ssq = 1.0;
  for (long i = 0; i < *n; ++i) {
    const double v = std::abs(x[i * *incx]);
    if (v == 0.0) continue;
    if (scale < v) {
      ssq = 1.0 + ssq * (scale / v) * (scale / v);
      scale = v;
    } else {
      ssq += (v / scale) * (v / scale);
    }
  }
  return scale * std::sqrt(ssq);
}

__attribute__((visibility("default"))) double dasum_(const int* n, const double* x, const int* incx) {
  if (*n < 1 || *incx < 1) return 0.0;
  double sum = 0.0;
  for (long i = 0; i < *n; ++i) sum += std::abs(x[i * *incx]);
  return sum;
}

}  // extern "C"

namespace pendubench {

std::mutex& IpoptMutex() {
  static std::mutex m;
  return m;
}

Ipopt::SmartPtr<Ipopt::IpoptApplication> NewIpoptApplication(bool console) {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_TRIM_THRESHOLD, 32 << 20);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
  });
  return new Ipopt::IpoptApplication(console);
}

const char* IpoptStatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

}  // namespace pendubench
