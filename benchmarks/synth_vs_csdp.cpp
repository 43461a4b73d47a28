// synth_vs_csdp: spoofguard-synth's margin problem of LMI (27) solved by synth and by CSDP on the
// same instances, side by side in one run (docs/performance.md, "spoofguard-synth against CSDP").
//
//   build/release/bin/synth_vs_csdp [--repetitions R] [--sizes 5,10,20,40] [--seeds S] [--no-paper]
//                                   [--nlopt-max-n N] [--profile [--ipopt-log DIR]]
//
// A plain timing program, not Google Benchmark: CSDP runs as a process (tests/support/csdp_runner.hpp).
// Not run by ctest. Per instance and repetition, in this order:
//   synth ipopt  = MarginProblem (synth::margin_problem_for) + solve_margin(kIpopt) + the certificate
//                  verify::check_lmi at the point found (a free nu takes half the margin, as
//                  synthesize() does; when the margin is not positive synthesize() runs no
//                  certificate and explains the infeasibility with verify::check_detectability,
//                  which is timed in its place);
//   synth nlopt  = the same with solve_margin(kNlopt) (n <= --nlopt-max-n);
//   csdp         = wall time of the csdp process on synth::sdpa_text of the same problem (writing
//                  the text and the file is not included; CSDP's reading of it is).
// Each timing is the median of R repetitions. The constants of Assumption 3 (verify's check, the
// tight values of "auto") are computed once per instance, outside every timing.
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "csdp_runner.hpp"
#include "spoofguard/models/model.hpp"
#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/synth/margin_solver.hpp"
#include "spoofguard/synth/sdpa_export.hpp"
#include "spoofguard/synth/synthesis.hpp"
#include "spoofguard/verify/assumption3.hpp"
#include "spoofguard/verify/detectability.hpp"
#include "spoofguard/verify/lmi.hpp"

namespace {

namespace fs = std::filesystem;
namespace sm = spoofguard::models;
namespace ss = spoofguard::synth;
namespace sv = spoofguard::verify;
using spoofguard::test_support::CsdpResult;

constexpr const char* kUsage = R"(usage: synth_vs_csdp [--repetitions R] [--sizes N1,N2,...] [--seeds S] [--no-paper]
                     [--nlopt-max-n N] [--profile [--ipopt-log DIR]] [--help]

Times spoofguard-synth's margin problem of LMI (27) against CSDP (Debian's coinor-csdp) on the same
instances, side by side (docs/performance.md, "spoofguard-synth against CSDP"). Run it from a Release
build, e.g.

    cmake --preset release && cmake --build --preset release --target synth_vs_csdp
    build/release/bin/synth_vs_csdp

Instances: models/car_like_heading.toml (auto constants, feasible), models/car_like_paper.toml with
rho, beta, eta "auto" (valid constants, infeasible: the heading is undetectable), and generic models
with n states, m = q = max(1, n/4), S seeds per n (default sizes 5,10,20,40, S = 3).

  --repetitions R   timings are the median of R runs (default 3)
  --sizes LIST      generic sizes n (default 5,10,20,40; empty: none)
  --seeds S         generic instances per size (default 3)
  --no-paper        skip the two car-like instances
  --nlopt-max-n N   run the NLopt solver only for n <= N (default 10)
  --profile         instead of the table: where synth's Ipopt time goes, per instance (one run):
                    Ipopt's timing statistics (print_timing_statistics, through an ipopt.opt in a
                    temporary working directory), evaluation counts, each stage's iterations, and
                    timers around MarginProblem's pieces
  --ipopt-log DIR   with --profile: Ipopt's whole log of each instance in DIR/<instance>.log
)";

// ---------------------------------------------------------------------------------------------
// Small helpers.

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double children_cpu_s() {  // user + system time of the waited-for children (csdp)
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

double relative_difference(double a, double b) {
  const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
  return std::abs(a - b) / scale;
}

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

std::string seconds_text(double s) {  // 3 significant digits, no exponent
  if (!std::isfinite(s)) return "-";
  if (s >= 100) return fixed(s, 0);
  if (s >= 10) return fixed(s, 1);
  if (s >= 1) return fixed(s, 2);
  if (s >= 0.1) return fixed(s, 3);
  if (s >= 0.01) return fixed(s, 4);
  return fixed(s, 5);
}

std::string general(double x, int digits) {
  if (!std::isnan(x) && !std::isfinite(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
  return buffer;
}

std::string toml_number(double value) {
  char buffer[40];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
  return std::string(buffer, r.ptr);
}

std::string toml_matrix(const Eigen::MatrixXd& X) {
  std::ostringstream out;
  out << '[';
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    out << (i ? ", [" : "[");
    for (Eigen::Index j = 0; j < X.cols(); ++j) out << (j ? ", " : "") << toml_number(X(i, j));
    out << ']';
  }
  out << ']';
  return out.str();
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("synth_vs_csdp: cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Instances.

struct Instance {
  std::string label;
  std::string group;  ///< "paper" or "n = 5" ...
  int size_class = 0; ///< n of the goal: 3 for the car-like models
  sm::Model model;
};

// Uniform and normal numbers from mt19937_64's standardized output, so a seed gives the same
// instance with every standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  Eigen::MatrixXd normal(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd X(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) X(i, j) = normal();
    }
    return X;
  }

 private:
  std::mt19937_64 engine_;
};

// A generic model of n states with m = q = max(1, n/4) (tests/support/random_generic_models.hpp draws
// m and q at random, so the benchmark makes its own): A = r G / rho(G) with G standard normal and
// r uniform in [0.3, 0.95] (stable, as that generator's stable class), C m x n and Phi m x q
// standard normal, A_f = a I with a uniform in [2, 15], declared rho in [0, 0.1], beta in [0, 0.02],
// eta in [0, 0.02], multipliers searched.
std::string generic_model_toml(int n, std::uint64_t seed, std::string& name) {
  const int m = std::max(1, n / 4), q = m;
  Random random(0x5eed0000ULL + 1000ULL * static_cast<std::uint64_t>(n) + seed);
  const double r = random.uniform(0.3, 0.95);
  const Eigen::MatrixXd G = random.normal(n, n);
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(G, false);
  const Eigen::MatrixXd A = r / eig.eigenvalues().cwiseAbs().maxCoeff() * G;
  const Eigen::MatrixXd C = random.normal(m, n);
  const Eigen::MatrixXd Phi = random.normal(m, q);
  const double a = random.uniform(2.0, 15.0);
  const double rho = random.uniform(0.0, 0.1), beta = random.uniform(0.0, 0.02), eta = random.uniform(0.0, 0.02);
  name = "generic_n" + std::to_string(n) + "_s" + std::to_string(seed);
  std::ostringstream t;
  t << "[model]\nname = \"" << name << "\"\nkind = \"generic\"\ndt = 0.05\n"
    << "description = \"synth_vs_csdp: n " << n << ", m " << m << ", q " << q << ", spectral radius "
    << toml_number(r) << "\"\n"
    << "[linear]\nA = " << toml_matrix(A) << "\n"
    << "[sensors]\nC = " << toml_matrix(C) << "\nPhi = " << toml_matrix(Phi)
    << "\nA_f = " << toml_matrix(a * Eigen::MatrixXd::Identity(m, m)) << "\n"
    << "[assumption3]\nrho = " << toml_number(rho) << "\nbeta = " << toml_number(beta)
    << "\neta = " << toml_number(eta) << "\n"
    << "[lmi]\nepsilon1 = \"search\"\nepsilon2 = \"search\"\nnu = \"search\"\n";
  return t.str();
}

// models/car_like_paper.toml with rho, beta, eta "auto" (the paper's declared rho = -10 is invalid):
// a copy in memory, parsed under the label "<file> (rho, beta, eta auto)".
sm::Model paper_model_with_auto_constants() {
  const fs::path file = fs::path(SPOOFGUARD_SOURCE_DIR) / "models" / "car_like_paper.toml";
  std::string text = read_text(file);
  const std::regex line(R"(^(rho|beta|eta)\s*=\s*[-+0-9.eE]+)", std::regex::multiline);
  const std::string replaced = std::regex_replace(text, line, "$1 = \"auto\"");
  if (replaced == text) throw std::runtime_error("synth_vs_csdp: no rho/beta/eta line in " + file.string());
  return sm::parse_model(replaced, file.string() + " (rho, beta, eta auto)");
}

std::vector<Instance> make_instances(bool paper, const std::vector<int>& sizes, int seeds) {
  std::vector<Instance> out;
  if (paper) {
    out.push_back({"car_like_heading", "paper", 3,
                   sm::load_model(fs::path(SPOOFGUARD_SOURCE_DIR) / "models" / "car_like_heading.toml")});
    out.push_back({"car_like_paper (auto)", "paper", 3, paper_model_with_auto_constants()});
  }
  for (const int n : sizes) {
    for (int s = 1; s <= seeds; ++s) {
      std::string name;
      const std::string toml = generic_model_toml(n, static_cast<std::uint64_t>(s), name);
      out.push_back({name, "n = " + std::to_string(n), n, sm::parse_model(toml, name + ".toml")});
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// One run of each side.

struct SynthRun {
  double build_s = 0, solve_s = 0, certificate_s = 0, total_s = 0, cpu_s = 0;
  ss::MarginSolution solution;
  std::string certificate = "-";  ///< "pass", "fail", "inconclusive", or "infeasible (detectability)"
  double certified_margin = std::nan("");
};

SynthRun run_synth(const sm::Model& model, const sv::Assumption3Check& a3, ss::Solver solver,
                   const ss::SolverOptions& options = {}) {
  SynthRun r;
  const double cpu0 = process_cpu_s(), t0 = now_s();
  const ss::MarginProblem problem = ss::margin_problem_for(model, a3);
  const double t1 = now_s();
  r.solution = ss::solve_margin(problem, solver, options);
  const double t2 = now_s();
  const ss::MarginSolution& sol = r.solution;
  sv::LmiConstants constants = problem.constants(sol.x);
  if (problem.free().nu) constants.nu = sol.margin > 0 ? sol.margin / 2 : 0.0;  // as synthesize()
  if (sol.margin > 0 && std::isfinite(sol.margin)) {
    const sv::LmiCheck check =
        sv::check_lmi(problem.system(), problem.K(sol.x), problem.L(sol.x), constants, sv::LmiConstantSources{});
    r.certificate = sv::to_string(check.verdict);
    r.certified_margin = check.margin;
  } else {
    const sv::DetectabilityCheck d =
        sv::check_detectability(model, problem.system(), sv::lmi_coefficients(constants).c1);
    r.certificate = d.modes.empty() ? "infeasible" : "infeasible (undetectable)";
  }
  const double t3 = now_s();
  r.cpu_s = process_cpu_s() - cpu0;
  r.build_s = t1 - t0;
  r.solve_s = t2 - t1;
  r.certificate_s = t3 - t2;
  r.total_s = t3 - t0;
  return r;
}

struct CsdpRun {
  double wall_s = 0, cpu_s = 0;
  std::optional<double> own_time_s;  ///< CSDP's "Total time", if its build prints timers
  int iterations = 0;
  CsdpResult result;
};

CsdpRun run_csdp(const std::string& sdpa) {
  CsdpRun r;
  const double cpu0 = children_cpu_s();
  r.result = spoofguard::test_support::run_csdp_on_text(sdpa);
  r.cpu_s = children_cpu_s() - cpu0;
  r.wall_s = r.result.seconds;
  std::istringstream lines(r.result.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("Iter:", 0) == 0) ++r.iterations;
    const std::size_t at = line.find("Total time:");
    if (at != std::string::npos) r.own_time_s = std::strtod(line.c_str() + at + 11, nullptr);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// The measurement of one instance.

struct Row {
  const Instance* instance = nullptr;
  Eigen::Index n = 0, m = 0, q = 0, p = 0, variables = 0;
  double export_s = 0;
  std::vector<SynthRun> ipopt, nlopt;
  std::vector<CsdpRun> csdp;
};

template <class Run, class Get>
double median_of(const std::vector<Run>& runs, Get get) {
  std::vector<double> v;
  for (const Run& r : runs) v.push_back(get(r));
  return median(v);
}

Row measure(const Instance& instance, int repetitions, int nlopt_max_n) {
  Row row;
  row.instance = &instance;
  const sv::Assumption3Check a3 = sv::check_assumption3(instance.model);
  const ss::MarginProblem problem = ss::margin_problem_for(instance.model, a3);
  row.n = instance.model.n();
  row.m = instance.model.m();
  row.q = instance.model.q();
  row.p = problem.p();
  row.variables = problem.size();
  const double e0 = now_s();
  const std::string sdpa = ss::sdpa_text(problem, "synth_vs_csdp: " + instance.label);
  row.export_s = now_s() - e0;
  const bool with_nlopt = row.n <= nlopt_max_n;
  for (int k = 0; k < repetitions; ++k) {
    row.ipopt.push_back(run_synth(instance.model, a3, ss::Solver::kIpopt));
    if (with_nlopt) row.nlopt.push_back(run_synth(instance.model, a3, ss::Solver::kNlopt));
    row.csdp.push_back(run_csdp(sdpa));
    std::cerr << "synth_vs_csdp: " << instance.label << " repetition " << (k + 1) << "/" << repetitions
              << ": ipopt " << seconds_text(row.ipopt.back().total_s) << " s"
              << (with_nlopt ? ", nlopt " + seconds_text(row.nlopt.back().total_s) + " s" : std::string())
              << ", csdp " << seconds_text(row.csdp.back().wall_s) << " s\n";
  }
  return row;
}

double goal_ratio(int size_class) { return size_class <= 20 ? 1.0 : 2.0; }

void print_tables(const std::vector<Row>& rows, int repetitions) {
  std::cout << "\nMedian of " << repetitions << " repetitions; seconds of wall time. synth ipopt = MarginProblem + "
            << "solve_margin(ipopt) + certificate (check_lmi); nlopt likewise; csdp = the csdp process.\n\n";
  std::cout << "| instance | n | m | q | p | variables | synth ipopt s | of which certificate s | nlopt s | csdp s "
               "| ipopt / csdp | goal | t ipopt | t nlopt | t csdp | rel. diff ipopt-csdp | rel. diff nlopt-csdp "
               "| certificate |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const double ipopt = median_of(r.ipopt, [](const SynthRun& x) { return x.total_s; });
    const double cert = median_of(r.ipopt, [](const SynthRun& x) { return x.certificate_s; });
    const double nlopt = median_of(r.nlopt, [](const SynthRun& x) { return x.total_s; });
    const double csdp = median_of(r.csdp, [](const CsdpRun& x) { return x.wall_s; });
    const double t_ipopt = r.ipopt.front().solution.margin;
    const double t_nlopt = r.nlopt.empty() ? std::nan("") : r.nlopt.front().solution.margin;
    const double t_csdp = r.csdp.front().result.margin();
    const double ratio = ipopt / csdp;
    const double goal = goal_ratio(r.instance->size_class);
    std::cout << "| " << r.instance->label << " | " << r.n << " | " << r.m << " | " << r.q << " | " << r.p << " | "
              << r.variables << " | " << seconds_text(ipopt) << " | " << seconds_text(cert) << " | "
              << seconds_text(nlopt) << " | " << seconds_text(csdp) << " | " << fixed(ratio, 2) << " | "
              << (ratio <= goal ? "met" : "missed") << " (<= " << fixed(goal, 0) << ") | " << general(t_ipopt, 7)
              << " | " << general(t_nlopt, 7) << " | " << general(t_csdp, 7) << " | "
              << general(relative_difference(t_ipopt, t_csdp), 2) << " | "
              << (r.nlopt.empty() ? std::string("-") : general(relative_difference(t_nlopt, t_csdp), 2)) << " | "
              << r.ipopt.front().certificate << " |\n";
  }

  std::cout << "\nDetails (medians): synth's parts, CPU times, iterations, CSDP's status.\n\n";
  std::cout << "| instance | build s | ipopt solve s | certificate s | synth ipopt cpu s | ipopt iterations (stages) "
               "| ipopt status | nlopt evaluations | csdp cpu s | csdp iterations | csdp status | csdp own time "
               "| sdpa_text s (not timed) |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const ss::MarginSolution& s = r.ipopt.front().solution;
    const CsdpRun& c = r.csdp.front();
    std::cout << "| " << r.instance->label << " | "
              << seconds_text(median_of(r.ipopt, [](const SynthRun& x) { return x.build_s; })) << " | "
              << seconds_text(median_of(r.ipopt, [](const SynthRun& x) { return x.solve_s; })) << " | "
              << seconds_text(median_of(r.ipopt, [](const SynthRun& x) { return x.certificate_s; })) << " | "
              << seconds_text(median_of(r.ipopt, [](const SynthRun& x) { return x.cpu_s; })) << " | "
              << s.iterations << " (" << s.stages << ") | " << ss::to_string(s.status) << " | "
              << (r.nlopt.empty() ? std::string("-") : std::to_string(r.nlopt.front().solution.iterations)) << " | "
              << seconds_text(median_of(r.csdp, [](const CsdpRun& x) { return x.cpu_s; })) << " | " << c.iterations
              << " | " << c.result.status << " | "
              << (c.own_time_s ? seconds_text(median_of(r.csdp, [](const CsdpRun& x) { return x.own_time_s.value_or(NAN); }))
                               : std::string("not printed"))
              << " | " << seconds_text(r.export_s) << " |\n";
  }

  // Verdicts per size: the worst ratio over the instances of the group.
  std::cout << "\nGoal (synth ipopt incl. certificate vs csdp, wall): not slower up to n = 20, within 2x at n = 40.\n\n";
  std::map<int, std::pair<double, std::string>> worst;
  for (const Row& r : rows) {
    const double ratio = median_of(r.ipopt, [](const SynthRun& x) { return x.total_s; }) /
                         median_of(r.csdp, [](const CsdpRun& x) { return x.wall_s; });
    auto& w = worst[r.instance->size_class];
    if (w.second.empty() || ratio > w.first) w = {ratio, r.instance->group};
  }
  for (const auto& [size, w] : worst) {
    const double goal = goal_ratio(size);
    std::cout << "- " << w.second << ": worst ipopt / csdp = " << fixed(w.first, 2) << " (goal <= " << fixed(goal, 0)
              << "): " << (w.first <= goal ? "met" : "MISSED") << "\n";
  }
}

// ---------------------------------------------------------------------------------------------
// --profile: where synth's Ipopt time goes.

// Sums, over Ipopt's stages, the "Name....: cpu (sys: s wall: w)" timing lines (wall) and the
// "Number of ... evaluations = k" / "Total CPU secs in ..." lines of its log; and per stage (one
// OptimizeTNLP call each) the iterations, the last dual infeasibility, the iterations that needed a
// Hessian regularization (lg(rg) not "-"), the line-search backtracks, and synth's stage line.
struct StageSummary {
  int iterations = 0, regularized = 0, backtracks = 0;
  double last_inf_du = std::nan(""), last_alpha = std::nan("");
  std::string synth_line;
};

struct IpoptLogSums {
  std::vector<std::string> order;
  std::map<std::string, double> wall;
  std::map<std::string, double> counts;
  std::vector<StageSummary> stages;
};

IpoptLogSums parse_ipopt_log(const std::string& log) {
  IpoptLogSums sums;
  const std::regex timing(R"(^(\s*[A-Za-z0-9 ]+?)\.*:\s+([0-9.eE+-]+)\s+\(sys:\s+([0-9.eE+-]+)\s+wall:\s+([0-9.eE+-]+)\))");
  const std::regex count(R"(^(Number of [A-Za-z ]+?|Total CPU secs in [A-Za-z/() ]+?)\s*=\s*([0-9.eE+-]+))");
  const std::regex iteration(R"(^\s*([0-9]+)r?\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+([0-9]+)\s*$)");
  StageSummary stage;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, timing)) {
      const std::string name = match[1];
      if (!sums.wall.count(name)) sums.order.push_back(name);
      sums.wall[name] += std::stod(match[4]);
    } else if (std::regex_search(line, match, count)) {
      sums.counts[match[1]] += std::stod(match[2]);
    } else if (std::regex_match(line, match, iteration)) {
      stage.iterations = std::stoi(match[1]);
      stage.last_inf_du = std::strtod(match[4].str().c_str(), nullptr);
      stage.last_alpha = std::strtod(match[9].str().c_str(), nullptr);
      if (match[7] != "-") ++stage.regularized;
      stage.backtracks += std::max(0, std::stoi(match[10]) - 1);
    } else if (line.rfind("spoofguard-synth: ipopt stage", 0) == 0) {
      stage.synth_line = line;
      sums.stages.push_back(stage);
      stage = StageSummary{};
    }
  }
  return sums;
}

// Mean seconds of f over at least 3 calls and at least 0.2 s.
template <class F>
double time_call(F&& f) {
  int calls = 0;
  const double t0 = now_s();
  double elapsed = 0;
  while (calls < 3 || elapsed < 0.2) {
    f();
    ++calls;
    elapsed = now_s() - t0;
  }
  return elapsed / calls;
}

class WorkingDirectory {  // chdir into a fresh temporary directory holding ipopt.opt; back on exit
 public:
  explicit WorkingDirectory(const std::string& ipopt_options) : previous_(fs::current_path()) {
    std::string pattern = (fs::temp_directory_path() / "synth_vs_csdp_XXXXXX").string();
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("synth_vs_csdp: mkdtemp failed");
    path_ = buffer.data();
    std::ofstream(path_ / "ipopt.opt") << ipopt_options;
    fs::current_path(path_);
  }
  ~WorkingDirectory() {
    std::error_code ignored;
    fs::current_path(previous_, ignored);
    fs::remove_all(path_, ignored);
  }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  fs::path previous_, path_;
};

void profile(const Instance& instance, const std::string& log_dir) {
  const sv::Assumption3Check a3 = sv::check_assumption3(instance.model);
  const ss::MarginProblem problem = ss::margin_problem_for(instance.model, a3);
  std::ostringstream log;
  SynthRun run;
  {
    const WorkingDirectory dir("print_timing_statistics yes\n");
    ss::SolverOptions options;
    options.log = &log;
    run = run_synth(instance.model, a3, ss::Solver::kIpopt, options);
  }
  if (!log_dir.empty()) {
    fs::create_directories(log_dir);
    std::ofstream(fs::path(log_dir) / (instance.model.name + ".log")) << log.str();
  }
  const IpoptLogSums sums = parse_ipopt_log(log.str());
  const ss::MarginSolution& sol = run.solution;
  std::cout << "\n### " << instance.label << " (p = " << problem.p() << ", " << problem.size() << " variables + t, "
            << "Hessian " << problem.size() + 1 << " x " << problem.size() + 1 << " dense)\n\n";
  std::cout << "synth ipopt " << seconds_text(run.total_s) << " s (solve " << seconds_text(run.solve_s)
            << " s, certificate " << seconds_text(run.certificate_s) << " s), " << sol.iterations << " iterations in "
            << sol.stages << " stages, margin " << general(sol.margin, 7) << ", " << ss::to_string(sol.status) << "\n\n";
  std::cout << "Ipopt's counts and CPU split, summed over the stages:\n\n";
  for (const auto& [name, value] : sums.counts) std::cout << "    " << name << " = " << general(value, 6) << "\n";
  std::cout << "\nStages (one Ipopt solve each): iterations, Hessian regularizations, line-search backtracks, "
               "last inf_du, last alpha_pr; synth's stage line:\n\n";
  for (const StageSummary& st : sums.stages) {
    std::cout << "    " << st.iterations << " it, " << st.regularized << " regularized, " << st.backtracks
              << " backtracks, inf_du " << general(st.last_inf_du, 3) << ", alpha " << general(st.last_alpha, 3)
              << " | " << st.synth_line.substr(std::strlen("spoofguard-synth: ")) << "\n";
  }
  std::cout << "\nIpopt's timing statistics (wall s, summed over the stages):\n\n";
  for (const std::string& name : sums.order) {
    std::cout << "    " << name << std::string(name.size() < 40 ? 40 - name.size() : 1, '.') << " "
              << seconds_text(sums.wall.at(name)) << "\n";
  }
  if (sums.wall.count("OverallAlgorithm")) {
    std::cout << "\n    solve_margin outside Ipopt's OverallAlgorithm (per-stage set-up: OptimizeTNLP's option "
                 "checks, algorithm objects, MUMPS start; synth's own stage loop): "
              << seconds_text(run.solve_s - sums.wall.at("OverallAlgorithm")) << " s over " << sol.stages
              << " stages\n";
  }

  // Timers around the pieces of one evaluation (evaluate() of the barrier: M(x), three Cholesky
  // factorizations and inverses) and of one Hessian (lmi_quadratic_form and the rest of eval_h).
  const Eigen::Index N = problem.lmi_rows(), p = problem.p();
  const Eigen::VectorXd x = sol.x;
  const double t = sol.margin - 1e-3 * problem.normalization().k_max;
  const Eigen::MatrixXd S1 = -(problem.lmi(x) + t * Eigen::MatrixXd::Identity(N, N));
  Eigen::MatrixXd W1 = S1.llt().solve(Eigen::MatrixXd::Identity(N, N));
  W1 = 0.5 * (W1 + W1.transpose()).eval();
  const Eigen::MatrixXd W2 = Eigen::MatrixXd::Identity(p, p);
  double sink = 0;
  const double lmi_s = time_call([&] { sink += problem.lmi(x)(0, 0); });
  const double factor_s = time_call([&] {
    const Eigen::LLT<Eigen::MatrixXd> llt(S1);
    sink += llt.solve(Eigen::MatrixXd::Identity(N, N))(0, 0);
  });
  const double small_factor_s = time_call([&] {
    const Eigen::LLT<Eigen::MatrixXd> llt(W2);
    sink += llt.solve(Eigen::MatrixXd::Identity(p, p))(0, 0);
  });
  const double qf_s = time_call([&] { sink += problem.lmi_quadratic_form(W1)(0, 0); });
  const double kqf_s = time_call([&] { sink += problem.k_quadratic_form(W2)(0, 0); });
  const double adjoint_s = time_call([&] { sink += problem.lmi_adjoint(W1)(0); });
  const double square_s = time_call([&] { sink += (W1 * W1).eval()(0, 0); });
  const Eigen::Index h = problem.size() + 1;
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(h, h);
  H.topLeftCorner(problem.size(), problem.size()) += problem.lmi_quadratic_form(W1);
  const double dense_llt_s = time_call([&] { sink += Eigen::LLT<Eigen::MatrixXd>(H).matrixLLT()(0, 0); });
  const double hessians = sums.counts.count("Number of Lagrangian Hessian evaluations")
                              ? sums.counts.at("Number of Lagrangian Hessian evaluations")
                              : NAN;
  const double objectives = sums.counts.count("Number of objective function evaluations")
                                ? sums.counts.at("Number of objective function evaluations")
                                : NAN;
  const double eval_s = lmi_s + factor_s + 2 * small_factor_s;
  const double hessian_s = qf_s + 2 * kqf_s + square_s + adjoint_s;
  std::cout << "\nTimers (one call, mean):\n\n"
            << "    MarginProblem::lmi(x)                        " << seconds_text(lmi_s) << "\n"
            << "    LLT + inverse of S1 (" << N << " x " << N << ")                  " << seconds_text(factor_s) << "\n"
            << "    LLT + inverse of S2 or S3 (" << p << " x " << p << ")             " << seconds_text(small_factor_s) << "\n"
            << "    MarginProblem::lmi_quadratic_form(W1)        " << seconds_text(qf_s) << "\n"
            << "    MarginProblem::k_quadratic_form(W2)          " << seconds_text(kqf_s) << "\n"
            << "    MarginProblem::lmi_adjoint(W1)               " << seconds_text(adjoint_s) << "\n"
            << "    W1 * W1                                      " << seconds_text(square_s) << "\n"
            << "    Eigen dense LLT of the Hessian (" << h << " x " << h << ")    " << seconds_text(dense_llt_s) << "\n\n"
            << "Estimate: " << general(objectives, 6) << " evaluations x " << seconds_text(eval_s) << " s = "
            << seconds_text(objectives * eval_s) << " s in evaluate(); " << general(hessians, 6) << " Hessians x "
            << seconds_text(hessian_s) << " s = " << seconds_text(hessians * hessian_s) << " s in eval_h (of which "
            << "lmi_quadratic_form " << seconds_text(hessians * qf_s) << " s); the same Hessians factorized by "
            << "Eigen's dense LLT would take " << seconds_text(hessians * dense_llt_s) << " s."
            << (sink == 12345.678 ? " " : "") << "\n";
}

std::vector<int> parse_sizes(const std::string& text) {
  std::vector<int> sizes;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    const int n = std::stoi(item);
    if (n < 1) throw std::invalid_argument("--sizes: expected positive integers, got " + item);
    sizes.push_back(n);
  }
  return sizes;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    int repetitions = 3, seeds = 3, nlopt_max_n = 10;
    std::vector<int> sizes = {5, 10, 20, 40};
    bool paper = true, with_profile = false;
    std::string ipopt_log;
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(arg + ": expected a value");
        return argv[++i];
      };
      if (arg == "--help" || arg == "-h") {
        std::cout << kUsage;
        return 0;
      } else if (arg == "--repetitions") {
        repetitions = std::stoi(value());
      } else if (arg == "--seeds") {
        seeds = std::stoi(value());
      } else if (arg == "--sizes") {
        sizes = parse_sizes(value());
      } else if (arg == "--nlopt-max-n") {
        nlopt_max_n = std::stoi(value());
      } else if (arg == "--no-paper") {
        paper = false;
      } else if (arg == "--profile") {
        with_profile = true;
      } else if (arg == "--ipopt-log") {
        ipopt_log = value();
      } else {
        throw std::invalid_argument("unknown argument " + arg + " (see --help)");
      }
    }
    if (repetitions < 1 || seeds < 0) throw std::invalid_argument("--repetitions >= 1 and --seeds >= 0 expected");

    const std::vector<Instance> instances = make_instances(paper, sizes, seeds);
    if (with_profile) {
      std::cout << "## Profile of synth's Ipopt solve\n";
      for (const Instance& instance : instances) profile(instance, ipopt_log);
      return 0;
    }
    std::vector<Row> rows;
    for (const Instance& instance : instances) rows.push_back(measure(instance, repetitions, nlopt_max_n));
    print_tables(rows, repetitions);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "synth_vs_csdp: " << e.what() << "\n";
    return 2;
  }
}
