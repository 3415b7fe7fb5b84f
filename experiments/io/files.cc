#include "experiments/io/files.h"

#include "core/toml_view.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pendubench {

nlohmann::json ReportJson(const TerminalReport& r) {
  nlohmann::json j;
  j["ok"] = r.ok;
  j["integrator"] = r.integrator;
  j["q1"] = r.x.q1;
  j["q2"] = r.x.q2;
  j["dq1"] = r.x.dq1;
  j["dq2"] = r.x.dq2;
  j["E"] = r.energy;
  j["ft"] = r.ft;
  j["err_q1"] = r.err_q1;
  j["err_q2"] = r.err_q2;
  j["tf_s"] = r.tf_s;
  j["peak_torque_nm"] = r.peak_torque_nm;
  j["effort"] = r.effort;
  // Joints 3..n of a chain (joints 1 and 2 are the keys above).
  for (size_t k = 2; k < r.q.size(); ++k) {
    const std::string n = std::to_string(k + 1);
    j["q" + n] = r.q[k];
    j["dq" + n] = r.dq[k];
    j["err_q" + n] = r.err_q[k];
  }
  if (!r.message.empty()) j["message"] = r.message;
  return j;
}

std::string ReportText(const TerminalReport& r, const Case& c) {
  if (c.chain) {  // one column per joint
    std::ostringstream s;
    char buf[64];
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
    s << "links       " << c.chain->links << ", passive joints";
    for (int j : c.chain->passive) s << ' ' << j;
    s << "\n";
    row("q(tf)      ", r.q, "%+.10f", " rad");
    row("target     ", c.target_q, "%+.6f", " rad");
    row("q'(tf)     ", r.dq, "%+.3e", " rad/s");
    row("errors     ", r.err_q, "%+.3e", " rad");
    std::snprintf(buf, sizeof buf, "%.3e", r.energy);
    s << "E(tf)       " << buf << " J\n";
    std::snprintf(buf, sizeof buf, "%.3e   (eps0 %.0e: %s)", r.ft, c.eps0, r.ok && r.ft <= c.eps0 ? "met" : "not met");
    s << "ft          " << buf << "\n";
    std::snprintf(buf, sizeof buf, "%.6f", r.tf_s);
    s << "tf          " << buf << " s\n";
    std::snprintf(buf, sizeof buf, "%.4f", r.peak_torque_nm);
    s << "peak |u|    " << buf << " N m (largest over the active joints)\n";
    std::snprintf(buf, sizeof buf, "%.4f", r.effort);
    s << "int u^2 dt  " << buf << " N^2 m^2 s (summed over the active joints)\n";
    return s.str();
  }
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "case        %s (%s)\n"
                "integrator  %s%s%s\n"
                "q(tf)       %+.10f %+.10f rad   (target %+.6f %+.6f)\n"
                "q'(tf)      %+.3e %+.3e rad/s\n"
                "errors      %+.3e %+.3e rad\n"
                "E(tf)       %.3e J\n"
                "ft          %.3e   (eps0 %.0e: %s)\n"
                "tf          %.6f s\n"
                "peak |u|    %.4f N m\n"
                "int u^2 dt  %.4f N^2 m^2 s\n",
                c.name.c_str(), c.source.c_str(), r.integrator.c_str(), r.ok ? "" : "  FAILED: ", r.message.c_str(),
                r.x.q1, r.x.q2, c.target.q1, c.target.q2, r.x.dq1, r.x.dq2, r.err_q1, r.err_q2, r.energy, r.ft,
                c.eps0, r.ok && r.ft <= c.eps0 ? "met" : "not met", r.tf_s, r.peak_torque_nm, r.effort);
  return buf;
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const fs::path tmp = target.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, target);
}

std::string TrajectoryCsv(const std::vector<Sample>& samples, const PendubotModel& model) {
  std::ostringstream s;
  s << "t_s,q1,q2,dq1,dq2,tau1_nm,d1_nm,d_hat1_nm,d_hat2_nm,energy_j,momentum\n";
  for (const Sample& p : samples) {
    s << FormatNumber(p.t) << ',' << FormatNumber(p.x.q1) << ',' << FormatNumber(p.x.q2) << ',' << FormatNumber(p.x.dq1) << ',' << FormatNumber(p.x.dq2) << ','
      << FormatNumber(p.tau1) << ',' << FormatNumber(p.d1) << ',' << FormatNumber(p.d_hat1) << ',' << FormatNumber(p.d_hat2) << ','
      << FormatNumber(model.KineticEnergy(p.x)) << ',' << FormatNumber(model.AngularMomentum(p.x)) << '\n';
  }
  return s.str();
}

std::string ChainTrajectoryCsv(const std::vector<ChainSample>& samples, const ChainSteering& chain) {
  std::ostringstream s;
  const int n = chain.links();
  s << "t_s";
  for (const char* prefix : {"q", "dq"})
    for (int j = 1; j <= n; ++j) s << ',' << prefix << j;
  for (int j = 1; j <= n; ++j) s << ",tau" << j << "_nm";
  s << ",energy_j,momentum\n";
  std::vector<double> x(2 * n);
  for (const ChainSample& p : samples) {
    s << FormatNumber(p.t);
    for (int j = 0; j < n; ++j) s << ',' << FormatNumber(p.q[j]);
    for (int j = 0; j < n; ++j) s << ',' << FormatNumber(p.dq[j]);
    for (int j = 0; j < n; ++j) s << ',' << FormatNumber(p.tau[j]);
    std::copy(p.q.begin(), p.q.end(), x.begin());
    std::copy(p.dq.begin(), p.dq.end(), x.begin() + n);
    s << ',' << FormatNumber(chain.KineticEnergy(x)) << ',' << FormatNumber(chain.AngularMomentum(x)) << '\n';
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
  const toml::table report{{"integrator", verified.integrator},
                           {"ft", verified.ft},
                           {"tf_s", verified.tf_s},
                           {"err_q1", verified.err_q1},
                           {"err_q2", verified.err_q2},
                           {"dq1", verified.x.dq1},
                           {"dq2", verified.x.dq2},
                           {"peak_torque_nm", verified.peak_torque_nm},
                           {"effort", verified.effort}};
  // The seed is a string: TOML integers are signed 64-bit and seeds use all 64 bits.
  const toml::table file{{"case", c.name},        {"optimizer", optimizer}, {"seed", std::to_string(seed)},
                         {"fixed", fixed},        {"theta", values},        {"verified", report}};
  std::ostringstream s;
  s << "# pendubench solution: load with `pendubench simulate CASE --theta-file FILE`; [theta] lists every\n"
       "# parameter by name, `fixed` those the case fixes; [verified] is the reference integrator's report.\n"
    << file << "\n";
  return s.str();
}

std::vector<double> ReadSolutionTheta(const std::string& path, const ControllerLayout& layout) {
  const toml::table table = ParseTomlFile(path, "solution");
  const TomlView root(table, "", path);
  const TomlView th = root.RequiredTable("theta", "the parameter values by name");
  std::vector<std::string> names;
  for (const ParameterSpec& p : layout.parameters()) names.push_back(p.name);
  th.AllowOnly(names);
  std::vector<double> full;
  for (const ParameterSpec& p : layout.parameters()) {
    if (!th.Has(p.name)) {
      if (p.free) th.Fail(p.name, "missing; required: a number (a free parameter)");
      full.push_back(p.value);
      continue;
    }
    full.push_back(th.Number(p.name, NumberRule::Finite()));
  }
  try {
    return layout.ThetaFromFull(full);
  } catch (const std::invalid_argument& e) {
    th.FailAt("theta", e.what());
  }
}

std::vector<double> ParseThetaList(const std::string& text, const ControllerLayout& layout, const std::string& flag) {
  std::vector<double> theta;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw std::invalid_argument(flag + ": '" + item + "' is not a finite number");
    theta.push_back(v);
  }
  if (static_cast<int>(theta.size()) != layout.num_free()) {
    const std::string names = Join(layout.free_names(), ",");
    throw std::invalid_argument(flag + ": expected " + std::to_string(layout.num_free()) + " values (" + names +
                                "), got " + std::to_string(theta.size()));
  }
  return theta;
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
  return j;
}

}  // namespace pendubench
