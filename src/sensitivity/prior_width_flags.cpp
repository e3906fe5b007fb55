// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/prior_width_flags.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pilqr {

void applyPriorWidthFlags(const ParameterSet& params, const std::vector<std::string>& flags,
                          const std::string& flag_name, const std::string& paths_flag, Vector& width) {
  for (const std::string& flag : flags) {
    const auto fail = [&](const std::string& why) {
      throw std::invalid_argument(flag_name + " '" + flag + "': " + why);
    };
    const std::size_t eq = flag.rfind('=');
    if (eq == std::string::npos || eq == 0) fail("expected PATH=WIDTH (PATH one of the " + paths_flag + " paths)");
    const std::string path = flag.substr(0, eq);
    int q = -1;
    for (std::size_t i = 0; i < params.parameters().size(); ++i)
      if (params.parameters()[i].path == path) q = static_cast<int>(i);
    if (q < 0) fail("'" + path + "' is not one of the " + paths_flag + " paths");
    std::vector<double> values;
    std::stringstream list(flag.substr(eq + 1));
    for (std::string item; std::getline(list, item, ',');) {
      std::size_t used = 0;
      double v = NAN;
      try {
        v = item == "inf" ? INFINITY : std::stod(item, &used);
      } catch (const std::exception&) {
      }
      if (item != "inf" && used != item.size()) fail("not a number: '" + item + "'");
      if (!(v > 0.0)) fail("a width must be positive ('inf': no prior on the entry)");
      values.push_back(v);
    }
    const int n = params.parameters()[q].size();
    if (values.size() != 1 && static_cast<int>(values.size()) != n)
      fail("give one width or " + std::to_string(n) + " (one per entry of " + path + ")");
    for (int e = 0; e < n; ++e) width(params.offset(q) + e) = values.size() == 1 ? values[0] : values[e];
  }
}

}  // namespace pilqr
