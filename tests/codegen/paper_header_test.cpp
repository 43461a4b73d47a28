// The paper's gains header, generated at build time from models/car_like_paper.toml and
// models/gains/paper_gains.json: it compiles (here for double, paper_header_float_test.cpp for
// float), its values equal a hand computation from the paper's numbers, and the header text, the
// record and the compiled object carry bit-identical numbers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "car_like_paper_gains.hpp"
#include "header_literals.hpp"
#include "spoofguard/common/sha256.hpp"

namespace paper = spoofguard::gains::car_like_paper;

static_assert(paper::kStates == 3 && paper::kOutputs == 2 && paper::kAttacks == 2);
static_assert(std::is_same_v<paper::GainsType<double>, spoofguard::runtime::Gains<double, 3, 2, 2>>);
static_assert(paper::GainsType<double>::kAugmented == 5);
static_assert(sizeof(paper::kGains<double>.correction_gain) == 5 * 2 * sizeof(double));
static_assert(sizeof(paper::kGains<double>.attack_gain) == 2 * 5 * sizeof(double));
static_assert(sizeof(paper::kGains<double>.initial_state_map) == 3 * 2 * sizeof(double));
// Usable in constant expressions (firmware can put it in flash).
static_assert(paper::kGains<double>.dt > 0.0 && paper::kGains<double>.alarm.on_steps == 5);

namespace {

using ::testing::HasSubstr;
using spoofguard::test_support::expect_bit_identical;
using spoofguard::test_support::gains_numbers;
using spoofguard::test_support::read_text_file;
using spoofguard::test_support::same_bits;

constexpr double kTol = 1e-15;
const auto& g = paper::kGains<double>;

// Hand computation from the paper's numbers (docs/math.md 1.4, 3.5, 4.4), not from the emitter:
// dt = 0.05, A = I_3, C = [I_2 0], Phi = I_2, A_f = 10 I_2 -> A_ft = 0.5 I_2, K = 10 I_5,
// L = [0 0 0 1 0; 0 0 0 0 1], Q = 0.1 I_5.
TEST(PaperHeader, ModelValues) {
  EXPECT_EQ(g.dt, 0.05);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(g.A[i][j], i == j ? 1.0 : 0.0);
  }
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(g.C[i][j], i == j ? 1.0 : 0.0);
    for (int j = 0; j < 2; ++j) {
      EXPECT_EQ(g.Phi[i][j], i == j ? 1.0 : 0.0);
      EXPECT_NEAR(g.A_ft[i][j], i == j ? 0.5 : 0.0, kTol);
    }
  }
  EXPECT_EQ(g.vehicle.wheelbase, 3.0);
  EXPECT_EQ(g.vehicle.v_max, 2.0);
  EXPECT_NEAR(g.vehicle.delta_max, std::acos(-1.0) / 5.0, kTol);
  EXPECT_EQ(g.controller.k_d, 2.0);
  EXPECT_EQ(g.controller.k_psi, 2.0);
  EXPECT_EQ(g.alarm.threshold, 0.3);
  EXPECT_EQ(g.alarm.clear_threshold, 0.15);
  EXPECT_EQ(g.alarm.on_steps, 5);
  EXPECT_EQ(g.alarm.off_steps, 20);
}

TEST(PaperHeader, CorrectionGainIsOneTenthOfLTransposed) {
  // K^-1 L^T = 0.1 L^T: rows 0-2 (the x-block) are zero, the w-block is 0.1 I_2.
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double lt = (i == 3 + j) ? 1.0 : 0.0;
      EXPECT_NEAR(g.correction_gain[i][j], 0.1 * lt, kTol) << i << "," << j;
    }
  }
}

TEST(PaperHeader, AttackGainWBlock) {
  // Phi_a = [0; A_ft Phi] = [0_{3x2}; 0.5 I_2]; Phi_a Phi_a^T + Q = diag(0.1, 0.1, 0.1, 0.35, 0.35);
  // Xi = 2 (...)^-1; Phi_a^T Xi = [0_{2x3}, 0.5 * 2 / (0.25 + 0.1) I_2].
  const double w = 0.5 * 2.0 / (0.25 + 0.1);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(g.attack_gain[i][j], (j == 3 + i) ? w : 0.0, 4 * kTol) << i << "," << j;
    }
  }
}

TEST(PaperHeader, InitialStateMapIsPseudoInverseOfC) {
  // C^+ = C^T (C C^T)^-1 = [I_2; 0] for C = [I_2 0].
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(g.initial_state_map[i][j], i == j ? 1.0 : 0.0, kTol);
  }
}

TEST(PaperHeader, HeaderTextRecordAndObjectAreBitIdentical) {
  const std::string header = read_text_file(SPOOFGUARD_PAPER_GAINS_HEADER);
  const nlohmann::json record = nlohmann::json::parse(read_text_file(SPOOFGUARD_PAPER_GAINS_RECORD));
  expect_bit_identical(header, record, gains_numbers(g));
  // The record carries the gains it was made from, bitwise as in the source record.
  const nlohmann::json source =
      nlohmann::json::parse(read_text_file(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json"));
  for (const char* key : {"K", "L", "Q"}) {
    ASSERT_EQ(record.at(key).size(), source.at(key).size()) << key;
    for (std::size_t i = 0; i < source.at(key).size(); ++i) {
      for (std::size_t j = 0; j < source.at(key).at(i).size(); ++j) {
        EXPECT_TRUE(same_bits(record.at(key).at(i).at(j).get<double>(),
                              source.at(key).at(i).at(j).get<double>()))
            << key << i << j;
      }
    }
  }
}

TEST(PaperHeader, ProvenanceNamesTheSourcesAndTheirHashes) {
  const std::string header = read_text_file(SPOOFGUARD_PAPER_GAINS_HEADER);
  const nlohmann::json record = nlohmann::json::parse(read_text_file(SPOOFGUARD_PAPER_GAINS_RECORD));
  const std::string model_sha =
      spoofguard::common::sha256_file_hex(SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml");
  const std::string gains_sha =
      spoofguard::common::sha256_file_hex(SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json");
  EXPECT_EQ(header.rfind("// Generated by spoofguard-emit ", 0), 0u);
  EXPECT_THAT(header, HasSubstr("Do not edit."));
  EXPECT_THAT(header, HasSubstr("car_like_paper.toml"));
  EXPECT_THAT(header, HasSubstr("paper_gains.json"));
  EXPECT_THAT(header, HasSubstr(model_sha));  // also proves the header is fresh
  EXPECT_THAT(header, HasSubstr(gains_sha));
  EXPECT_EQ(std::string(paper::kModelSha256), model_sha);  // the constexpr a firmware can check
  const nlohmann::json& prov = record.at("provenance");
  EXPECT_EQ(prov.at("model_sha256"), model_sha);
  EXPECT_EQ(prov.at("gains_sha256"), gains_sha);
  EXPECT_THAT(prov.at("generator").get<std::string>(), HasSubstr("spoofguard-emit"));
  EXPECT_EQ(record.at("model"), "car_like_paper");
}

}  // namespace
