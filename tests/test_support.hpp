// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Shared helpers for the test suite: data paths, reading result JSON files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "pilqr/game/game.hpp"
#include "pilqr/game/trajectory.hpp"
#include "pilqr/io/scenario_loader.hpp"

namespace pilqr::test {

// (kInf is the library's, in pilqr/core/types.hpp.)
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The whole file at `path` ("" when it cannot be read).
inline std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string dataPath(const std::string& name) { return std::string(PILQR_TEST_DATA_DIR) + "/" + name; }
inline std::string scenarioPath(const std::string& name) {
  return std::string(PILQR_SCENARIO_DIR) + "/" + name;
}

inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Joint trajectory of a result JSON (format of docs/result-format.md), agents
// matched to the game by name.
inline Trajectory trajectoryFromJson(const Game& game, const nlohmann::json& doc) {
  Trajectory t;
  t.x.assign(game.horizon + 1, Vector::Zero(game.stateDim()));
  t.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  for (int i = 0; i < game.agentCount(); ++i) {
    for (const auto& agent : doc.at("agents")) {
      if (agent.at("name") != game.agents[i].name) continue;
      for (int k = 0; k <= game.horizon; ++k)
        for (int a = 0; a < game.agents[i].dynamics->stateDim(); ++a)
          t.x[k](game.stateOffset(i) + a) = agent.at("states").at(k).at(a).get<double>();
      for (int k = 0; k < game.horizon; ++k)
        for (int a = 0; a < game.agents[i].dynamics->controlDim(); ++a)
          t.u[k](game.controlOffset(i) + a) = agent.at("controls").at(k).at(a).get<double>();
    }
  }
  return t;
}

// Runs the pilqr executable with `arguments`, capturing stdout and stderr.
struct CliRun {
  int exit_code;
  std::string output;
};

// `prefix` goes before the executable (e.g. "runuser -u nobody -- ").
inline CliRun runCli(const std::string& arguments, const std::string& prefix = "") {
  const std::string command = prefix + std::string(PILQR_CLI) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// The paper's three-car intersection, as shipped.
inline Game intersection() { return loadScenarioFile(scenarioPath("intersection3.yaml")); }

inline std::string commonRoadPath(const std::string& name) { return dataPath("commonroad/" + name); }

// `text` with the first `from` replaced by `to` (a failure when there is none).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// n entries drawn uniformly from [lo, hi], in index order.
inline Vector randomVector(int n, std::mt19937& rng, double lo = -1.0, double hi = 1.0) {
  std::uniform_real_distribution<double> dist(lo, hi);
  Vector v(n);
  for (int i = 0; i < n; ++i) v(i) = dist(rng);
  return v;
}

// M M' + shift I for a random M: symmetric, eigenvalues at least `shift`.
inline Matrix randomSpd(int n, std::mt19937& rng, double shift) {
  Matrix M(n, n);
  for (int i = 0; i < n; ++i) M.col(i) = randomVector(n, rng, -1.0, 1.0);
  return M * M.transpose() + shift * Matrix::Identity(n, n);
}

// Matrices equal within tol relative to 1 + the expected's largest entry; the failure shows both.
inline ::testing::AssertionResult nearMatrix(const Matrix& actual, const Matrix& expected, double tol) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols())
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols() << " vs "
                                         << expected.rows() << "x" << expected.cols();
  if (!actual.allFinite()) return ::testing::AssertionFailure() << "non-finite entries:\n" << actual;
  const double scale = 1.0 + expected.cwiseAbs().maxCoeff();
  const double err = (actual - expected).cwiseAbs().maxCoeff();
  if (err <= tol * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max error " << err << " > " << tol * scale << "\nactual:\n"
                                       << actual << "\nexpected:\n"
                                       << expected;
}

inline double relativeDifference(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

}  // namespace pilqr::test
