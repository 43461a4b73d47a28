// Tests for models/src/gains_record.cpp: load_gains_record and parse_gains_record read K, L, Q (and
// the constants synth records) and reject every kind of bad record with a message naming the file,
// the key and what was expected.
#include "spoofguard/models/gains_record.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/sha256.hpp"

namespace spoofguard::verify {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The paper's sizes (n = 3, m = 2, q = 2, p = 5), built here rather than read from a model file.
models::Model paper_like_model() {
  models::Model m;
  m.name = "car_like_paper";
  m.dt = 0.05;
  m.source = "models/car_like_paper.toml";
  m.A = Eigen::MatrixXd::Identity(3, 3);
  m.C = Eigen::MatrixXd::Identity(2, 3);
  m.Phi = Eigen::MatrixXd::Identity(2, 2);
  m.A_f = 10.0 * Eigen::MatrixXd::Identity(2, 2);
  return m;
}

const char* const kK = R"([[10, 0, 0, 0, 0], [0, 10, 0, 0, 0], [0, 0, 10, 0, 0], [0, 0, 0, 10, 0], [0, 0, 0, 0, 10]])";
const char* const kL = R"([[0, 0, 0, 1, 0], [0, 0, 0, 0, 1]])";
const char* const kQ = R"([[0.1, 0, 0, 0, 0], [0, 0.1, 0, 0, 0], [0, 0, 0.1, 0, 0], [0, 0, 0, 0.1, 0], [0, 0, 0, 0, 0.1]])";

std::string record(const std::string& model = "\"car_like_paper\"", const std::string& K = kK,
                   const std::string& L = kL, const std::string& Q = kQ) {
  return "{\"model\": " + model + ",\n \"K\": " + K + ",\n \"L\": " + L + ",\n \"Q\": " + Q + "}\n";
}

class GainsRecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("spoofguard_gains_record_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& text) {
    const fs::path p = dir_ / ("record" + std::to_string(counter_++) + ".json");
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // Loads `text` expecting an InputError with this key; returns the message.
  std::string error(const std::string& text, const std::string& key) {
    const fs::path file = write(text);
    try {
      models::load_gains_record(file, model_);
    } catch (const common::InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(file.string()));
      EXPECT_THAT(e.what(), HasSubstr(key));
      EXPECT_THAT(e.what(), HasSubstr("expected"));
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
      return e.what();
    }
    ADD_FAILURE() << "no common::InputError for " << text;
    return {};
  }

  models::Model model_ = paper_like_model();
  fs::path dir_;
  int counter_ = 0;
};

TEST_F(GainsRecordTest, ReadsThePaperRecord) {
  const std::string text = record();
  const fs::path file = write(text);
  const models::GainsRecord r = models::load_gains_record(file, model_);
  EXPECT_EQ(r.model_name, "car_like_paper");
  EXPECT_EQ(r.K, 10.0 * Eigen::MatrixXd::Identity(5, 5));
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 5);
  L(0, 3) = 1.0;
  L(1, 4) = 1.0;
  EXPECT_EQ(r.L, L);
  EXPECT_EQ(r.Q, 0.1 * Eigen::MatrixXd::Identity(5, 5));
  EXPECT_EQ(r.source, file);
  EXPECT_EQ(r.source_sha256, common::sha256_hex(text));
  EXPECT_EQ(r.source_sha256.size(), 64u);
}

TEST_F(GainsRecordTest, ReadsTheCommittedPaperRecordWithTheCommittedModel) {
  const fs::path model_file = SPOOFGUARD_SOURCE_DIR "/models/car_like_paper.toml";
  const fs::path gains_file = SPOOFGUARD_SOURCE_DIR "/models/gains/paper_gains.json";
  const models::Model model = models::load_model(model_file);
  const models::GainsRecord r = models::load_gains_record(gains_file, model);
  EXPECT_EQ(r.K, 10.0 * Eigen::MatrixXd::Identity(5, 5));
  EXPECT_EQ(r.Q, 0.1 * Eigen::MatrixXd::Identity(5, 5));
  EXPECT_EQ(r.source_sha256, common::sha256_file_hex(gains_file));
}

TEST_F(GainsRecordTest, ExtraFieldsAreIgnoredAndNumbersKeepTheirBits) {
  const std::string K = R"([[10, 0, 0, 0, 0], [0, 10, 0, 0, 0], [0, 0, 10, 0, 0], [0, 0, 0, 10, 0], [0, 0, 0, 0, 0.30000000000000004]])";
  const std::string L = R"([[-0.0, 0, 0, 1, 0], [0, 0, 0, 0, 1e-300]])";
  std::string text = record("\"car_like_paper\"", K, L);
  text.insert(1, "\"derived\": {\"xi\": [[1]]}, \"provenance\": {\"generator\": \"x\"},");
  const models::GainsRecord r = models::load_gains_record(write(text), model_);
  EXPECT_TRUE(std::signbit(r.L(0, 0)));
  EXPECT_EQ(r.L(1, 4), 1e-300);
  const double expected = 0.1 + 0.2;
  EXPECT_EQ(std::memcmp(&r.K(4, 4), &expected, sizeof(double)), 0);
}

TEST_F(GainsRecordTest, OptionalConstantsAreReadWhenPresent) {
  const models::GainsRecord absent = models::load_gains_record(write(record()), model_);
  EXPECT_FALSE(absent.epsilon1 || absent.epsilon2 || absent.nu || absent.rho || absent.beta || absent.eta);

  std::string text = record();
  text.insert(1, "\"epsilon1\": 2.5, \"epsilon2\": 40, \"nu\": 0.125, \"rho\": -0.5, \"beta\": 0, \"eta\": 0.0625,");
  const models::GainsRecord r = models::load_gains_record(write(text), model_);
  EXPECT_EQ(r.epsilon1, 2.5);
  EXPECT_EQ(r.epsilon2, 40.0);
  EXPECT_EQ(r.nu, 0.125);
  EXPECT_EQ(r.rho, -0.5);
  EXPECT_EQ(r.beta, 0.0);
  EXPECT_EQ(r.eta, 0.0625);
}

TEST_F(GainsRecordTest, OptionalConstantsMustBeNumbersAndMultipliersPositive) {
  std::string text = record();
  text.insert(1, "\"nu\": 0,");
  EXPECT_THAT(error(text, "nu"), HasSubstr("expected a finite number > 0, got 0"));
  text = record();
  text.insert(1, "\"epsilon2\": \"search\",");
  EXPECT_THAT(error(text, "epsilon2"), HasSubstr("got string"));
  text = record();
  text.insert(1, "\"rho\": [1],");
  EXPECT_THAT(error(text, "rho"), HasSubstr("expected a finite number"));
}

// The top-level fields spoofguard-synth adds beside the constants, and its provenance object.
const char* const kSynthFields =
    "\"certified\": false, \"solver\": \"nlopt\", \"scalar\": \"float\", \"t\": 0.0012345678901234567, "
    "\"alpha_min\": 123.45678901234568, \"epsilon1\": 0.30000000000000004, \"epsilon2\": 1e-7, "
    "\"nu\": 0.00061728394506172835, \"rho\": -10, \"beta\": -0.33333333333333331, \"eta\": 0,"
    "\"provenance\": {\"generator\": \"spoofguard-synth 0.1.0\", \"certified\": false, "
    "\"not_certified_reason\": \"trusted\"},";

TEST_F(GainsRecordTest, ParseEqualsLoadOfTheSameBytes) {
  std::string text = record();
  text.insert(1, kSynthFields);
  const fs::path file = write(text);
  const models::GainsRecord loaded = models::load_gains_record(file, model_);
  const models::GainsRecord parsed = models::parse_gains_record(text, "in/memory.json", model_);
  EXPECT_EQ(parsed.source, fs::path("in/memory.json"));
  EXPECT_EQ(loaded.source, file);
  EXPECT_EQ(parsed.source_sha256, loaded.source_sha256);
  EXPECT_EQ(parsed.source_sha256, common::sha256_hex(text));
  EXPECT_EQ(parsed.model_name, loaded.model_name);
  EXPECT_EQ(parsed.K, loaded.K);
  EXPECT_EQ(parsed.L, loaded.L);
  EXPECT_EQ(parsed.Q, loaded.Q);
  EXPECT_EQ(parsed.epsilon1, loaded.epsilon1);
  EXPECT_EQ(parsed.nu, loaded.nu);
  EXPECT_EQ(parsed.beta, loaded.beta);
}

TEST_F(GainsRecordTest, SynthRecordFieldsAreReadOrIgnored) {
  std::string text = record();
  text.insert(1, kSynthFields);
  const models::GainsRecord r = models::parse_gains_record(text, "synth.json", model_);
  const double epsilon1 = 0.1 + 0.2, beta = -1.0 / 3.0;
  EXPECT_EQ(std::memcmp(&*r.epsilon1, &epsilon1, sizeof(double)), 0);
  EXPECT_EQ(r.epsilon2, 1e-7);
  EXPECT_EQ(r.nu, 0.00061728394506172835);
  EXPECT_EQ(r.rho, -10.0);
  EXPECT_EQ(std::memcmp(&*r.beta, &beta, sizeof(double)), 0);
  EXPECT_EQ(r.eta, 0.0);
  EXPECT_EQ(r.K, 10.0 * Eigen::MatrixXd::Identity(5, 5));
}

TEST_F(GainsRecordTest, MultipliersMustHaveTheirSignInASynthRecordToo) {
  for (const char* multiplier : {"epsilon1", "epsilon2", "nu"}) {
    std::string fields = kSynthFields;
    const std::string key = std::string("\"") + multiplier + "\": ";
    const std::size_t at = fields.find(key);
    ASSERT_NE(at, std::string::npos) << multiplier;
    const std::size_t end = fields.find(',', at);
    fields.replace(at, end - at, key + "-0.5");
    std::string text = record();
    text.insert(1, fields);
    const std::string expected = std::string(multiplier) == "nu" ? "> 0" : ">= 0";
    EXPECT_THAT(error(text, multiplier), HasSubstr("expected a finite number " + expected + ", got -0.5"));
  }
}

TEST_F(GainsRecordTest, ParseErrorsNameTheLabel) {
  try {
    models::parse_gains_record(record("\"other\""), "about/to/write.json", model_);
    ADD_FAILURE() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.file(), "about/to/write.json");
    EXPECT_EQ(e.key(), "model");
    EXPECT_THAT(e.what(), HasSubstr("got \"other\""));
  }
  try {
    models::parse_gains_record("{\"model\": \"car_like_paper\", \"K\": [[1,]]}", "label", model_);
    ADD_FAILURE() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.file(), "label");
    EXPECT_THAT(e.what(), HasSubstr("expected valid JSON"));
  }
  // A null margin (not measured) is ignored like every other field verify does not read: the
  // record reads as the one without those fields (the paper's K = 10 I, Q = 0.1 I, no multipliers).
  std::string text = record();
  text.insert(1, "\"t\": null, \"alpha_min\": null,");
  const models::GainsRecord with_nulls = models::parse_gains_record(text, "label", model_);
  EXPECT_EQ(with_nulls.model_name, "car_like_paper");
  EXPECT_EQ(with_nulls.K, 10.0 * Eigen::MatrixXd::Identity(5, 5));
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(2, 5);
  L(0, 3) = L(1, 4) = 1.0;
  EXPECT_EQ(with_nulls.L, L);
  EXPECT_EQ(with_nulls.Q, 0.1 * Eigen::MatrixXd::Identity(5, 5));
  EXPECT_FALSE(with_nulls.epsilon1 || with_nulls.epsilon2 || with_nulls.nu || with_nulls.rho || with_nulls.beta ||
               with_nulls.eta);
  EXPECT_EQ(with_nulls.source_sha256, common::sha256_hex(text));
}

TEST_F(GainsRecordTest, UnreadableFile) {
  const fs::path missing = dir_ / "absent.json";
  try {
    models::load_gains_record(missing, model_);
    ADD_FAILURE() << "no common::InputError";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.file(), missing.string());
    EXPECT_THAT(e.what(), HasSubstr("absent.json"));
    EXPECT_THAT(e.what(), HasSubstr("No such file"));
  }
  EXPECT_THROW(models::load_gains_record(dir_, model_), common::InputError);  // a directory
}

TEST_F(GainsRecordTest, SyntaxErrorGivesPosition) {
  const std::string msg = error("{\"model\": \"car_like_paper\",\n \"K\": [[10, 0,, 0]]}", "K[0][2] at line 2, column 15 (byte 43)");
  EXPECT_THAT(msg, HasSubstr("expected valid JSON"));
  EXPECT_THAT(msg, HasSubstr("syntax error"));
}

TEST_F(GainsRecordTest, TruncatedFileAndTrailingGarbage) {
  EXPECT_THAT(error("{\"model\": \"car_like_paper\", \"K\": [[1", "K[0][1] at line 1, column 37 (byte 37)"),
              HasSubstr("expected valid JSON"));
  EXPECT_THAT(error(record() + "x", "line 5, column 1 (byte 272)"), HasSubstr("end of input"));
  EXPECT_THAT(error("", "line 1, column 1 (byte 1)"), HasSubstr("expected valid JSON"));
}

TEST_F(GainsRecordTest, NumberOverflowNamesTheEntry) {
  const std::string L = R"([[0, 0, 0, 1, 0], [0, 0, 0, 0, 1e999]])";
  const std::string msg = error(record("\"car_like_paper\"", kK, L), "L[1][4] at line 3, column 38 (byte 164)");
  EXPECT_THAT(msg, HasSubstr("expected a finite number"));
  EXPECT_THAT(msg, HasSubstr("1e999"));
}

TEST_F(GainsRecordTest, DuplicateKey) {
  std::string text = record();
  text.insert(1, "\"K\": [[1]], ");
  EXPECT_THAT(error(text, "K"), HasSubstr("once"));
}

TEST_F(GainsRecordTest, TopLevelNotAnObject) {
  EXPECT_THAT(error("[1, 2]", "(top level)"), HasSubstr("JSON object"));
}

TEST_F(GainsRecordTest, ModelName) {
  EXPECT_THAT(error("{\"K\": [], \"L\": [], \"Q\": []}", "model"), HasSubstr("missing"));
  EXPECT_THAT(error(record("42"), "model"), HasSubstr("got number 42"));
  const std::string msg = error(record("\"car_like_heading\""), "model");
  EXPECT_THAT(msg, HasSubstr("expected \"car_like_paper\""));
  EXPECT_THAT(msg, HasSubstr("got \"car_like_heading\""));
  EXPECT_THAT(msg, HasSubstr("models/car_like_paper.toml"));
}

TEST_F(GainsRecordTest, MissingMatrix) {
  EXPECT_THAT(error("{\"model\": \"car_like_paper\", \"L\": [], \"Q\": []}", "K"), HasSubstr("missing"));
  EXPECT_THAT(error(std::string("{\"model\": \"car_like_paper\", \"K\": ") + kK + ", \"L\": " + kL + "}", "Q"),
              HasSubstr("missing"));
}

TEST_F(GainsRecordTest, WrongShapes) {
  EXPECT_THAT(error(record("\"car_like_paper\"", "\"ten\""), "K"), HasSubstr("5 x 5"));
  EXPECT_THAT(error(record("\"car_like_paper\"", "[[1, 0], [0, 1]]"), "K"), HasSubstr("got 2 rows"));
  EXPECT_THAT(error(record("\"car_like_paper\"", "[[10, 0, 0, 0, 0], 3, [], [], []]"), "K[1]"),
              HasSubstr("got number 3"));
  EXPECT_THAT(error(record("\"car_like_paper\"", "[[10, 0, 0, 0, 0], [0, 10, 0, 0], [], [], []]"), "K[1]"),
              HasSubstr("got 4"));
  // L must be m x p = 2 x 5, not its transpose.
  EXPECT_THAT(error(record("\"car_like_paper\"", kK, "[[0, 0], [0, 0], [0, 0], [1, 0], [0, 1]]"), "L"),
              HasSubstr("2 x 5"));
  EXPECT_THAT(error(record("\"car_like_paper\"", kK, kL, "[[0.1]]"), "Q"), HasSubstr("5 x 5"));
}

TEST_F(GainsRecordTest, NonNumericEntries) {
  auto K_with = [](const std::string& entry) {
    return "[[10, 0, 0, 0, 0], [0, 10, 0, 0, 0], [0, 0, 10, " + entry +
           ", 0], [0, 0, 0, 10, 0], [0, 0, 0, 0, 10]]";
  };
  EXPECT_THAT(error(record("\"car_like_paper\"", K_with("\"nan\"")), "K[2][3]"),
              HasSubstr("expected a finite number, got string \"nan\""));
  EXPECT_THAT(error(record("\"car_like_paper\"", K_with("true")), "K[2][3]"), HasSubstr("boolean"));
  EXPECT_THAT(error(record("\"car_like_paper\"", K_with("null")), "K[2][3]"), HasSubstr("null"));
  EXPECT_THAT(error(record("\"car_like_paper\"", K_with("[0]")), "K[2][3]"), HasSubstr("array"));
  EXPECT_THAT(error(record("\"car_like_paper\"", K_with("-1e400")), "K[2][3] at line 2, column 55 (byte 83)"),
              HasSubstr("-1e400"));
}

}  // namespace
}  // namespace spoofguard::verify
