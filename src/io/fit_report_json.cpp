// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/fit_report_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace pilqr {
namespace {

using nlohmann::ordered_json;

// A number, or null where it is not finite (an undetermined deviation, an unsolved start).
ordered_json finite(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

}  // namespace

std::string fitReportJson(const Game& scenario, const ParameterSet& params, const FitResult& fit) {
  ordered_json doc;
  doc["scenario"] = scenario.name;
  doc["status"] = std::string(fitStatusName(fit.status));
  if (!fit.message.empty()) doc["message"] = fit.message;
  doc["equilibrium"] = std::string(equilibriumKindName(fit.sensitivity.kind));
  doc["start"] = fit.start;
  doc["starts"] = fit.starts;
  doc["far_from_observations"] = fit.far_from_observations;
  ordered_json kkt;
  kkt["applicable"] = fit.inverse_kkt.applicable;
  if (fit.inverse_kkt.applicable) {
    kkt["stationarity_initial"] = finite(fit.inverse_kkt.residual_initial);
    kkt["stationarity"] = finite(fit.inverse_kkt.residual);
    kkt["rank"] = fit.inverse_kkt.rank;
    kkt["active_rows"] = fit.inverse_kkt.active_rows;  // constraint rows whose multipliers were unknowns
    kkt["reconstruction_rms"] = finite(fit.inverse_kkt.reconstruction_rms);
  } else if (!fit.inverse_kkt.why_not.empty()) {
    kkt["why_not"] = fit.inverse_kkt.why_not;
  }
  doc["inverse_kkt"] = kkt;
  doc["observations"] = fit.observations;
  doc["rms_initial"] = finite(fit.rms_initial);
  doc["rms_start"] = finite(fit.rms_start);
  doc["rms"] = finite(fit.rms);
  doc["sigma"] = finite(fit.sigma);
  if (fit.has_prior) {
    // The fitted objective's two parts: how much of it the prior holds.
    ordered_json prior;
    prior["noise"] = fit.prior_noise;
    prior["observation_cost"] = fit.observation_cost;
    prior["prior_cost"] = fit.prior_cost;
    const double total = fit.observation_cost + fit.prior_cost;
    prior["prior_fraction"] = total > 0.0 ? ordered_json(fit.prior_cost / total) : ordered_json(0.0);
    doc["prior"] = prior;
  }
  doc["iterations"] = fit.iterations;
  doc["solves"] = fit.solves;
  doc["continuations"] = fit.continuations;
  doc["sensitivity_solves"] = fit.sensitivity_solves;
  // Jacobian columns taken by differences of re-solves, where the equilibrium had no derivative (each entry's
  // own count is its parameter's `differenced`).
  doc["differenced_columns"] = fit.differenced_columns;
  doc["time_ms"] = fit.time_ms;
  ordered_json list = ordered_json::array();
  for (std::size_t q = 0; q < params.parameters().size(); ++q) {
    const ResolvedParameter& p = params.parameters()[q];
    ordered_json entry;
    entry["path"] = p.path;
    ordered_json values = ordered_json::array(), initial = ordered_json::array(), deviation = ordered_json::array();
    ordered_json labels = ordered_json::array(), identifiable = ordered_json::array();
    ordered_json differenced = ordered_json::array();
    for (int e = 0; e < p.size(); ++e) {
      const int j = params.offset(static_cast<int>(q)) + e;
      labels.push_back(fit.labels[j]);
      differenced.push_back(j < static_cast<int>(fit.differenced_per_entry.size()) ? fit.differenced_per_entry[j] : 0);
      values.push_back(fit.theta(j));
      initial.push_back(fit.theta_initial(j));
      deviation.push_back(finite(fit.standard_deviation(j)));
      identifiable.push_back(j < static_cast<int>(fit.identifiable.size()) && fit.identifiable[j]);
    }
    entry["entries"] = labels;
    entry["value"] = values;
    entry["initial"] = initial;
    entry["std"] = deviation;
    entry["identifiable"] = identifiable;
    entry["differenced"] = differenced;  // Jacobian columns of each entry taken by differences of re-solves
    if (fit.has_prior) {
      ordered_json mean = ordered_json::array(), width = ordered_json::array(), z = ordered_json::array();
      for (int e = 0; e < p.size(); ++e) {
        const int j = params.offset(static_cast<int>(q)) + e;
        mean.push_back(fit.prior_mean(j));
        width.push_back(finite(fit.prior_width(j)));
        z.push_back(finite((fit.theta(j) - fit.prior_mean(j)) / fit.prior_width(j)));
      }
      entry["prior_mean"] = mean;
      entry["prior_width"] = width;  // null: no prior on that entry
      entry["prior_z"] = z;          // (value - mean) / width
    }
    list.push_back(entry);
  }
  doc["parameters"] = list;
  ordered_json covariance = ordered_json::array();
  for (int a = 0; a < fit.covariance.rows(); ++a) {
    ordered_json row = ordered_json::array();
    for (int c = 0; c < fit.covariance.cols(); ++c) row.push_back(finite(fit.covariance(a, c)));
    covariance.push_back(row);
  }
  doc["covariance"] = covariance;
  ordered_json s;
  s["status"] = std::string(sensitivityStatusName(fit.sensitivity.status));
  if (!fit.sensitivity.message.empty()) s["message"] = fit.sensitivity.message;
  s["stationarity"] = fit.sensitivity.residual;
  doc["sensitivity"] = s;
  return doc.dump(1) + "\n";
}

}  // namespace pilqr
