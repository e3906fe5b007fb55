// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// PATH=W[,W...] settings that set a Gaussian prior's widths for one parameter
// path's entries (`pilqr fit --prior-width`, `pilqr mpc --estimate-prior-width`,
// pilqr_ros's estimate_prior_width): one value for all of the path's entries
// or one each; 'inf': no prior on the entry. Here, not in the CLI, so that
// every front end checks them alike.
#include <string>
#include <vector>

#include "pilqr/sensitivity/parameter_set.hpp"

namespace pilqr {

// `width` holds the defaults and gets the flags' values; `flag_name` and
// `paths_flag` name the settings in errors (std::invalid_argument).
void applyPriorWidthFlags(const ParameterSet& params, const std::vector<std::string>& flags,
                          const std::string& flag_name, const std::string& paths_flag, Vector& width);

}  // namespace pilqr
