// Observer (21) + realizable (22) against a dense, textbook Eigen implementation written here;
// realizable (22) against the printed (22) (which reads the simulated truth) when C x~ = 0;
// initialization; float against double; per-channel missing measurements against the masked
// update of docs/math.md 4.6 written here.
#include "spoofguard/runtime/observer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "spoofguard/runtime/car_like.hpp"

namespace {

namespace rt = spoofguard::runtime;
using Eigen::MatrixXd;
using Eigen::VectorXd;
constexpr int N = 3;  // car-like

// Gains and the matrices they came from (Eigen, computed here: K^-1 L^T, Xi (24), Phi_a^T Xi).
template <int M, int Q>
struct Design {
  rt::Gains<double, N, M, Q> g{};
  MatrixXd A, C, Phi, Aft, K, L, Qm, Mcorr, Xi, Gamma, Cpinv;
};

template <int R, int S>
void put(const MatrixXd& m, double (&a)[R][S]) {
  ASSERT_EQ(m.rows(), R);
  ASSERT_EQ(m.cols(), S);
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < S; ++j) a[i][j] = m(i, j);
}

template <int M, int Q>
Design<M, Q> make_design(const MatrixXd& A, const MatrixXd& C, const MatrixXd& Phi, const MatrixXd& Aft,
                         const MatrixXd& K, const MatrixXd& L, const MatrixXd& Qm, double dt) {
  constexpr int p = N + M;
  Design<M, Q> d;
  d.A = A;
  d.C = C;
  d.Phi = Phi;
  d.Aft = Aft;
  d.K = K;
  d.L = L;
  d.Qm = Qm;
  d.Mcorr = K.ldlt().solve(L.transpose());  // K^-1 L^T, p x M
  MatrixXd Phia = MatrixXd::Zero(p, Q);
  Phia.bottomRows(M) = Aft * Phi;
  d.Xi = 2.0 * (Phia * Phia.transpose() + Qm).inverse();  // (24)
  d.Gamma = Phia.transpose() * d.Xi;                       // Q x p
  d.Cpinv = C.completeOrthogonalDecomposition().pseudoInverse();
  d.g.dt = dt;
  put(A, d.g.A);
  put(C, d.g.C);
  put(Phi, d.g.Phi);
  put(Aft, d.g.A_ft);
  put(d.Mcorr, d.g.correction_gain);
  put(d.Gamma, d.g.attack_gain);
  put(d.Cpinv, d.g.initial_state_map);
  d.g.vehicle = {3.0, 2.0, 3.14159265358979323846 / 5};
  d.g.controller = {2.0, 2.0};
  d.g.alarm = {1.0, 0.5, 3, 3};
  return d;
}

MatrixXd random_spd(std::mt19937& gen, int n, double shift) {
  std::normal_distribution<double> nd;
  MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = nd(gen);
  return B * B.transpose() + shift * MatrixXd::Identity(n, n);
}

MatrixXd random_matrix(std::mt19937& gen, int r, int c, double scale) {
  std::normal_distribution<double> nd(0.0, scale);
  MatrixXd m(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) m(i, j) = nd(gen);
  return m;
}

template <int M, int Q>
Design<M, Q> random_design(std::mt19937& gen) {
  constexpr int p = N + M;
  std::uniform_real_distribution<double> udt(0.01, 0.1);
  const double dt = udt(gen);
  const MatrixXd A = MatrixXd::Identity(N, N) + random_matrix(gen, N, N, 0.1);
  const MatrixXd C = random_matrix(gen, M, N, 1.0);
  const MatrixXd Phi = random_matrix(gen, M, Q, 1.0);
  // A_f = SPD + skew: -A_f Hurwitz, and not symmetric (so a transposed index shows)
  const MatrixXd S = random_matrix(gen, M, M, 1.0);
  const MatrixXd Aft = dt * (random_spd(gen, M, 5.0) + (S - S.transpose()));
  return make_design<M, Q>(A, C, Phi, Aft, random_spd(gen, p, 1.0), random_matrix(gen, M, p, 1.0),
                           random_spd(gen, p, 0.1), dt);
}

// paper values: A = I, C = [I2 0], Phi = I2, A_ft = 0.5 I2 (dt = 0.05, A_f = 10 I), K = 10 I5,
// L = [0 I2], Q = 0.1 I5
Design<2, 2> paper_design() {
  MatrixXd C = MatrixXd::Zero(2, 3);
  C(0, 0) = C(1, 1) = 1;
  MatrixXd L = MatrixXd::Zero(2, 5);
  L(0, 3) = L(1, 4) = 1;
  return make_design<2, 2>(MatrixXd::Identity(3, 3), C, MatrixXd::Identity(2, 2), 0.5 * MatrixXd::Identity(2, 2),
                           10 * MatrixXd::Identity(5, 5), L, 0.1 * MatrixXd::Identity(5, 5), 0.05);
}

// f of (4)-(6), written out again here
VectorXd f_car(const VectorXd& x, const VectorXd& u, double dt, double l) {
  VectorXd f(3);
  f << dt * u(0) * std::cos(x(2)), dt * u(0) * std::sin(x(2)), dt * u(0) / l * std::tan(u(1));
  return f;
}

// Dense textbook observer: z = [x; w], (11) matrices, (21) with errata, realizable (22), (9).
template <int M, int Q>
struct Reference {
  static constexpr int p = N + M;
  MatrixXd Aa, Phia, Ca, G;
  const Design<M, Q>* d;
  explicit Reference(const Design<M, Q>& design) : d(&design) {
    // Aa = [A 0; A_ft C, I - A_ft], Phi_a = [0; A_ft Phi], Ca = [0 I] of (11)-(12), from the gains arrays
    Aa = MatrixXd::Zero(p, p);
    Phia = MatrixXd::Zero(p, Q);
    Ca = MatrixXd::Zero(M, p);
    const auto& g = design.g;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) Aa(i, j) = g.A[i][j];
    for (int i = 0; i < M; ++i) {
      for (int j = 0; j < N; ++j) {
        double s = 0;
        for (int k = 0; k < M; ++k) s += g.A_ft[i][k] * g.C[k][j];
        Aa(N + i, j) = s;
      }
      for (int j = 0; j < M; ++j) Aa(N + i, N + j) = (i == j ? 1.0 : 0.0) - g.A_ft[i][j];
      for (int j = 0; j < Q; ++j) {
        double s = 0;
        for (int k = 0; k < M; ++k) s += g.A_ft[i][k] * g.Phi[k][j];
        Phia(N + i, j) = s;
      }
      Ca(i, N + i) = 1;
    }
    G = Aa - design.Mcorr * Ca;  // (23)
  }
  VectorXd fa(const VectorXd& x, const VectorXd& u) const {
    VectorXd f = VectorXd::Zero(p);
    f.head(N) = f_car(x, u, d->g.dt, d->g.vehicle.wheelbase);
    return f;
  }
  // one step; zh = [x^; w^]
  void step(VectorXd& zh, VectorXd& th, VectorXd& w, const VectorXd& y, const VectorXd& u) const {
    const VectorXd xh = zh.head(N);
    const VectorXd zn = Aa * zh + fa(xh, u) + Phia * th + d->Mcorr * (w - Ca * zh);  // (21)
    const VectorXd w_next = (MatrixXd::Identity(M, M) - d->Aft) * w + d->Aft * y;   // (9) from y
    // Realizable (22) by its definition (D11) in docs/math.md 4.3: the w-block residual of the filter,
    // r_k = w_{k+1} - (I - A_ft) w_k - A_ft (C x^_k + Phi theta^_k), not its simplified form.
    VectorXd res = VectorXd::Zero(p);
    res.tail(M) = w_next - (MatrixXd::Identity(M, M) - d->Aft) * w - d->Aft * (d->C * xh + d->Phi * th);
    th = th + d->Gamma * res;
    w = w_next;
    zh = zn;
  }
};

template <int K>
rt::Vector<double, K> arr(const VectorXd& v) {
  rt::Vector<double, K> a{};
  for (int i = 0; i < K; ++i) a[static_cast<std::size_t>(i)] = v(i);
  return a;
}
template <std::size_t K>
VectorXd vec(const std::array<double, K>& a) {
  VectorXd v(static_cast<int>(K));
  for (std::size_t i = 0; i < K; ++i) v(static_cast<int>(i)) = a[i];
  return v;
}

::testing::AssertionResult close_rel(const VectorXd& got, const VectorXd& ref, double rel) {
  const double scale = std::max(1.0, ref.lpNorm<Eigen::Infinity>());
  const double err = (got - ref).lpNorm<Eigen::Infinity>();
  if (err <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "error " << err << " > " << rel << " * " << scale << "\n got " << got.transpose()
                                       << "\n ref " << ref.transpose();
}

VectorXd random_vec(std::mt19937& gen, int n, double scale) { return random_matrix(gen, n, 1, scale); }

template <int M, int Q>
void random_single_steps(unsigned seed, int count) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uv(0.0, 3.0), ud(-0.6, 0.6);
  Design<M, Q> design = random_design<M, Q>(gen);
  for (int k = 0; k < count; ++k) {
    if (k % 10 == 0) design = random_design<M, Q>(gen);  // new random gains every 10 steps
    const Reference<M, Q> ref(design);
    rt::Observer<double, N, M, Q> obs(design.g);
    ASSERT_TRUE(obs.parameters_valid());
    VectorXd zh = random_vec(gen, N + M, 5.0), th = random_vec(gen, Q, 2.0), w = random_vec(gen, M, 5.0);
    zh(2) = std::remainder(zh(2), 6.283185307179586);
    const VectorXd y = random_vec(gen, M, 5.0);
    VectorXd u(2);
    u << uv(gen), ud(gen);
    ASSERT_EQ(obs.set_state(arr<N>(zh.head(N)), arr<M>(w), arr<M>(zh.tail(M)), arr<Q>(th)), rt::StepStatus::kOk);
    ASSERT_EQ(obs.step(arr<M>(y), arr<2>(u)), rt::StepStatus::kOk);
    ref.step(zh, th, w, y, u);
    ASSERT_TRUE(close_rel(vec(obs.state_estimate()), zh.head(N), 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_estimate()), zh.tail(M), 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), th, 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_state()), w, 1e-12)) << "step " << k;
  }
}

TEST(ObserverTest, RandomStepsMatchDenseReferenceTwoOutputs) { random_single_steps<2, 2>(1, 1000); }
TEST(ObserverTest, RandomStepsMatchDenseReferenceThreeOutputs) { random_single_steps<3, 2>(2, 1000); }
TEST(ObserverTest, RandomStepsMatchDenseReferenceOneAttackChannel) { random_single_steps<3, 1>(3, 1000); }

// A closed trajectory: plant (4)-(6), y = C x + Phi theta, smooth attack after step 200.
struct Scenario {
  static VectorXd u(int k) {
    VectorXd u(2);
    u << 1.5 + 0.3 * std::sin(0.013 * k), 0.25 * std::sin(0.007 * k);
    return u;
  }
  static VectorXd theta(int k) {
    VectorXd t = VectorXd::Zero(2);
    if (k > 200) t << 0.01 * (k - 200) * (k < 600 ? 1.0 : 0.0) + (k >= 600 ? 4.0 : 0.0), 2.0 * std::sin(0.004 * (k - 200));
    return t;
  }
};

TEST(ObserverTest, TrajectoryMatchesDenseReferenceWithPaperGains) {
  const Design<2, 2> design = paper_design();
  const Reference<2, 2> ref(design);
  rt::Observer<double, 3, 2, 2> obs(design.g);
  VectorXd x(3);
  x << 1.0, -2.0, 0.3;
  const VectorXd y0 = design.C * x;
  ASSERT_EQ(obs.initialize(arr<2>(y0), arr<3>(x)), rt::StepStatus::kOk);
  VectorXd zh(5), th = VectorXd::Zero(2), w = y0;
  zh << x, design.C * x;
  double max_theta_err = 0;
  for (int k = 0; k < 1000; ++k) {
    const VectorXd y = design.C * x + design.Phi * Scenario::theta(k);
    const VectorXd u = Scenario::u(k);
    ASSERT_EQ(obs.step(arr<2>(y), arr<2>(u)), rt::StepStatus::kOk);
    ref.step(zh, th, w, y, u);
    x = x + f_car(x, u, 0.05, 3.0);
    ASSERT_TRUE(close_rel(vec(obs.state_estimate()), zh.head(3), 1e-12)) << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_estimate()), zh.tail(2), 1e-12)) << k;
    ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), th, 1e-12)) << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_state()), w, 1e-12)) << k;
    if (k > 20) max_theta_err = std::max(max_theta_err, (vec(obs.attack_estimate()) - Scenario::theta(k + 1)).norm());
    // x^ is dead reckoning with the paper's L (docs/math.md 4.4): exact model, known x_0 -> x^ = x
    ASSERT_LT((vec(obs.state_estimate()) - x).norm(), 1e-9) << k;
  }
  // theta~_{k+1} = (I - Gamma_w A_ft Phi) theta~_k + (theta_k - theta_{k+1}): contraction by
  // |1 - 0.5 / 0.35| = 0.43 plus the attack's own increment (<= 0.01 per step)
  EXPECT_LT(max_theta_err, 0.05);
}

// Printed (22): theta^_{k+1} = theta^_k + Phi_a^T Xi (z~_{k+1} - G z~_k - Delta f_k), using the
// simulated truth z = [x; w] (11). Equal to the realizable form iff C x~_k = 0 (docs/math.md (D13)).
template <int M, int Q>
void realizable_vs_printed(unsigned seed, bool cx_zero) {
  std::mt19937 gen(seed);
  for (int trial = 0; trial < 200; ++trial) {
    const Design<M, Q> design = random_design<M, Q>(gen);
    const Reference<M, Q> ref(design);
    rt::Observer<double, N, M, Q> obs(design.g);
    std::uniform_real_distribution<double> uv(0.0, 3.0), ud(-0.6, 0.6);
    // truth
    const VectorXd x = random_vec(gen, N, 3.0), theta = random_vec(gen, Q, 2.0), w = random_vec(gen, M, 3.0);
    // estimate with C x~ = 0 (x~ in the null space of C) or not
    VectorXd xt = random_vec(gen, N, 0.5);
    if (cx_zero) {
      const MatrixXd ker = Eigen::FullPivLU<MatrixXd>(design.C).kernel();
      ASSERT_GE(ker.cols(), 1);
      ASSERT_GT(ker.norm(), 0.0);
      xt = ker.col(0) * 0.7;
    }
    const VectorXd xh = x - xt, wh = random_vec(gen, M, 3.0), thh = random_vec(gen, Q, 2.0);
    VectorXd u(2);
    u << uv(gen), ud(gen);
    const VectorXd y = design.C * x + design.Phi * theta;  // (8)
    ASSERT_EQ(obs.set_state(arr<N>(xh), arr<M>(w), arr<M>(wh), arr<Q>(thh)), rt::StepStatus::kOk);
    ASSERT_EQ(obs.step(arr<M>(y), arr<2>(u)), rt::StepStatus::kOk);
    VectorXd z(N + M), zh(N + M);
    z << x, w;
    zh << xh, wh;
    const VectorXd z_next = ref.Aa * z + ref.fa(x, u) + ref.Phia * theta;  // (11)
    VectorXd zh_next(N + M);
    zh_next << vec(obs.state_estimate()), vec(obs.filter_estimate());
    ASSERT_TRUE(close_rel(z_next.tail(M), vec(obs.filter_state()), 1e-12));  // on-board w = true w
    const VectorXd zt = z - zh, zt_next = z_next - zh_next;
    const VectorXd df = ref.fa(x, u) - ref.fa(xh, u);
    const VectorXd printed = thh + design.Gamma * (zt_next - ref.G * zt - df);
    if (cx_zero) {
      ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), printed, 1e-11)) << "trial " << trial;
    } else {
      // the realizable form adds Phi_a^T Xi [0; A_ft C x~] (the coupling of docs/math.md (D13))
      VectorXd coupling = VectorXd::Zero(N + M);
      coupling.tail(M) = design.Aft * design.C * xt;
      const VectorXd extra = design.Gamma * coupling;
      ASSERT_GT(extra.norm(), 1e-6);
      ASSERT_FALSE(close_rel(vec(obs.attack_estimate()), printed, 1e-9));
      ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), printed + extra, 1e-11)) << "trial " << trial;
    }
  }
}

TEST(ObserverTest, RealizableEqualsPrintedWhenCxTildeIsZero) {
  realizable_vs_printed<2, 2>(11, true);
  realizable_vs_printed<2, 1>(12, true);
}

TEST(ObserverTest, RealizableDiffersFromPrintedByTheCouplingOtherwise) {
  realizable_vs_printed<2, 2>(13, false);
  realizable_vs_printed<3, 2>(14, false);
}

TEST(ObserverTest, RealizableEqualsPrintedAlongPaperTrajectory) {
  // paper structure (x-block of K^-1 L^T is zero), known x_0, exact model: C x~ = 0 at every step,
  // so the runtime's theta^ follows the printed (22) evaluated with the simulated truth
  const Design<2, 2> design = paper_design();
  const Reference<2, 2> ref(design);
  rt::Observer<double, 3, 2, 2> obs(design.g);
  VectorXd x(3);
  x << 0.0, 0.0, -0.4;
  VectorXd w = design.C * x;
  ASSERT_EQ(obs.initialize(arr<2>(w), arr<3>(x)), rt::StepStatus::kOk);
  for (int k = 0; k < 800; ++k) {
    const VectorXd theta = Scenario::theta(k), u = Scenario::u(k);
    const VectorXd y = design.C * x + design.Phi * theta;
    VectorXd z(5), zh(5);
    z << x, w;
    zh << vec(obs.state_estimate()), vec(obs.filter_estimate());
    const VectorXd thh = vec(obs.attack_estimate());
    ASSERT_EQ(obs.step(arr<2>(y), arr<2>(u)), rt::StepStatus::kOk);
    const VectorXd z_next = ref.Aa * z + ref.fa(x, u) + ref.Phia * theta;
    VectorXd zh_next(5);
    zh_next << vec(obs.state_estimate()), vec(obs.filter_estimate());
    const VectorXd printed = thh + design.Gamma * ((z_next - zh_next) - ref.G * (z - zh) - (ref.fa(x, u) - ref.fa(zh.head(3), u)));
    ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), printed, 1e-10)) << k;
    x = z_next.head(3);
    w = z_next.tail(2);
  }
}

TEST(ObserverTest, InitializeFromFirstMeasurement) {
  const Design<2, 2> design = paper_design();
  rt::Observer<double, 3, 2, 2> obs(design.g);
  EXPECT_FALSE(obs.initialized());
  EXPECT_EQ(obs.step({1.0, 2.0}, {1.0, 0.0}), rt::StepStatus::kNotInitialized);
  // C = [I2 0], C^+ = [I2; 0]: position from y0, heading from the prior
  ASSERT_EQ(obs.initialize({3.0, 4.0}, {0.0, 0.0, 0.7}), rt::StepStatus::kOk);
  EXPECT_TRUE(obs.initialized());
  EXPECT_NEAR(obs.state_estimate()[0], 3.0, 1e-15);
  EXPECT_NEAR(obs.state_estimate()[1], 4.0, 1e-15);
  EXPECT_NEAR(obs.state_estimate()[2], 0.7, 1e-15);
  EXPECT_EQ(obs.filter_state()[0], 3.0);
  EXPECT_EQ(obs.filter_state()[1], 4.0);
  EXPECT_NEAR(obs.filter_estimate()[0], 3.0, 1e-15);
  EXPECT_NEAR(obs.filter_estimate()[1], 4.0, 1e-15);
  EXPECT_EQ(obs.attack_estimate()[0], 0.0);
  EXPECT_EQ(obs.attack_estimate()[1], 0.0);
  // non-finite input is rejected, state untouched
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(obs.initialize({nan, 4.0}, {0.0, 0.0, 0.0}), rt::StepStatus::kMeasurementNotFinite);
  EXPECT_EQ(obs.initialize({1.0, 1.0}, {0.0, std::numeric_limits<double>::infinity(), 0.0}), rt::StepStatus::kInputNotFinite);
  EXPECT_EQ(obs.state_estimate()[0], 3.0);
  EXPECT_EQ(obs.state_estimate()[2], 0.7);
  EXPECT_EQ(obs.filter_state()[0], 3.0);
}

TEST(ObserverTest, InitializeWithGeneralCUsesPseudoInverse) {
  std::mt19937 gen(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Design<2, 2> design = random_design<2, 2>(gen);
    rt::Observer<double, 3, 2, 2> obs(design.g);
    const VectorXd y0 = random_vec(gen, 2, 3.0), xp = random_vec(gen, 3, 3.0);
    ASSERT_EQ(obs.initialize(arr<2>(y0), arr<3>(xp)), rt::StepStatus::kOk);
    const VectorXd x0 = xp + design.Cpinv * (y0 - design.C * xp);
    EXPECT_TRUE(close_rel(vec(obs.state_estimate()), x0, 1e-12));
    EXPECT_TRUE(close_rel(vec(obs.filter_estimate()), design.C * x0, 1e-12));
    // C full row rank: the initial estimate reproduces the measurement
    EXPECT_TRUE(close_rel(design.C * vec(obs.state_estimate()), y0, 1e-10));
    EXPECT_TRUE(close_rel(vec(obs.filter_state()), y0, 0.0));
  }
}

TEST(ObserverTest, NonFiniteGainsAreRejected) {
  Design<2, 2> design = paper_design();
  design.g.correction_gain[4][1] = std::numeric_limits<double>::quiet_NaN();
  rt::Observer<double, 3, 2, 2> obs(design.g);
  EXPECT_FALSE(obs.parameters_valid());
  EXPECT_EQ(obs.initialize({0.0, 0.0}, {0.0, 0.0, 0.0}), rt::StepStatus::kInvalidParameters);
  EXPECT_EQ(obs.step({0.0, 0.0}, {1.0, 0.0}), rt::StepStatus::kInvalidParameters);
  Design<2, 2> d2 = paper_design();
  d2.g.dt = 0.0;
  EXPECT_FALSE((rt::Observer<double, 3, 2, 2>(d2.g).parameters_valid()));
}

template <typename T>
rt::Gains<T, 3, 2, 2> cast_gains(const rt::Gains<double, 3, 2, 2>& g) {
  rt::Gains<T, 3, 2, 2> o{};
  o.dt = static_cast<T>(g.dt);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) o.A[i][j] = static_cast<T>(g.A[i][j]);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) o.C[i][j] = static_cast<T>(g.C[i][j]);
    for (int j = 0; j < 2; ++j) o.Phi[i][j] = static_cast<T>(g.Phi[i][j]), o.A_ft[i][j] = static_cast<T>(g.A_ft[i][j]);
  }
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 2; ++j) o.correction_gain[i][j] = static_cast<T>(g.correction_gain[i][j]);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 5; ++j) o.attack_gain[i][j] = static_cast<T>(g.attack_gain[i][j]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) o.initial_state_map[i][j] = static_cast<T>(g.initial_state_map[i][j]);
  o.vehicle = {static_cast<T>(g.vehicle.wheelbase), static_cast<T>(g.vehicle.v_max), static_cast<T>(g.vehicle.delta_max)};
  o.controller = {static_cast<T>(g.controller.k_d), static_cast<T>(g.controller.k_psi)};
  o.alarm = {static_cast<T>(g.alarm.threshold), static_cast<T>(g.alarm.clear_threshold), g.alarm.on_steps, g.alarm.off_steps};
  return o;
}

TEST(ObserverTest, FloatTracksDouble) {
  const Design<2, 2> design = paper_design();
  rt::Observer<double, 3, 2, 2> od(design.g);
  const rt::Gains<float, 3, 2, 2> gf = cast_gains<float>(design.g);
  rt::Observer<float, 3, 2, 2> of(gf);
  ASSERT_TRUE(of.parameters_valid());
  VectorXd x(3);
  x << 5.0, -3.0, 1.0;
  const VectorXd y0 = design.C * x;
  ASSERT_EQ(od.initialize(arr<2>(y0), arr<3>(x)), rt::StepStatus::kOk);
  ASSERT_EQ(of.initialize({float(y0(0)), float(y0(1))}, {float(x(0)), float(x(1)), float(x(2))}), rt::StepStatus::kOk);
  double max_dx = 0, max_dth = 0;
  for (int k = 0; k < 3000; ++k) {
    const VectorXd y = design.C * x + design.Phi * Scenario::theta(k), u = Scenario::u(k);
    ASSERT_EQ(od.step(arr<2>(y), arr<2>(u)), rt::StepStatus::kOk);
    ASSERT_EQ(of.step({float(y(0)), float(y(1))}, {float(u(0)), float(u(1))}), rt::StepStatus::kOk);
    x = x + f_car(x, u, 0.05, 3.0);
    for (int i = 0; i < 3; ++i)
      max_dx = std::max(max_dx, std::fabs(double(of.state_estimate()[i]) - od.state_estimate()[i]));
    for (int i = 0; i < 2; ++i)
      max_dth = std::max(max_dth, std::fabs(double(of.attack_estimate()[i]) - od.attack_estimate()[i]));
  }
  EXPECT_LT(max_dx, 0.05);   // dead reckoning over ~225 m in float
  EXPECT_LT(max_dth, 0.05);
  EXPECT_GT(max_dx, 0.0);    // they are really different computations
}


// ---- Per-channel missing measurements (docs/math.md 4.6) ----

// The masked step of 4.6 by its definition, dense: D_S = diag(sampled), the innovation D_S (w - Ca z^),
// the used measurement D_S y + (I - D_S) y^ in (9) and in the residual (D11) (again as the w-block
// one-step prediction residual of the filter, not its simplified form).
template <int M, int Q>
void masked_reference_step(const Design<M, Q>& design, const Reference<M, Q>& ref, VectorXd& zh, VectorXd& th,
                           VectorXd& w, const VectorXd& y, const std::vector<bool>& sampled, const VectorXd& u) {
  constexpr int p = N + M;
  MatrixXd D = MatrixXd::Zero(M, M);
  VectorXd y_finite = VectorXd::Zero(M);  // a NaN times 0 is NaN: the missing entries are zeroed first
  for (int j = 0; j < M; ++j) {
    D(j, j) = sampled[static_cast<std::size_t>(j)] ? 1.0 : 0.0;
    if (sampled[static_cast<std::size_t>(j)]) y_finite(j) = y(j);
  }
  const MatrixXd I = MatrixXd::Identity(M, M);
  const VectorXd xh = zh.head(N);
  const VectorXd y_hat = design.C * xh + design.Phi * th;
  const VectorXd y_used = D * y_finite + (I - D) * y_hat;
  const VectorXd zn = ref.Aa * zh + ref.fa(xh, u) + ref.Phia * th + design.Mcorr * D * (w - ref.Ca * zh);
  const VectorXd w_next = (I - design.Aft) * w + design.Aft * y_used;
  VectorXd res = VectorXd::Zero(p);
  res.tail(M) = w_next - (I - design.Aft) * w - design.Aft * y_hat;
  th = th + design.Gamma * res;
  w = w_next;
  zh = zn;
}

template <int M, int Q>
void random_masked_steps(unsigned seed, int count) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uv(0.0, 3.0), ud(-0.6, 0.6);
  std::uniform_int_distribution<int> pick_mask(0, (1 << M) - 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  int partial = 0, none = 0, all = 0;
  Design<M, Q> design = random_design<M, Q>(gen);
  for (int k = 0; k < count; ++k) {
    if (k % 10 == 0) design = random_design<M, Q>(gen);
    const Reference<M, Q> ref(design);
    rt::Observer<double, N, M, Q> obs(design.g);
    VectorXd zh = random_vec(gen, N + M, 5.0), th = random_vec(gen, Q, 2.0), w = random_vec(gen, M, 5.0);
    zh(2) = std::remainder(zh(2), 6.283185307179586);
    VectorXd y = random_vec(gen, M, 5.0);
    const int mask = pick_mask(gen);
    std::vector<bool> sampled(static_cast<std::size_t>(M));
    int sampled_count = 0;
    for (int j = 0; j < M; ++j) {
      sampled[static_cast<std::size_t>(j)] = ((mask >> j) & 1) != 0;
      if (!sampled[static_cast<std::size_t>(j)]) y(j) = (k + j) % 3 == 0 ? nan : ((k + j) % 3 == 1 ? inf : -inf);
      sampled_count += sampled[static_cast<std::size_t>(j)] ? 1 : 0;
    }
    VectorXd u(2);
    u << uv(gen), ud(gen);
    ASSERT_EQ(obs.set_state(arr<N>(zh.head(N)), arr<M>(w), arr<M>(zh.tail(M)), arr<Q>(th)), rt::StepStatus::kOk);
    const rt::StepStatus want = sampled_count == M   ? rt::StepStatus::kOk
                                : sampled_count == 0 ? rt::StepStatus::kMeasurementNotFinite
                                                     : rt::StepStatus::kMeasurementPartial;
    ASSERT_EQ(obs.step(arr<M>(y), arr<2>(u)), want) << "step " << k;
    partial += want == rt::StepStatus::kMeasurementPartial ? 1 : 0;
    none += want == rt::StepStatus::kMeasurementNotFinite ? 1 : 0;
    all += want == rt::StepStatus::kOk ? 1 : 0;
    masked_reference_step(design, ref, zh, th, w, y, sampled, u);
    ASSERT_TRUE(close_rel(vec(obs.state_estimate()), zh.head(N), 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_estimate()), zh.tail(M), 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.attack_estimate()), th, 1e-12)) << "step " << k;
    ASSERT_TRUE(close_rel(vec(obs.filter_state()), w, 1e-12)) << "step " << k;
  }
  EXPECT_GT(partial, count / 4);
  EXPECT_GT(none, 0);
  EXPECT_GT(all, 0);
}

TEST(ObserverTest, MissingChannelsMatchTheMaskedUpdateTwoOutputs) { random_masked_steps<2, 2>(11, 1000); }
TEST(ObserverTest, MissingChannelsMatchTheMaskedUpdateThreeOutputs) { random_masked_steps<3, 2>(12, 1000); }

// One channel dropped: the others still correct (the step differs from the prediction-only step)
// and the missing channel's own innovation is not used (the step does not depend on w_j - w^_j).
TEST(ObserverTest, OneDroppedChannelCorrectsWithTheRest) {
  std::mt19937 gen(21);
  const Design<3, 2> design = random_design<3, 2>(gen);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const VectorXd zh = random_vec(gen, N + 3, 2.0), th = random_vec(gen, 2, 1.0), w = random_vec(gen, 3, 2.0);
  const rt::Vector<double, 3> y{1.0, nan, -0.5};
  const rt::Vector<double, 2> u{1.5, 0.1};
  rt::Observer<double, N, 3, 2> partial(design.g), predicted(design.g), other_w1(design.g);
  VectorXd w_moved = w;
  w_moved(1) += 3.0;  // the missing channel's filter state: only its own (9) row may see it
  ASSERT_EQ(partial.set_state(arr<N>(zh.head(N)), arr<3>(w), arr<3>(zh.tail(3)), arr<2>(th)), rt::StepStatus::kOk);
  ASSERT_EQ(predicted.set_state(arr<N>(zh.head(N)), arr<3>(w), arr<3>(zh.tail(3)), arr<2>(th)), rt::StepStatus::kOk);
  ASSERT_EQ(other_w1.set_state(arr<N>(zh.head(N)), arr<3>(w_moved), arr<3>(zh.tail(3)), arr<2>(th)), rt::StepStatus::kOk);
  ASSERT_EQ(partial.step(y, u), rt::StepStatus::kMeasurementPartial);
  ASSERT_EQ(predicted.step({nan, nan, nan}, u), rt::StepStatus::kMeasurementNotFinite);
  ASSERT_EQ(other_w1.step(y, u), rt::StepStatus::kMeasurementPartial);
  EXPECT_GT((vec(partial.attack_estimate()) - vec(predicted.attack_estimate())).norm(), 1e-3);
  EXPECT_GT((vec(partial.state_estimate()) - vec(predicted.state_estimate())).norm(), 1e-3);
  EXPECT_TRUE(close_rel(vec(other_w1.state_estimate()), vec(partial.state_estimate()), 1e-14));
  EXPECT_TRUE(close_rel(vec(other_w1.filter_estimate()), vec(partial.filter_estimate()), 1e-14));
  EXPECT_TRUE(close_rel(vec(other_w1.attack_estimate()), vec(partial.attack_estimate()), 1e-14));
}

// Every channel missing: the rule before per-channel measurements, written out in plain loops in its
// own order of operations (prediction only, theta^ held, w advanced with y^), equal bit for bit.
TEST(ObserverTest, AllChannelsDroppedIsThePredictionOnlyStepBitForBit) {
  std::mt19937 gen(31);
  constexpr int M = 3, Q = 2;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int trial = 0; trial < 200; ++trial) {
    const Design<M, Q> design = random_design<M, Q>(gen);
    const auto& g = design.g;
    rt::Vector<double, N> x = arr<N>(random_vec(gen, N, 5.0));
    const rt::Vector<double, M> w = arr<M>(random_vec(gen, M, 5.0)), wh = arr<M>(random_vec(gen, M, 5.0));
    rt::Vector<double, Q> th = arr<Q>(random_vec(gen, Q, 2.0));
    if (trial % 2 == 0) th[0] = -0.0;  // a held -0 stays -0
    const rt::Vector<double, 2> u{1.0 + 0.01 * trial, 0.2};
    rt::Observer<double, N, M, Q> obs(g);
    ASSERT_EQ(obs.set_state(x, w, wh, th), rt::StepStatus::kOk);
    ASSERT_EQ(obs.step({nan, nan, nan}, u), rt::StepStatus::kMeasurementNotFinite);

    const rt::CarLikeDynamics<double> car(g.dt, g.vehicle.wheelbase);
    const rt::Vector<double, N> fx = car.f(x, u);
    rt::Vector<double, M> y_hat{};
    for (int i = 0; i < M; ++i) {
      double acc = 0;
      for (int j = 0; j < N; ++j) acc += g.C[i][j] * x[j];
      for (int j = 0; j < Q; ++j) acc += g.Phi[i][j] * th[j];
      y_hat[i] = acc;
    }
    rt::Vector<double, N> x_next{};
    for (int i = 0; i < N; ++i) {
      double acc = fx[i];
      for (int j = 0; j < N; ++j) acc += g.A[i][j] * x[j];
      for (int j = 0; j < M; ++j) acc += g.correction_gain[i][j] * 0.0;
      x_next[i] = acc;
    }
    rt::Vector<double, M> wh_next{}, w_next{};
    for (int i = 0; i < M; ++i) {
      double acc = wh[i], acc_w = w[i];
      for (int j = 0; j < M; ++j) {
        acc += g.A_ft[i][j] * (y_hat[j] - wh[j]) + g.correction_gain[N + i][j] * 0.0;
        acc_w += g.A_ft[i][j] * (y_hat[j] - w[j]);
      }
      wh_next[i] = acc;
      w_next[i] = acc_w;
    }
    for (int i = 0; i < N; ++i) ASSERT_EQ(std::memcmp(&obs.state_estimate()[i], &x_next[i], sizeof(double)), 0) << trial;
    for (int i = 0; i < M; ++i) {
      ASSERT_EQ(std::memcmp(&obs.filter_estimate()[i], &wh_next[i], sizeof(double)), 0) << trial;
      ASSERT_EQ(std::memcmp(&obs.filter_state()[i], &w_next[i], sizeof(double)), 0) << trial;
    }
    for (int i = 0; i < Q; ++i) ASSERT_EQ(std::memcmp(&obs.attack_estimate()[i], &th[i], sizeof(double)), 0) << trial;
  }
}

// A slow channel: y (channel 1) sampled every 4th step until step 100, then never (dropped for the
// remaining 1900 steps) while x (channel 0) corrects at every step, under an attack on both, with the
// paper's gains: the state stays finite and bounded, and theta^_y is held exactly from the last
// sample on, since the paper's Gamma_w = 20/7 I reads channel y alone.
TEST(ObserverTest, AChannelDroppedForManyStepsKeepsTheStateFinite) {
  const Design<2, 2> design = paper_design();
  ASSERT_EQ(design.g.attack_gain[1][3], 0.0);  // theta^_y takes nothing of channel x's residual
  rt::Observer<double, 3, 2, 2> obs(design.g);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  VectorXd x(3);
  x << 1.0, -2.0, 0.3;
  ASSERT_EQ(obs.initialize(arr<2>(design.C * x), arr<3>(x)), rt::StepStatus::kOk);
  double theta_y_held = nan;
  for (int k = 0; k < 2000; ++k) {
    const VectorXd y = design.C * x + design.Phi * Scenario::theta(k), u = Scenario::u(k);
    const bool slow_due = k < 100 && k % 4 == 0;
    const double y1 = slow_due ? y(1) : nan;
    ASSERT_EQ(obs.step({y(0), y1}, arr<2>(u)), slow_due ? rt::StepStatus::kOk : rt::StepStatus::kMeasurementPartial);
    if (k == 96) theta_y_held = obs.attack_estimate()[1];  // after the last sample of channel y
    if (k > 96) {
      ASSERT_EQ(obs.attack_estimate()[1], theta_y_held) << k;
    }
    x = x + f_car(x, u, 0.05, 3.0);
    for (std::size_t i = 0; i < 3; ++i) ASSERT_TRUE(std::isfinite(obs.state_estimate()[i])) << k;
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_TRUE(std::isfinite(obs.filter_state()[i]) && std::isfinite(obs.filter_estimate()[i])) << k;
      ASSERT_TRUE(std::isfinite(obs.attack_estimate()[i])) << k;
    }
  }
  // the sampled channel still tracks its attack (4 m after step 600) ...
  EXPECT_NEAR(obs.attack_estimate()[0], Scenario::theta(1999)(0), 0.05);
  // ... and nothing grew without bound on the unsampled one
  EXPECT_LT(std::fabs(obs.attack_estimate()[1]), 10.0);
  EXPECT_LT((vec(obs.state_estimate()) - x).norm(), 10.0);
}

}  // namespace
