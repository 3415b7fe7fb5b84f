#include "experiments/io/files.h"

#include <unistd.h>
#include "core/format.h"
#include "core/toml_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pendubench {

nlohmann::json ClosedLoopJson(const Case& c, const SteeringProblem::ClosedLoopRun& run) {
  return {{"disturbance", run.disturbance},
          {"mismatch", run.mismatch ? nlohmann::json(c.mismatch) : nlohmann::json(nullptr)},
          {"observer", run.observer},
          {"gain", run.observer ? nlohmann::json(run.gain) : nlohmann::json(nullptr)},
          {"gain_from", run.gain_from},
          {"horizon_s", run.horizon_s},
          {"at_horizon", ReportJson(run.at_horizon)},
          {"max_angle_error_after_tf", run.max_angle_error_after_tf}};
}

nlohmann::json ReportJson(const TerminalReport& r) {
  nlohmann::json j;
  j["ok"] = r.ok;
  j["integrator"] = r.integrator;
  for (size_t k = 0; k < r.q.size(); ++k) j["q" + std::to_string(k + 1)] = r.q[k];
  for (size_t k = 0; k < r.dq.size(); ++k) j["dq" + std::to_string(k + 1)] = r.dq[k];
  j["E"] = r.energy;
  j["ft"] = r.ft;
  if (!std::isnan(r.ft_check)) j["ft_check"] = r.ft_check;  // the reference's check setting, where it has one
  for (size_t k = 0; k < r.err_q.size(); ++k) j["err_q" + std::to_string(k + 1)] = r.err_q[k];
  j["tf_s"] = r.tf_s;
  j["peak_torque_nm"] = r.peak_torque_nm;
  j["effort"] = r.effort;
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

std::string ReportText(const TerminalReport& r, const Case& c) {
  std::ostringstream s;
  char buf[96];
  auto row = [&](const char* label, const std::vector<double>& v, const char* fmt, const char* unit) {
    s << label;
    for (double x : v) {
      std::snprintf(buf, sizeof buf, fmt, x);
      s << ' ' << buf;
    }
    s << unit << "\n";
  };
  s << "case        " << c.name << " (" << c.source << ")\n";
  s << "integrator  " << r.integrator << (r.ok ? "" : "  FAILED: ") << r.message << "\n";
  s << "links       " << c.links() << ", passive joints";
  for (int j : c.model.passive) s << ' ' << j;
  s << "\n";
  row("q(tf)      ", r.q, "%+.10f", " rad");
  row("target     ", c.target_q, "%+.6f", " rad");
  row("q'(tf)     ", r.dq, "%+.3e", " rad/s");
  row("errors     ", r.err_q, "%+.3e", " rad");
  std::snprintf(buf, sizeof buf, "%.3e", r.energy);
  s << "E(tf)       " << buf << " J\n";
  std::snprintf(buf, sizeof buf, "%.3e   (eps0 %.0e: %s)", r.ft, c.eps0,
                Judge(r, c.eps0) == Verdict::kSuccess ? "met" : "not met");
  s << "ft          " << buf << "\n";
  if (!std::isnan(r.ft_check)) {
    std::snprintf(buf, sizeof buf, "%.3e   (Runge-Kutta-Fehlberg 7(8) at the same tolerances: %s)", r.ft_check,
                  ToString(Judge(r, c.eps0)));
    s << "ft check    " << buf << "\n";
  }
  std::snprintf(buf, sizeof buf, "%.6f", r.tf_s);
  s << "tf          " << buf << " s\n";
  std::snprintf(buf, sizeof buf, "%.4f", r.peak_torque_nm);
  s << "peak |u|    " << buf << " N m" << (c.model.active().size() > 1 ? " (largest over the active joints)" : "")
    << "\n";
  std::snprintf(buf, sizeof buf, "%.4f", r.effort);
  s << "int u^2 dt  " << buf << " N^2 m^2 s" << (c.model.active().size() > 1 ? " (summed over the active joints)" : "")
    << "\n";
  return s.str();
}

namespace {

namespace fs = std::filesystem;

// What is at `p` without following a final symlink, as a word for messages; "" for a regular file
// or nothing.
std::string NotARegularFile(const fs::path& p) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (ec || st.type() == fs::file_type::not_found || st.type() == fs::file_type::regular) return "";
  switch (st.type()) {
    case fs::file_type::directory: return "a directory";
    case fs::file_type::symlink: return "a symlink";
    case fs::file_type::block:
    case fs::file_type::character: return "a device";
    case fs::file_type::fifo: return "a pipe";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

// "" when a folder can be made at `dir` (or is there) and written; else the reason.
std::string FolderProblem(const fs::path& dir) {
  fs::path p = dir.empty() ? fs::path(".") : dir;
  std::error_code ec;
  while (!fs::exists(p, ec)) {   // the nearest existing ancestor decides
    if (!p.has_parent_path()) {  // a relative name ("out"): the working folder is above it
      p = fs::path(".");
      break;
    }
    if (p.parent_path() == p) return "no existing folder above it";
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec)) return p.string() + " is not a folder";
  if (::access(p.c_str(), W_OK | X_OK) != 0) return "folder " + p.string() + " is not writable";
  return "";
}

}  // namespace

void CheckOutputFile(const std::string& path, const std::string& flag) {
  if (path.empty()) throw std::invalid_argument(flag + ": must name a file, got an empty path");
  const fs::path p(path);
  if (const std::string kind = NotARegularFile(p); !kind.empty())
    throw std::invalid_argument(flag + " " + path + ": is " + kind + "; allowed: a new or a regular file");
  if (p.filename().empty() || p.filename() == "." || p.filename() == "..")
    throw std::invalid_argument(flag + " " + path + ": names a folder; allowed: a file name");
  if (const std::string why = FolderProblem(p.parent_path()); !why.empty())
    throw std::invalid_argument(flag + " " + path + ": cannot be written (" + why + ")");
}

void CheckOutputFolder(const std::string& path, const std::string& flag) {
  if (path.empty()) throw std::invalid_argument(flag + ": must name a folder, got an empty path");
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw std::invalid_argument(flag + " " + path + ": exists and is not a folder; allowed: a folder or a new path");
  if (const std::string why = FolderProblem(path); !why.empty())
    throw std::invalid_argument(flag + " " + path + ": cannot be written (" + why + ")");
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  if (const std::string kind = NotARegularFile(target); !kind.empty())
    throw std::runtime_error("cannot write " + path + ": it is " + kind + ", not a regular file");
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
  const fs::path tmp = target.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string() + " (disk full?)");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

std::string TrajectoryCsv(const std::vector<Sample>& samples, const SteeringProblem& problem) {
  const Case& c = problem.problem_case();
  const int n = c.links();
  const std::vector<int> active = c.model.active();
  // The disturbance and the observer are defined for the paper's arm: their columns only there.
  const bool disturbance = c.model.IsPaperArm();
  std::ostringstream s;
  s << "t_s";
  for (const char* prefix : {"q", "dq"})
    for (int j = 1; j <= n; ++j) s << ',' << prefix << j;
  for (int j : active) s << ",tau" << j << "_nm";
  if (disturbance) s << ",d1_nm,d_hat1_nm,d_hat2_nm";
  s << ",energy_j,momentum\n";
  std::vector<double> x(2 * n);
  for (const Sample& p : samples) {
    s << FormatNumber(p.t);
    for (int j = 0; j < n; ++j) s << ',' << FormatNumber(p.q[j]);
    for (int j = 0; j < n; ++j) s << ',' << FormatNumber(p.dq[j]);
    for (int j : active) s << ',' << FormatNumber(p.tau[j - 1]);
    if (disturbance) s << ',' << FormatNumber(p.d1) << ',' << FormatNumber(p.d_hat1) << ',' << FormatNumber(p.d_hat2);
    std::copy(p.q.begin(), p.q.end(), x.begin());
    std::copy(p.dq.begin(), p.dq.end(), x.begin() + n);
    s << ',' << FormatNumber(problem.KineticEnergy(x)) << ',' << FormatNumber(problem.AngularMomentum(x)) << '\n';
  }
  return s.str();
}

std::string SolutionToml(const Case& c, const std::string& optimizer, uint64_t seed, std::span<const double> theta,
                         const TerminalReport& verified) {
  toml::table values, fixed_names;
  toml::array fixed;
  const std::vector<double> full = c.layout.FullValues(theta);
  for (size_t j = 0; j < full.size(); ++j) {
    const ParameterSpec& p = c.layout.parameters()[j];
    values.insert(p.name, full[j]);
    if (!p.free) fixed.push_back(p.name);
  }
  toml::table report{{"integrator", verified.integrator},
                     {"ft", verified.ft},
                     {"tf_s", verified.tf_s},
                     {"peak_torque_nm", verified.peak_torque_nm},
                     {"effort", verified.effort}};
  for (size_t k = 0; k < verified.err_q.size() && k < verified.dq.size(); ++k) {
    report.insert("err_q" + std::to_string(k + 1), verified.err_q[k]);
    report.insert("dq" + std::to_string(k + 1), verified.dq[k]);
  }
  // The seed is a string: TOML integers are signed 64-bit and seeds use all 64 bits.
  const toml::table file{{"case", c.name}, {"optimizer", optimizer}, {"seed", std::to_string(seed)},
                         {"fixed", fixed}, {"theta", values},        {"verified", report}};
  std::ostringstream s;
  s << "# pendubench solution: load with `pendubench simulate CASE --theta-file FILE`; [theta] lists every\n"
       "# parameter by name, `fixed` those the case fixes; [verified] is the reference integrator's report.\n"
    << file << "\n";
  return s.str();
}

nlohmann::json ThetaJson(const ControllerLayout& layout, std::span<const double> theta) {
  nlohmann::json j = nlohmann::json::object();
  if (static_cast<int>(theta.size()) != layout.num_free()) return j;
  const std::vector<double> full = layout.FullValues(theta);
  for (size_t k = 0; k < full.size(); ++k) j[layout.parameters()[k].name] = full[k];
  return j;
}

nlohmann::json ResultJson(const Result& r, const ControllerLayout& layout) {
  nlohmann::json j;
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["success"] = r.success;
  j["ft"] = r.ft;
  j["theta"] = ThetaJson(layout, r.theta);
  j["verified"] = ReportJson(r.verified);
  j["rollouts"] = r.rollouts;
  j["derivative_rollouts"] = r.derivative_rollouts;
  j["cost"] = r.cost;
  j["wall_s"] = r.wall_s;
  j["cpu_s"] = r.cpu_s;
  j["backend_code"] = r.backend_code;
  j["backend_reason"] = r.backend_reason;
  j["polish"] = {{"on", r.polish}, {"steps", r.polish_steps}, {"cost", r.polish_cost}};
  return j;
}

}  // namespace pendubench
