#pragma once
// Model files (docs/model-format.md): parsing, validation, and the augmented system (10)-(12).
#include <Eigen/Dense>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace spoofguard::models {

enum class ModelKind { kCarLike, kGeneric };

struct VehicleSection {  // [vehicle], car_like only
  double wheelbase = 0;  // l [m]
  double v_max = 0;      // [m/s]
  double delta_max = 0;  // [rad]
  double k_d = 0;
  double k_psi = 0;
};

struct AlarmSection {  // [alarm], optional, documented defaults
  double threshold = 0.3;        // [m]
  double clear_threshold = 0.15; // [m]
  int on_steps = 5;
  int off_steps = 20;
};

/// A constant of Assumption 3 ("auto": derived from the model's known f) or of the LMI ("search").
struct Assumption3Section {
  std::optional<double> rho;   // nullopt = "auto"
  std::optional<double> beta;  // nullopt = "auto"
  std::optional<double> eta;   // nullopt = "auto"
};
struct LmiSection {
  std::optional<double> epsilon1;  // nullopt = "search"
  std::optional<double> epsilon2;  // nullopt = "search"
  std::optional<double> nu;        // nullopt = "search"
};

/// Operating envelope used by constants searches (optional [envelope] table).
struct EnvelopeSection {
  double max_state_error = 10.0;  // [m or rad], bound on |z~| components
};

/// Normalization and targets of spoofguard-synth's search (optional [synthesis] table,
/// docs/model-format.md). LMI (27) is homogeneous (docs/math.md 6.3): the box on K fixes the scale,
/// so the margin t of M + t I <= 0 is measured relative to k_max.
/// What spoofguard-synth optimizes (docs/synth.md, "Objectives").
enum class SynthesisObjective {
  kMargin,  ///< the largest certified margin of (27)
  kLeak,    ///< the smallest largest leak (docs/identifiability.md) with (27) holding at min_margin
};

/// Which theorem spoofguard-synth's gains must satisfy (docs/synth.md, "Certificates").
enum class SynthesisCertificate {
  kPaper,       ///< Theorem 2 for the printed (22): (27) and alpha (32)
  kRealizable,  ///< Theorem R for the realizable (22), the observer that runs (docs/math.md 10)
  kBoth,        ///< both (the default)
};

struct SynthesisSection {  // [synthesis], optional, documented defaults
  double k_min = 1e-3;              // K >= k_min I (normalization of the homogeneous LMI (27))
  double k_max = 1.0;               // K <= k_max I
  double multiplier_min = 1e-8;     // box of the searched multipliers epsilon1, epsilon2
  double multiplier_max = 1e3;
  double attack_contraction = 0.5;  // target: spectral radius of I - Phi_a^T Xi Phi_a (26) must be <= this
  std::optional<Eigen::MatrixXd> Q; // fixed Q (p x p, p = n + m), else synth searches a diagonal Q
  SynthesisObjective objective = SynthesisObjective::kMargin;
  SynthesisCertificate certificate = SynthesisCertificate::kBoth;
  /// objective "leak": (27) must keep at least this margin (relative to k_max, like t); absent =
  /// half the largest margin found
  std::optional<double> min_margin;
  /// states (indices into x) not corrected from the measurement: rows of K^-1 L^T fixed to zero, the
  /// paper's structure (x^ is dead reckoning; every state under certificate "paper" or "both", any
  /// subset under "realizable"); empty: every state may be corrected
  std::vector<int> dead_reckoning;
};

/// Bounds of spoofguard-verify's checks (optional [verify] table, docs/model-format.md).
struct VerifySection {
  /// check 7 fails when a unit step attack leaves more than this in the state estimate (per
  /// channel); 1 = the whole attack: above it the estimate takes more than the attack itself
  double leak_bound = 1.0;
};

struct Model {
  std::string name;             // [model] name, a C++ identifier
  ModelKind kind = ModelKind::kCarLike;
  double dt = 0;                // [model] dt > 0
  std::filesystem::path source; // file it was read from (empty when parsed from text)
  std::string source_sha256;    // SHA-256 (hex) of the file's bytes
  std::string description;      // [model] description (optional, free text)
  bool has_vehicle = false;     // [vehicle] given (always true for car_like)
  VehicleSection vehicle;
  Eigen::MatrixXd A;            // n x n ([linear] A; I_3 for car_like)
  Eigen::MatrixXd C;            // m x n
  Eigen::MatrixXd Phi;          // m x q
  Eigen::MatrixXd A_f;          // m x m, -A_f Hurwitz
  /// [sensors] sample_period: per output channel, in steps of dt (>= 1; 1 = sampled every step,
  /// the default). Channels with the same period are one source, sampled together (docs/math.md
  /// 10.9). Empty only for a Model built in code: then every channel is sampled every step.
  std::vector<int> sample_period_steps;
  Assumption3Section assumption3;
  LmiSection lmi;
  AlarmSection alarm;
  EnvelopeSection envelope;
  SynthesisSection synthesis;
  VerifySection verify;

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(C.rows()); }
  int q() const { return static_cast<int>(Phi.cols()); }
  int p() const { return n() + m(); }
  /// sample_period_steps, or every channel at period 1 when it is empty.
  std::vector<int> channel_periods() const {
    return sample_period_steps.empty() ? std::vector<int>(static_cast<std::size_t>(m()), 1) : sample_period_steps;
  }
};

/// Reads and validates a model file; throws InputError naming file and key on any problem
/// (unknown key, wrong shape, non-finite number, dt <= 0, -A_f not Hurwitz, ...).
Model load_model(const std::filesystem::path& file);
/// Same, from text; `file_label` is used in error messages (source stays empty, source_sha256 is
/// the SHA-256 of `toml_text`).
Model parse_model(std::string_view toml_text, const std::string& file_label);

/// The augmented system (10)-(12): z = [x; w], z_{k+1} = Aa z + fa + Phi_a theta, h = Ca z.
struct AugmentedSystem {
  Eigen::MatrixXd A_ft;   // dt A_f (m x m)
  Eigen::MatrixXd Aa;     // [A 0; A_ft C  I - A_ft] (p x p)
  Eigen::MatrixXd Phi_a;  // [0; A_ft Phi] (p x q)
  Eigen::MatrixXd Ca;     // [0 I_m] (m x p)
};
AugmentedSystem augment(const Model& model);

/// f of (7) for car_like: dt [v cos phi, v sin phi, v/l tan delta] (errata (6): v/l).
/// u = [v, delta]. For kGeneric models f is unknown: throws common::InternalError.
Eigen::VectorXd nonlinearity(const Model& model, const Eigen::VectorXd& x, const Eigen::Vector2d& u);

/// Matrices the runtime needs, derived from candidate gains K (p x p), L (m x p), Q (p x p):
/// correction_gain = K^-1 L^T (21), xi = 2 (Phi_a Phi_a^T + Q)^-1 (24), attack_gain = Phi_a^T Xi,
/// initial_state_map = C^+. Throws NumericalError when K or Phi_a Phi_a^T + Q is singular,
/// not positive definite or ill-conditioned (condition number > 1e12), or any result is non-finite.
struct ObserverMatrices {
  Eigen::MatrixXd correction_gain;    // p x m
  Eigen::MatrixXd xi;                 // p x p
  Eigen::MatrixXd attack_gain;        // q x p
  Eigen::MatrixXd initial_state_map;  // n x m
};
ObserverMatrices derive_observer_matrices(const Model& model, const Eigen::MatrixXd& K,
                                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Q);

}  // namespace spoofguard::models
