// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Where a simulated plant's noise enters (pilqr mpc --noise-model; docs/mpc.md, "Noise").
#include <optional>
#include <string>
#include <string_view>

namespace pilqr {

enum class NoiseModel {
  kState,  // added to every state entry after each plant step (a disturbance on the state itself)
  kInput,  // added to every control entry before the plant integrates it (a disturbance through the motion)
};

inline const char* noiseModelName(NoiseModel model) { return model == NoiseModel::kInput ? "input" : "state"; }

inline std::optional<NoiseModel> noiseModelFromName(std::string_view name) {
  if (name == "state") return NoiseModel::kState;
  if (name == "input") return NoiseModel::kInput;
  return std::nullopt;
}

inline constexpr const char* kNoiseModelChoices = "state or input";

}  // namespace pilqr
