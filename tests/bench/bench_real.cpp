// SPDX-License-Identifier: MIT
// Real recordings: how well does a calibration predict a pose it has not seen
// (docs/performance.md, "Real recordings: held-out norm error")?
//
// For each real recording in ../shared/real (other projects' data, see its
// README): the poses are found by the tool's own find_poses, and on the same
// pose means the norm error |‖C(r_i − b)‖ − 1| (in g) of each pose is
// predicted by EXACT leave-one-pose-out (fit on all poses but i, evaluate
// pose i) with three fits:
//   accelcal  calibrate_gravity_norm, the whole robust engine rerun per fold
//             (held skews, misfit, outliers); a refused fold: no prediction;
//   plain-9   an unweighted Gauss–Newton (Levenberg–Marquardt) fit of b and an
//             upper-triangular C, written here from the model alone and
//             started from a sphere fit; singular or not converged: none;
//   plain-6   the same with a diagonal C (the axis-aligned ellipsoid).
// Also printed: accelcal's own linearised figure (held_out_norm_rms) from the
// all-pose fit, its held parameters, misfit, poses used and dropped.
//
// Exits 1 when, on some file, accelcal's exact leave-one-out RMS exceeds a
// plain fit's by more than 5 % over the poses both predict (so it exceeds the
// better of the two) and the pose-by-pose difference of the squared errors is
// more than 2 standard errors above 0 (on ten poses the RMS itself is only
// known to about 20 %: docs/performance.md), when accelcal predicts no pose or refuses the all-pose
// fit, or when the recordings are missing and CI=true; exits 0 with a message
// when they are missing otherwise.
//
//   bench_real [--dir=PATH]   (default: ACCELCAL_SOURCE_DIR/../shared/real)
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelcal/calibration/gravity_norm.hpp"
#include "accelcal/calibration/robust_fit.hpp"
#include "accelcal/calibration/util.hpp"
#include "accelcal/io/recording.hpp"
#include "command.hpp"
#include "poses.hpp"
#include "upper_triangular.hpp"

namespace {

namespace fs = std::filesystem;
using accelcal::calibration::calibrate_gravity_norm;
using accelcal::calibration::GravityNormResult;
using accelcal::calibration::PoseObservation;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLoseBy = 1.05;  // accelcal may be at most 5 % worse than a plain fit

// u = C·(r − b), the calibrated reading in g.
struct Model {
  Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

double norm_error(const Model& m, const Eigen::Vector3d& r) {
  return (m.C * (r - m.b)).norm() - 1.0;
}

// ---------------------------------------------------------------------------
// The plain reference fits, from the model alone (no accelcal code).

// Centre and radius of the algebraic sphere fit |r|² = 2 c·r + d (ρ² = d + |c|²),
// solved on the means pre-centred and pre-scaled by their mean and spread.
struct Sphere {
  Eigen::Vector3d centre;
  double radius = 0.0;
};

std::optional<Sphere> sphere_fit(const std::vector<Eigen::Vector3d>& r) {
  if (r.size() < 4) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : r) mean += v;
  mean /= static_cast<double>(r.size());
  double spread = 0.0;
  for (const auto& v : r) spread += (v - mean).squaredNorm();
  spread = std::sqrt(spread / static_cast<double>(r.size()));
  if (!(spread > 0.0)) return std::nullopt;
  const auto n = static_cast<Eigen::Index>(r.size());
  Eigen::MatrixXd a(n, 4);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (r[static_cast<std::size_t>(i)] - mean) / spread;
    a.row(i) << 2.0 * q.transpose(), 1.0;
    y[i] = q.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4) return std::nullopt;
  const Eigen::Vector4d s = qr.solve(y);
  const double rho2 = s[3] + s.head<3>().squaredNorm();
  if (!(rho2 > 0.0)) return std::nullopt;
  return Sphere{mean + spread * s.head<3>(), spread * std::sqrt(rho2)};
}

// Parameters x: b (3), then C's free entries: (C00, C01, C02, C11, C12, C22),
// or (C00, C11, C22) for the diagonal model.
Eigen::Matrix3d correction_of(const Eigen::VectorXd& x, bool diagonal) {
  if (!diagonal) return accelcal_bench::upper_triangular(x, 3);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  c.diagonal() = x.segment<3>(3);
  return c;
}

// Residuals ‖C(q − b)‖ − 1 and their analytic Jacobian.
void evaluate(const Eigen::VectorXd& x, const std::vector<Eigen::Vector3d>& q, bool diagonal,
              Eigen::VectorXd& f, Eigen::MatrixXd& j) {
  const Eigen::Matrix3d c = correction_of(x, diagonal);
  const auto n = static_cast<Eigen::Index>(q.size());
  f.resize(n);
  j.setZero(n, x.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = q[static_cast<std::size_t>(i)] - x.head<3>();
    const Eigen::Vector3d v = c * d;
    const double nv = v.norm();
    f[i] = nv - 1.0;
    if (!(nv > 0.0)) continue;
    const Eigen::Vector3d u = v / nv;
    j.row(i).head<3>() = -(c.transpose() * u).transpose();
    if (diagonal) {
      j.row(i).tail<3>() = u.cwiseProduct(d).transpose();
    } else {
      j.row(i).tail<6>() << u[0] * d[0], u[0] * d[1], u[0] * d[2], u[1] * d[1], u[1] * d[2],
          u[2] * d[2];
    }
  }
}

struct PlainFit {
  bool ok = false;
  std::string why;  // when !ok: "singular" or "not converged"
  Model model;
  double rcond = kNan;       // smallest / largest singular value of the Jacobian
  Eigen::VectorXd leverage;  // diagonal of the hat matrix at the solution
};

constexpr double kSingularRcond = 1e-8;  // cond(JᵀJ) ≥ 1e16: numerically singular

// Levenberg–Marquardt from b = 0, C = I on normalised readings q. Where the
// poses do not determine the model (six axis-aligned orientations for the
// 9-parameter one) it walks off along the flat valley (the centre runs away,
// C degenerates) and stops only at the cap: not converged.
constexpr int kMaxIterations = 2000;
std::optional<Eigen::VectorXd> levenberg_marquardt(const std::vector<Eigen::Vector3d>& q,
                                                   bool diagonal) {
  const Eigen::Index np = diagonal ? 6 : 9;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(np);
  if (diagonal) {
    x.tail<3>().setOnes();
  } else {
    x.tail<6>() << 1.0, 0.0, 0.0, 1.0, 0.0, 1.0;
  }
  Eigen::VectorXd f, f_new;
  Eigen::MatrixXd j, j_new;
  evaluate(x, q, diagonal, f, j);
  double lambda = 1e-3;
  for (int it = 0; it < kMaxIterations; ++it) {
    const Eigen::VectorXd g = j.transpose() * f;
    if (g.lpNorm<Eigen::Infinity>() < 1e-15) return x;  // exact fit (no spare poses)
    const Eigen::MatrixXd a = j.transpose() * j;
    Eigen::MatrixXd damped = a;
    damped.diagonal() += lambda * (a.diagonal().array() + 1e-12 * a.diagonal().maxCoeff()).matrix();
    const Eigen::VectorXd step = damped.fullPivLu().solve(-g);
    if (!step.allFinite()) return std::nullopt;
    const Eigen::VectorXd x_new = x + step;
    evaluate(x_new, q, diagonal, f_new, j_new);
    if (f_new.squaredNorm() < f.squaredNorm()) {
      x = x_new;
      f.swap(f_new);
      j.swap(j_new);
      lambda = std::max(lambda / 10.0, 1e-12);
      if (step.norm() <= 1e-12 * (1.0 + x.norm())) return x;
    } else {
      lambda *= 10.0;
      // No step lowers the cost: at the minimum to rounding, or stuck.
      if (lambda > 1e12) {
        if (g.lpNorm<Eigen::Infinity>() < 1e-10) return x;
        return std::nullopt;
      }
    }
  }
  return std::nullopt;
}

// The plain fit of `r` (readings' unit): normalised by the sphere fit
// (q = (r − centre)/radius), solved, checked and mapped back.
PlainFit plain_fit(const std::vector<Eigen::Vector3d>& r, bool diagonal) {
  PlainFit out;
  const std::optional<Sphere> s = sphere_fit(r);
  const Eigen::Index np = diagonal ? 6 : 9;
  if (!s || static_cast<Eigen::Index>(r.size()) < np) {
    out.why = "singular";
    return out;
  }
  std::vector<Eigen::Vector3d> q(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) q[i] = (r[i] - s->centre) / s->radius;
  const std::optional<Eigen::VectorXd> x = levenberg_marquardt(q, diagonal);
  if (!x) {
    out.why = "not converged";
    return out;
  }
  Eigen::VectorXd f;
  Eigen::MatrixXd j;
  evaluate(*x, q, diagonal, f, j);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU);
  const Eigen::VectorXd sv = svd.singularValues();
  out.rcond = sv[np - 1] / sv[0];
  if (!(out.rcond > kSingularRcond)) {
    out.why = "singular";
    return out;
  }
  out.leverage = svd.matrixU().rowwise().squaredNorm();
  out.model.C = correction_of(*x, diagonal) / s->radius;
  out.model.b = s->centre + s->radius * x->head<3>();
  out.ok = true;
  return out;
}

// ---------------------------------------------------------------------------
// Exact leave-one-pose-out.

struct Fold {
  std::size_t left_out = 0;  // the pose predicted
  double error = kNan;       // pose i's norm error under the fit without it, g; NaN: none
  std::string note;          // what the fit without it did (refused, held, dropped)
};

using Fitter = std::function<std::optional<Model>(const std::vector<PoseObservation>&, Fold&)>;

std::vector<Fold> leave_one_out(const std::vector<PoseObservation>& poses, const Fitter& fit) {
  std::vector<Fold> folds(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    folds[i].left_out = i;
    std::vector<PoseObservation> rest;
    for (std::size_t k = 0; k < poses.size(); ++k)
      if (k != i) rest.push_back(poses[k]);
    const std::optional<Model> m = fit(rest, folds[i]);
    if (m) folds[i].error = norm_error(*m, poses[i].mean);
  }
  return folds;
}

Fitter accelcal_fitter(const std::vector<std::string>& all_fixed) {
  return [all_fixed](const std::vector<PoseObservation>& p, Fold& fold) -> std::optional<Model> {
    const auto fit = calibrate_gravity_norm(p);
    if (!fit.ok()) {
      fold.note = "refused: " + fit.error().message();
      return std::nullopt;
    }
    if (fit->fixed != all_fixed)
      fold.note =
          "held " + (fit->fixed.empty() ? "none" : accelcal::calibration::join(fit->fixed, ","));
    if (!fit->dropped.empty()) {
      // The fold's indices are into the other poses: back to the recording's.
      std::vector<std::string> idx;
      for (std::size_t k : fit->dropped)
        idx.push_back(std::to_string(k < fold.left_out ? k : k + 1));
      fold.note += std::string(fold.note.empty() ? "" : "; ") + "dropped pose " +
                   accelcal::calibration::join(idx, ",");
    }
    return Model{fit->correction, fit->bias};
  };
}

Fitter plain_fitter(bool diagonal, double* worst_rcond) {
  return [diagonal, worst_rcond](const std::vector<PoseObservation>& p,
                                 Fold& fold) -> std::optional<Model> {
    std::vector<Eigen::Vector3d> r;
    for (const PoseObservation& o : p) r.push_back(o.mean);
    const PlainFit f = plain_fit(r, diagonal);
    if (std::isfinite(f.rcond) && !(f.rcond >= *worst_rcond)) *worst_rcond = f.rcond;
    if (!f.ok) {
      fold.note = f.why;
      return std::nullopt;
    }
    return f.model;
  };
}

// RMS of the folds' errors over the poses in `mask` that it predicts.
struct Rms {
  double value = kNan;
  std::size_t predicted = 0;
};

Rms rms(const std::vector<Fold>& folds, const std::vector<bool>& mask) {
  double ss = 0.0;
  Rms out;
  for (std::size_t i = 0; i < folds.size(); ++i) {
    if (!mask[i] || !std::isfinite(folds[i].error)) continue;
    ss += folds[i].error * folds[i].error;
    ++out.predicted;
  }
  if (out.predicted > 0) out.value = std::sqrt(ss / static_cast<double>(out.predicted));
  return out;
}

std::vector<bool> both_predict(const std::vector<Fold>& a, const std::vector<Fold>& b) {
  std::vector<bool> m(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    m[i] = std::isfinite(a[i].error) && std::isfinite(b[i].error);
  return m;
}

// The mean over the common poses of a_i² − p_i² (the difference of the two
// squared held-out errors, pose by pose) in units of its standard error: a
// loss of more than kSignificant is more than the poses' own scatter explains.
constexpr double kSignificant = 2.0;

double paired_z(const std::vector<Fold>& a, const std::vector<Fold>& p,
                const std::vector<bool>& mask) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (mask[i]) d.push_back(a[i].error * a[i].error - p[i].error * p[i].error);
  if (d.size() < 2) return kNan;
  double mean = 0.0, ss = 0.0;
  for (double x : d) mean += x;
  mean /= static_cast<double>(d.size());
  for (double x : d) ss += (x - mean) * (x - mean);
  const double se =
      std::sqrt(ss / static_cast<double>(d.size() - 1) / static_cast<double>(d.size()));
  return se > 0.0 ? mean / se : (mean > 0.0 ? kInf : 0.0);
}

// "3 refused, 10 not converged": why the folds without a prediction have none.
std::string no_prediction(const std::vector<Fold>& folds) {
  std::vector<std::pair<std::string, int>> counts;
  for (const Fold& f : folds) {
    if (std::isfinite(f.error)) continue;
    const std::string why = f.note.rfind("refused", 0) == 0 ? "refused" : f.note;
    auto it =
        std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == why; });
    if (it == counts.end()) {
      counts.emplace_back(why, 1);
    } else {
      ++it->second;
    }
  }
  std::string s;
  for (const auto& [why, n] : counts) s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + why;
  return s.empty() ? "none" : s;
}

// ---------------------------------------------------------------------------
// One recording.

struct Source {
  const char* file;
  accelcal::io::ReadOptions options;
};

struct FileResult {
  std::string file;
  bool ran = false;   // read and calibrated
  bool pass = false;  // accelcal within 5 % of the better plain fit
  std::size_t poses = 0;
  Rms accelcal, plain9, plain6;
  double linearised = kNan;
  std::size_t linearised_poses = 0;
  std::string fixed;
  double misfit = kNan;
  std::size_t used = 0, dropped = 0;
  std::string verdict;  // the comparison, in words
  double worst_ratio =
      kNan;  // accelcal / plain over common poses, the plain fit it does worst against
  std::string worst_against;  // that comparison, for the table
};

std::vector<PoseObservation> read_poses(const fs::path& path, const accelcal::io::ReadOptions& o) {
  const accelcal::io::Recording rec =
      accelcal::tool::checked_input(accelcal::io::read_recording(path.string(), o, {}));
  std::vector<std::string> warnings;
  const auto found = accelcal::tool::find_poses(rec, warnings);
  for (const std::string& w : warnings) std::printf("  warning: %s\n", w.c_str());
  std::vector<PoseObservation> obs;
  for (const auto& p : found) obs.push_back({p.mean, p.mean_sigma, p.samples, p.temp_c});
  std::printf("  %zu samples, %zu poses found\n", rec.size(), obs.size());
  return obs;
}

// The direction of each pose mean from the centre of the means' sphere.
std::vector<Eigen::Vector3d> directions(const std::vector<PoseObservation>& poses) {
  std::vector<Eigen::Vector3d> r;
  for (const PoseObservation& o : poses) r.push_back(o.mean);
  const std::optional<Sphere> s = sphere_fit(r);
  for (Eigen::Vector3d& v : r)
    v = s ? Eigen::Vector3d((v - s->centre).normalized()) : Eigen::Vector3d::Zero();
  return r;
}

void print_pose_table(const std::vector<PoseObservation>& poses, const GravityNormResult& all,
                      const std::vector<Fold>& a, const std::vector<Fold>& p9,
                      const std::vector<Fold>& p6) {
  std::vector<Eigen::Vector3d> r;
  for (const PoseObservation& o : poses) r.push_back(o.mean);
  const PlainFit all9 = plain_fit(r, false), all6 = plain_fit(r, true);
  const std::vector<Eigen::Vector3d> dir = directions(poses);
  const auto mg = [](const Fold& f) { return f.error * 1e3; };
  std::printf("  %4s %-22s %7s %7s %10s %10s %10s %6s %6s  %s\n", "pose", "direction", "samples",
              "z", "accelcal", "plain-9", "plain-6", "h9", "h6", "accelcal's fold");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    std::printf("  %4zu (%+.3f,%+.3f,%+.3f) %7zu %+7.2f %+10.3f %+10.3f %+10.3f %6.3f %6.3f  %s\n",
                i, dir[i].x(), dir[i].y(), dir[i].z(), poses[i].samples, all.pose_residuals[i],
                mg(a[i]), mg(p9[i]), mg(p6[i]), all9.ok ? all9.leverage[ii] : kNan,
                all6.ok ? all6.leverage[ii] : kNan, a[i].note.c_str());
  }
  std::printf(
      "  (z: the pose's residual / sigma in accelcal's all-pose fit; then the held-out norm error\n"
      "   ‖C(r − b)‖ − 1 in mg, nan: no prediction; h9, h6: the plain fits'\n"
      "   leverage of the pose in the all-pose fit, 1: the fit cannot do without it)\n");
  if (all9.ok) {
    const Eigen::Matrix3d& c = all9.model.C;
    std::printf(
        "  plain-9's all-pose cross-axis terms C01/C00 %+.2f %%, C02/C00 %+.2f %%, "
        "C12/C11 %+.2f %%\n",
        100.0 * c(0, 1) / c(0, 0), 100.0 * c(0, 2) / c(0, 0), 100.0 * c(1, 2) / c(1, 1));
  }
}

// Compares accelcal with each plain fit over the poses both predict.
void compare(const std::vector<Fold>& a, const std::vector<Fold>& p9, const std::vector<Fold>& p6,
             FileResult& out) {
  out.pass = out.accelcal.predicted > 0;
  if (!out.pass) out.verdict = "accelcal predicts no pose";
  const std::pair<const char*, const std::vector<Fold>*> plains[] = {{"plain-9", &p9},
                                                                     {"plain-6", &p6}};
  for (const auto& [name, folds] : plains) {
    const std::vector<bool> common = both_predict(a, *folds);
    const Rms ra = rms(a, common), rp = rms(*folds, common);
    if (ra.predicted == 0) {
      std::printf("  vs %s: no pose predicted by both\n", name);
      continue;
    }
    const double ratio = ra.value / rp.value;
    const double z = paired_z(a, *folds, common);
    const bool lost = !(ratio <= kLoseBy) && !(z <= kSignificant);
    if (!(ratio <= out.worst_ratio)) {
      out.worst_ratio = ratio;
      char cell[96];
      std::snprintf(cell, sizeof cell, "%.3f vs %.3f (%s, %zu poses): %.2f, z %+.1f",
                    ra.value * 1e3, rp.value * 1e3, name, ra.predicted, ratio, z);
      out.worst_against = cell;
    }
    std::printf(
        "  vs %s over the %zu poses both predict: accelcal %.3f mg, %s %.3f mg (ratio %.3f, "
        "paired z %+.2f)%s\n",
        name, ra.predicted, ra.value * 1e3, name, rp.value * 1e3, ratio, z,
        lost              ? "  <-- accelcal loses by more than 5 % and 2 standard errors"
        : ratio > kLoseBy ? "  (worse by more than 5 %, but within 2 standard errors: a tie)"
                          : "");
    if (lost) {
      out.pass = false;
      char buf[160];
      std::snprintf(buf, sizeof buf, "%sloses to %s: %.3f vs %.3f mg over %zu poses",
                    out.verdict.empty() ? "" : "; ", name, ra.value * 1e3, rp.value * 1e3,
                    ra.predicted);
      out.verdict += buf;
    }
  }
  if (out.pass) out.verdict = "within 5 % or 2 standard errors of the better plain fit";
}

FileResult run_file(const fs::path& dir, const Source& src) {
  FileResult out;
  out.file = src.file;
  std::printf("\n%s\n", src.file);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<PoseObservation> poses = read_poses(dir / src.file, src.options);
  out.poses = poses.size();
  const auto all = calibrate_gravity_norm(poses);
  if (!all.ok()) {
    out.verdict = "accelcal refuses the all-pose fit: " + all.error().message();
    std::printf("  %s\n", out.verdict.c_str());
    return out;
  }
  out.ran = true;
  out.linearised = all->held_out_norm_rms;
  out.linearised_poses = all->held_out_poses;
  out.fixed = all->fixed.empty() ? "none" : accelcal::calibration::join(all->fixed, ", ");
  out.misfit = all->misfit;
  out.used = all->poses_used;
  out.dropped = all->dropped.size();
  std::printf(
      "  accelcal, all poses: %zu used, %zu dropped, held %s, misfit %.3f mg, residual RMS "
      "%.3f mg, linearised held-out %.3f mg over %zu poses\n",
      out.used, out.dropped, out.fixed.c_str(), out.misfit * 1e3, all->residual_rms * 1e3,
      out.linearised * 1e3, out.linearised_poses);
  double rcond9 = kNan, rcond6 = kNan;  // nan: no fold reached a solution
  const std::vector<Fold> a = leave_one_out(poses, accelcal_fitter(all->fixed));
  const std::vector<Fold> p9 = leave_one_out(poses, plain_fitter(false, &rcond9));
  const std::vector<Fold> p6 = leave_one_out(poses, plain_fitter(true, &rcond6));
  print_pose_table(poses, *all, a, p9, p6);
  std::printf(
      "  plain fits' worst 1/cond(J) over the folds: plain-9 %.2g, plain-6 %.2g "
      "(singular below %.0e; nan: no fold reached a solution)\n",
      rcond9, rcond6, kSingularRcond);
  std::printf("  folds without a prediction: accelcal %s; plain-9 %s; plain-6 %s\n",
              no_prediction(a).c_str(), no_prediction(p9).c_str(), no_prediction(p6).c_str());
  const std::vector<bool> every(poses.size(), true);
  out.accelcal = rms(a, every);
  out.plain9 = rms(p9, every);
  out.plain6 = rms(p6, every);
  compare(a, p9, p6, out);
  std::printf("  %s (%.1f s)\n", out.verdict.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return out;
}

void print_summary(const std::vector<FileResult>& results) {
  std::printf(
      "\n| file | poses | accelcal LOO RMS, mg [predicted/total] | accelcal linearised, mg "
      "[poses] | plain-9 LOO RMS, mg | plain-6 LOO RMS, mg | accelcal held at 0 | misfit, mg "
      "| accelcal vs the better plain fit, common poses, mg: ratio |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const FileResult& r : results) {
    if (!r.ran) {
      std::printf("| %s | %zu | %s | | | | | | |\n", r.file.c_str(), r.poses, r.verdict.c_str());
      continue;
    }
    std::printf(
        "| %s | %zu (%zu used, %zu dropped) | %.3f [%zu/%zu] | %.3f [%zu] | %.3f [%zu/%zu] | "
        "%.3f [%zu/%zu] | %s | %.3f | %s |\n",
        r.file.c_str(), r.poses, r.used, r.dropped, r.accelcal.value * 1e3, r.accelcal.predicted,
        r.poses, r.linearised * 1e3, r.linearised_poses, r.plain9.value * 1e3, r.plain9.predicted,
        r.poses, r.plain6.value * 1e3, r.plain6.predicted, r.poses, r.fixed.c_str(), r.misfit * 1e3,
        r.worst_against.c_str());
  }
}

bool on_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

std::vector<Source> sources() {
  std::vector<Source> s(3);
  s[0].file = "imucal_annotated_session.csv";
  s[0].options.time_column = "samples";
  s[0].options.rate = 204.8;
  s[1].file = "imucal_ferraris_session.csv";
  s[1].options.time_column = "n_samples";
  s[1].options.rate = 102.4;
  s[2].file = "mpu6050_tomisuarez2_calibration.csv";  // its 4 metadata lines are found
  s[2].options.rate = 100.0;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path dir = fs::path(ACCELCAL_SOURCE_DIR) / ".." / "shared" / "real";
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], "--dir=", 6) == 0) dir = argv[i] + 6;
  if (!fs::is_directory(dir)) {
    std::printf("no real recordings at %s (not part of a clone)%s\n", dir.string().c_str(),
                on_ci() ? ": CI must run them, FAIL" : "; nothing to measure");
    return on_ci() ? 1 : 0;
  }
  accelcal::calibration::quiet_solver_log();
  std::vector<FileResult> results;
  bool pass = true;
  for (const Source& src : sources()) {
    if (!fs::is_regular_file(dir / src.file)) {
      std::printf("\n%s: missing in %s, FAIL\n", src.file, dir.string().c_str());
      pass = false;
      continue;
    }
    try {
      results.push_back(run_file(dir, src));
    } catch (const std::exception& e) {
      std::printf("  cannot read %s: %s\n", src.file, e.what());
      pass = false;
      continue;
    }
    pass = pass && results.back().pass;
  }
  print_summary(results);
  std::printf(
      "\n%s  accelcal's exact leave-one-pose-out RMS within 5 %% of the better plain fit, "
      "or no worse by more than 2 standard errors of the pose-by-pose difference, on every "
      "file\n",
      pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
