#pragma once
/// \file fig2.hpp
/// `jamlab report DIR` on a sweep: the paper's Fig. 2, the packing fraction
/// of each task's prepared packing (step 0) against the grains' aspect ratio,
/// one line per protocol, the mean over seeds with their scatter (sample
/// standard deviation) as error bars; CSV beside; tasks not done or not
/// certified listed in report.md.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "experiments/sweep/sweep.hpp"

namespace jamlab::experiments::sweep {

/// One task as the report sees it.
struct TaskResult {
  std::string id;          ///< task id
  std::string protocol;    ///< protocol
  std::string line;        ///< its line of Fig. 2 (fig2_line; empty: the protocol's)
  std::uint64_t seed = 0;  ///< seed
  double alpha = NAN;      ///< c/a of its grains (1 for spheres; NaN: not a spheroid)
  std::string state;       ///< view_task's state
  double phi = NAN;        ///< φ after the preparation (step 0), NaN when there is no ledger yet
  bool certified = false;  ///< step 0's certificate passed within its time limit
};

/// One point of Fig. 2: a line (a protocol, and the values of any other grid
/// key) at one aspect ratio, over its seeds.
struct Fig2Point {
  std::string protocol;       ///< the line's label (fig2_line)
  double alpha = NAN;         ///< aspect ratio c/a
  std::vector<double> phis;   ///< φ of each seed's task that has one
  double mean = NAN;          ///< mean of phis
  double sd = NAN;            ///< sample standard deviation of phis (NaN with one)
};

/// The aspect ratio c/a of a resolved config's grains: 1 for spheres, c/a for
/// a superellipsoid with a = b, NaN otherwise.
double aspect_ratio_of(const std::string& config_json);
/// The line of Fig. 2 a task belongs to: its protocol, then "key=value" for
/// each grid key but the aspect ratio, so that a sweep over friction too
/// draws one curve per friction instead of averaging over it.
std::string fig2_line(const Task& t);
/// Every task of the sweep in `dir`, with its φ where its ledger has step 0.
std::vector<TaskResult> collect(const fs::path& dir);
/// The points of Fig. 2 (protocols in plan order, α ascending); tasks
/// without φ are left out, uncertified ones are kept (report.md lists them).
std::vector<Fig2Point> fig2_points(const std::vector<TaskResult>& tasks);

/// Write fig2_phi_vs_aspect.{csv,gp,png,svg}, tasks.csv and report.md into
/// `out` (created); returns the notes (missing, uncertified, gnuplot), also in report.md.
std::vector<std::string> write_sweep_report(const fs::path& dir, const fs::path& out);

}  // namespace jamlab::experiments::sweep
