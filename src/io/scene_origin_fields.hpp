// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The scenario's optional `commonroad:` block (docs/commonroad.md, "The
// scene's origin") read with field-path errors, and written as JSON into a
// result (the same keys, so that `pilqr evaluate` and `pilqr export` read
// either).
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "pilqr/game/scene_origin.hpp"
#include "yaml_fields.hpp"

namespace pilqr::scene_origin_fields {

// `agents` maps the scenario's agent names to their indices: every entry of
// commonroad.agents must name one of them.
SceneOrigin parse(const yaml_fields::Field& f, const std::map<std::string, int>& agents);

nlohmann::json toJson(const SceneOrigin& origin);

}  // namespace pilqr::scene_origin_fields
