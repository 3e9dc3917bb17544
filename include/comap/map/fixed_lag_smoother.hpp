/// @file
/// Online estimation of moving robots: a fixed-lag smoother over the trajectory problem. It keeps
/// the keyframes of the last `lag` seconds of every robot and the unknown landmarks, and folds the
/// older keyframes into a dense Gaussian prior by the Schur complement of their information, with
/// that prior's linearization point held fixed (the prior's first-estimate Jacobians; Dong-Si and Mourikis,
/// "Motion tracking with fixed-lag smoothing: algorithm and consistency analysis", ICRA 2011;
/// Leutenegger et al., "Keyframe-based visual-inertial odometry", IJRR 34(3), 2015). Each update
/// costs the same after 10 s or 10 h: the window and the prior are bounded by the lag, the robots
/// and the map.
#pragma once

#include <comap/core/measurement.hpp>
#include <comap/core/odometry.hpp>
#include <comap/core/odometry_chain.hpp>
#include <comap/map/relative_position.hpp>
#include <comap/map/trajectory_solver.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace comap {

/// Options of FixedLagSmoother.
template <typename Scalar> struct FixedLagOptions {
  /// The factors and their noise as in the batch: keyframe_interval, the Huber scales, the
  /// sighting biases (never marginalized, like the landmarks), the fix and its window, the
  /// initialization gate, and the repeats the covariances count (error_correlation_time,
  /// common_bearing_correlation, odometry_repeats; each observation's repeats are those known when
  /// it is marginalized). Not used online: max_iterations, relative_cost_tolerance, marginals.
  TrajectoryOptions<Scalar> trajectory;
  double lag = 2.0;                   ///< keyframes newer than now - lag stay in the window [s]
  double marginalization_step = 0.5;  ///< marginalize once the oldest keyframe is this far past the lag [s]
  int iterations = 3;                 ///< Levenberg-Marquardt iterations per update, warm-started
  double relative_cost_tolerance = 1e-6;  ///< an update stops iterating below this relative drop
  double max_extrapolation = 1.0;     ///< poseAt() holds the last odometry's motion this far past it [s]
  /// A frame or sighting waits for its robot's odometry to reach its time this long; past it the
  /// odometry counts as interrupted (the robot then needs a new fix) [s].
  double odometry_patience = 1.0;
  /// A robot's sighting biases for a landmark it has not seen for this long (and that no keyframe
  /// left in the window uses) leave the prior, marginalized (the Schur complement, as keyframes);
  /// seen again, the pair starts from its prior N(0, sigma^2): a bias constant over a visit, not
  /// over the run. The prior, the solver's matrices and their caches are then bounded by the
  /// pairs seen in the last bias_memory seconds, not by every pair of the map (a few bytes per
  /// pair ever seen remain); infinity keeps every pair, as the batch does [s].
  double bias_memory = 60.0;
};

/// What FixedLagSmoother holds and has done (its memory is bounded by these, not by the run).
struct FixedLagStatistics {
  std::size_t window_keyframes = 0;   ///< keyframes in the window, all robots
  std::size_t prior_variables = 0;    ///< scalar variables of the marginalization prior
  std::size_t landmarks = 0;          ///< unknown landmarks mapped
  std::size_t odometry_held = 0;      ///< odometry increments held, all robots
  std::size_t pending = 0;            ///< frames and sightings waiting for odometry
  std::size_t bytes = 0;              ///< the heap those containers hold, from their sizes (not the solver's caches)
  long marginalizations = 0;
  long frames_used = 0, frames_before_fix = 0, frames_unused = 0;  ///< unused: across an odometry gap, none fixing
  long sightings_used = 0, sightings_unused = 0;  ///< unused: a robot not tracked at that time
  long biases_retired = 0;  ///< robot-landmark bias pairs marginalized after bias_memory unseen
};

namespace detail {

/// A variable of the smoother: an unknown landmark (by id), a robot's keyframe (by serial), or a
/// robot's sighting biases for one landmark (by id).
struct LagVariable {
  enum Kind { kLandmark, kKeyframe, kBias };
  Kind kind = kKeyframe;
  std::size_t robot = 0;
  std::uint64_t key = 0;  ///< the landmark id's bits, or the keyframe's serial
  int dimension() const { return kind == kKeyframe ? 3 : 2; }
};

struct LagKeyframe {
  std::uint64_t serial = 0;
  double time = 0.0;
  Pose2d pose;
  Eigen::Matrix3d forward_covariance = Eigen::Matrix3d::Zero();  ///< the forward pass's, for gating only
  bool odometry_factor = false;  ///< an odometry factor ties it to the previous window keyframe
  Odometry<double> odometry;     ///< from the previous keyframe, when odometry_factor
  Eigen::Matrix3d root = Eigen::Matrix3d::Zero(), repeated_root = Eigen::Matrix3d::Zero();
  bool frame = false;  ///< an observation frame at this time
  std::vector<Observation<double>> observations;
};

struct LagSighting {
  double time = 0.0;
  std::size_t observer = 0, target = 0;
  std::uint64_t observer_serial = 0, target_serial = 0;
  Vector2<double> p_robot = Vector2<double>::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};

struct LagRobot {
  std::string name;
  double latest = -std::numeric_limits<double>::infinity();  ///< the latest time of its own data [s]
  OdometryChain<double> odometry;
  std::deque<LagKeyframe> window;  ///< time order
  bool tracking = false;           ///< odometry ties the newest keyframe to the robot's present
  bool marginalized = false;       ///< keyframes of its current run went into the prior
  std::deque<ObservationFrame<double>> recent;   ///< the last fix_window seconds of frames, for fixes
  std::vector<ObservationFrame<double>> pending;  ///< frames past the odometry's end, time order
};

/// The repeats n(t) = sum_j exp(-|t - t_j| / tau) of one error series in bounded memory: the
/// forward sums f_i = 1 + exp(-(t_i - t_i-1) / tau) f_i-1 carry the forgotten past, the entries
/// kept since the window's front give the rest.
struct RepeatSeries {
  std::deque<std::pair<double, double>> entries;  ///< (time, forward sum), time order

  void insert(double time, double tau) {
    auto at = std::upper_bound(entries.begin(), entries.end(), time,
                               [](double t, const std::pair<double, double>& e) { return t < e.first; });
    at = entries.insert(at, {time, 1.0});
    for (auto e = at; e != entries.end(); ++e) {
      e->second = e == entries.begin() ? 1.0 : 1.0 + std::exp(-(e->first - std::prev(e)->first) / tau) * std::prev(e)->second;
    }
  }
  /// n at an entry's @p time (the last entry at it: its forward sum holds those before).
  double repeats(double time, double tau) const {
    auto after = std::upper_bound(entries.begin(), entries.end(), time,
                                  [](double t, const std::pair<double, double>& e) { return t < e.first; });
    if (after == entries.begin()) return 1.0;
    double n = std::prev(after)->second;
    for (; after != entries.end(); ++after) n += std::exp(-(after->first - time) / tau);
    return n;
  }
  /// Forgets entries before @p time but the last of them, whose sum the next ones need.
  void dropBefore(double time) {
    while (entries.size() >= 2 && entries[1].first < time) entries.pop_front();
  }
};

}  // namespace detail

/// @brief The online estimate of moving robots and the unknown landmarks: feed each robot's
/// odometry, observation frames and sightings as they arrive (any interleaving of robots; per robot
/// odometry in time order, frames and sightings out of order within the lag), ask at any time for
/// every robot's pose now, the map, and where another robot is from one. The factors are
/// solveTrajectories()'s (point factors against known and unknown landmarks and other robots,
/// odometry factors between keyframes, Huber losses); a robot starts at its first fix
/// (frameFix(), with the frames of the fix window kept as keyframes) and after an odometry gap
/// waits for the next. Keyframes older than now - lag (but each robot's newest) are marginalized
/// into a dense prior over the landmarks and the keyframes they touch, H' = H_RR - H_RM H_MM^+ H_MR,
/// b' = b_R - H_RM H_MM^+ b_M, linearized once at x0 and never again (each measurement's
/// information enters once; the window's own factors on those variables are linearized at the
/// current estimate, as in Leutenegger et al.); each update runs a few warm-started
/// Levenberg-Marquardt steps (dense Cholesky) over the window and the landmarks with that prior.
/// The const queries fill a covariance cache: one smoother must not be queried from two threads
/// at once. Covariances come from a
/// second information of the same factors with their repeats counted (as the batch's marginals).
/// The answer at time t uses only what was added up to then. Works in double.
template <typename Scalar> class FixedLagSmoother {
 public:
  /// @brief A smoother for @p robots (names, each once) among the @p known landmarks.
  /// @return kEmptyInput (no robot), kDuplicateId (a name twice), kTimeOrder (lag, keyframe interval,
  /// marginalization step or patience not > 0, error_correlation_time < 0), kNonFiniteInput,
  /// kInvalidWeight (odometry_repeats <= 0, common_bearing_correlation outside [0, 1], iterations < 1)
  static Result<FixedLagSmoother> make(const KnownLandmarks<Scalar>& known, const std::vector<std::string>& robots,
                                       const FixedLagOptions<Scalar>& options = {});

  /// @brief One odometry increment of @p robot, after its previous one (a gap between them is an
  /// interruption: the robot then waits for a new fix).
  /// @return kUnknownRobot, OdometryChain::append()'s errors (kTimeOrder: going backwards,
  /// kNonFiniteInput, kInvalidCovariance), kTooOld (ending before now - lag); the estimator is
  /// unchanged on error
  Status addOdometry(const std::string& robot, const Odometry<Scalar>& increment);

  /// @brief The observations @p robot made at frame.time (one frame per robot and time). A frame
  /// that cannot be placed (late, between keyframes that odometry does not tie; in an odometry gap
  /// with no fix) is accepted and counted in statistics().frames_unused.
  /// @return kUnknownRobot, kNonFiniteInput, checkObservationList()'s errors, kTooOld (before
  /// now - lag, or before the robot's window when its older keyframes were marginalized),
  /// kTimeOrder (a frame at a time this robot already has one); the estimator is unchanged on error
  Status addFrame(const std::string& robot, const ObservationFrame<Scalar>& frame);

  /// @brief Robot @p observer saw robot @p target at @p time, at @p p_robot in its own frame.
  /// @return kUnknownRobot, kInvalidId (a robot sighting itself), kNonFiniteInput,
  /// kInvalidCovariance, kTooOld; the estimator is unchanged on error
  Status addSighting(const std::string& observer, const std::string& target, double time, const Vector2<Scalar>& p_robot,
                     const Matrix2<Scalar>& covariance);

  /// @brief @p robot's pose at @p time from what was added so far: the newest keyframe at or
  /// before it carried by odometry (predictWith(), the odometry's covariance times its repeats),
  /// past the odometry's end by its last motion held (leadingFraction()) up to max_extrapolation.
  /// @return kUnknownRobot, kNonFiniteInput, kRobotNotLocalized (no keyframe at or before @p time
  /// in the window, across an odometry gap, or too far past the odometry), kDegenerateGeometry (the
  /// information is singular: a variable the data do not determine)
  Result<TimedPose<Scalar>> poseAt(const std::string& robot, double time) const;

  /// @brief poseAt() at the end of @p robot's odometry (its present as far as the smoother knows).
  /// @return poseAt()'s errors; kRobotNotLocalized before the robot's first fix
  Result<TimedPose<Scalar>> currentPose(const std::string& robot) const;

  /// @brief Where @p other is from @p robot at @p time: p = R_a^T (t_b - t_a) of both poseAt(),
  /// with its covariance J Sigma J^T from their joint covariance (correlated through the map).
  /// @return poseAt()'s errors for either; kInvalidId for a robot and itself
  Result<RelativePosition<Scalar>> whereIs(const std::string& robot, const std::string& other, double time) const;

  /// @brief The unknown landmarks mapped so far, by id, with their marginal covariances
  /// (determined false, covariance zero, when the information is singular).
  std::vector<JointLandmark<Scalar>> landmarks() const;

  /// The latest time of anything added [s] (-infinity before anything).
  double now() const { return now_; }
  /// The robots' names, in the order make() was given them.
  std::vector<std::string> robotNames() const {
    std::vector<std::string> names;
    for (const auto& run : robots_) names.push_back(run.name);
    return names;
  }
  /// @brief The time of @p robot's first fix (NaN before it).
  double firstFixTime(const std::string& robot) const {
    const int r = indexOf(robot);
    return r < 0 ? std::numeric_limits<double>::quiet_NaN() : first_fix_[static_cast<std::size_t>(r)];
  }
  /// What the smoother holds now and what it has done so far.
  FixedLagStatistics statistics() const;

 private:
  struct ReducedPrior {  // the prior over the active variables (reducePrior())
    std::uint64_t prior_revision = ~std::uint64_t(0);
    std::vector<int> active, inactive;  ///< scalars of the prior
    Eigen::MatrixXd h, h_repeated, h_ia;
    Eigen::VectorXd b, b_i;
    Eigen::LLT<Eigen::MatrixXd> ii{Eigen::MatrixXd(0, 0)};  // computed, so that a copy reads an initialized info()
  };
  struct Layout {  // each variable's first slot in a state vector: landmarks, biases, then keyframes
    std::map<LandmarkId, int> landmark;
    std::map<std::pair<std::size_t, LandmarkId>, int> bias;
    std::vector<std::vector<int>> keyframe;
    int size = 0;
  };
  struct Linear {  // one whitened factor z + sum_i J_i dv_i over up to 3 variables, Huber weight and loss
    int rows = 0, blocks = 0;
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    Eigen::Matrix3d j[3] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
    int slot[3] = {-1, -1, -1}, dim[3] = {0, 0, 0};
    double weight = 1.0, loss = 0.0;
    void add(int at, int dimension, const Eigen::Matrix3d& jacobian) {
      slot[blocks] = at;
      dim[blocks] = dimension;
      j[blocks++] = jacobian;
    }
  };
  struct PredictedState {
    Pose2d pose;
    Eigen::Matrix3d covariance;
    Eigen::Matrix3d sensitivity;  ///< d pose / d keyframe
    int slot = -1;                ///< the keyframe's slot in the covariance layout
  };

  FixedLagSmoother() = default;

  int indexOf(const std::string& name) const {
    for (std::size_t r = 0; r < robots_.size(); ++r) {
      if (robots_[r].name == name) return static_cast<int>(r);
    }
    return -1;
  }

  /// kTooOld before now - lag, or before a robot's window whose older keyframes are marginalized.
  Status checkTime(std::size_t r, double time) const {
    if (time < now_ - options_.lag) return Error::kTooOld;
    const auto& run = robots_[r];
    if (run.marginalized && !run.window.empty() && time < run.window.front().time) return Error::kTooOld;
    return {};
  }

  double tau() const { return options_.trajectory.error_correlation_time; }

  /// now = the latest time added, but a frame or sighting stamped past every robot's odometry by
  /// more than odometry_patience moves it only that far (a clock error must not marginalize the window).
  void advanceNow(double time) {
    const double bound = std::isfinite(odometry_now_) ? odometry_now_ + options_.odometry_patience : time;
    now_ = std::max(now_, std::min(time, bound));
  }

  // ---- Keyframes -------------------------------------------------------------------------------

  /// Processes the frames and sightings the odometry now reaches (or waited for too long).
  /// @return whether a keyframe with measurements was added
  bool processPending();

  /// The window keyframe of robot @p r at @p time, made when needed (inserted between two, or
  /// advanced to by odometry); its serial, 0 when the robot is not tracked there.
  std::uint64_t keyframeFor(std::size_t r, double time);

  /// A keyframe at @p time between two window keyframes tied by odometry: the odometry factor
  /// between them split in two. @return its serial, 0 when not possible
  std::uint64_t insert(std::size_t r, double time);

  bool setOdometry(detail::LagKeyframe& keyframe, const Odometry<double>& odometry) const;

  /// Keyframes from the newest to @p time by odometry (fills evenly keyframe_interval apart, as the
  /// batch), the last with @p frame's observations, initialized by prediction and gated updates.
  bool advance(std::size_t r, double time, const ObservationFrame<double>* frame);

  /// @p frame's observations join @p keyframe: new landmarks placed, repeats series extended; with
  /// @p initialize the known ones update the forward pass (gated), and a fix that disagrees with it
  /// re-anchors the keyframe's initial value, as solveTrajectories() does.
  void attachFrame(std::size_t r, detail::LagKeyframe& keyframe, const ObservationFrame<double>& frame, bool initialize);

  /// A robot's sighting biases for landmark @p id, at 0 with their prior N(0, diag(sigma_r^2,
  /// sigma_b^2)) added to the prior once (a linear factor: exact at any linearization point).
  void addBias(std::size_t r, LandmarkId id) {
    biases_[{r, id}] = Vector2<double>::Zero();
    addPriorVariable({detail::LagVariable::kBias, r, static_cast<std::uint64_t>(id)}, Eigen::Vector2d::Zero(), bias_sigma_);
  }

  /// A 2-vector variable @p v with the prior N(@p mean, diag(@p sigma)^2) in the prior (x0 = mean).
  void addPriorVariable(const detail::LagVariable& v, const Eigen::Vector2d& mean, const Eigen::Vector2d& sigma);

  /// frameFix() at the recent frame at @p time.
  Result<PoseEstimate<double>> fixAt(std::size_t r, double time) const;

  /// One frame whose time the odometry reaches (or never will): a keyframe in the window, the
  /// continuation of the robot's track, or its (new) first fix. @return whether it was used
  bool processFrame(std::size_t r, const ObservationFrame<double>& frame);

  // ---- Factors ---------------------------------------------------------------------------------

  /// The state vector's layout: every landmark and keyframe, the biases the window's factors use
  /// (all with @p all_biases: the others appear in the prior only, reducePrior() eliminates them).
  Layout layout(bool all_biases = false) const;

  Eigen::VectorXd gather(const Layout& l) const;

  void scatter(const Layout& l, const Eigen::VectorXd& x);

  static detail::LagVariable landmarkVariable(LandmarkId id) { return {detail::LagVariable::kLandmark, 0, static_cast<std::uint64_t>(id)}; }

  /// The slot of @p v in @p l, -1 when it left the window.
  int slotOf(const Layout& l, const detail::LagVariable& v) const;

  int slotOfSerial(const Layout& l, std::size_t r, std::uint64_t serial) const {
    return slotOf(l, {detail::LagVariable::kKeyframe, r, serial});
  }

  static Pose2d poseOf(const Eigen::VectorXd& x, int slot) { return {x(slot), x(slot + 1), x(slot + 2)}; }

  /// A point factor (solveTrajectories()'s): pose at @p a sees the point variable at @p point
  /// (-1: the fixed @p p) at p_robot, with the sighting biases at @p bias (-1: none):
  /// e = R^T (p - t) - l + [u, |l| u_perp] (b_r, b_b); @p repeats scale its range and bearing variances.
  Linear pointFactor(const Eigen::VectorXd& x, int a, int point, int point_dim, const Vector2<double>& p, const Eigen::Matrix2d& cov_map,
                     const Vector2<double>& p_robot, const Eigen::Matrix2d& cov_robot, int bias, const Eigen::Vector2d& repeats) const;

  /// The odometry factor between keyframes (odometryResidual(), whitened by the increment's covariance).
  Linear odometryFactor(const Eigen::VectorXd& x, int previous, int current, const detail::LagKeyframe& keyframe, bool repeated) const;

  /// The repeats (range, bearing) of robot @p r's observation of @p id at @p time.
  Eigen::Vector2d observationRepeats(std::size_t r, LandmarkId id, double time) const;

  /// Visits every window factor (when @p only is given, those touching a keyframe it marks) at @p x.
  template <typename Visit>
  void forEachFactor(const Layout& l, const Eigen::VectorXd& x, bool repeated, const std::vector<char>* only, Visit&& visit) const;

  /// H += w J^T J, g += w J^T z over the factor's blocks (both triangles).
  static void accumulate(const Linear& f, Eigen::MatrixXd& h, Eigen::VectorXd& g, std::vector<char>* touched);

  /// The prior's slots in @p l and its deviation d = x - x0 (headings wrapped).
  std::vector<int> priorSlots(const Layout& l) const;

  /// Whether each scalar of the prior is a heading (wrapped in deviations).
  std::vector<char> priorHeadings() const;

  /// The prior with the variables @p l leaves out (biases no window factor uses) eliminated:
  /// H~ = H_AA - H_AI H_II^-1 H_IA, b~ = b_A - H_AI H_II^-1 b_I, exact since they appear nowhere
  /// else; cached until the prior or the split changes.
  const ReducedPrior& reducePrior(const Layout& l) const;

  /// d = x - x0 over the active prior scalars of @p p (headings wrapped).
  Eigen::VectorXd priorDeviation(const ReducedPrior& p, const std::vector<int>& slots, const Eigen::VectorXd& x) const;

  /// The eliminated biases at their optimum given the others: d_I = -H_II^-1 (b_I + H_IA d_A).
  void updateInactive(const Layout& l, const Eigen::VectorXd& x);

  /// The cost, and with @p h the normal equations H, g (cost = sum rho(|z|^2) + d^T H_p d + 2 b_p^T d).
  double assemble(const Layout& l, const Eigen::VectorXd& x, Eigen::MatrixXd* h, Eigen::VectorXd* g, bool repeated) const;

  /// Warm-started Levenberg-Marquardt steps over the window and the landmarks.
  void optimize();

  // ---- Marginalization -------------------------------------------------------------------------

  void marginalizeIfDue() {
    const double cutoff = now_ - options_.lag;
    bool due = false;
    for (const auto& run : robots_) due = due || (run.window.size() >= 2 && run.window.front().time < cutoff - options_.marginalization_step);
    if (due) marginalize(cutoff);
  }

  /// Every keyframe older than @p cutoff but each robot's newest into the prior: the factors
  /// touching them linearized at x0 where a variable has one (else at its estimate, which becomes
  /// its x0), the prior added, the keyframes eliminated by the Schur complement, the factors dropped.
  void marginalize(double cutoff);

  /// Moore-Penrose inverse of a symmetric positive semi-definite matrix (eigenvalues below
  /// n eps lambda_max taken as zero: a direction no factor determines adds no information).
  static Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& m);

  // ---- Covariances -----------------------------------------------------------------------------

  /// Factors the information with the repeats counted, once per revision. @return success
  bool factorCovariance() const;

  Eigen::MatrixXd marginal(int slot, int dim) const;

  Result<Eigen::Matrix3d> crossCovariance(int slot_a, int slot_b) const {
    if (!factorCovariance()) return Error::kDegenerateGeometry;
    Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(covariance_cache_.layout.size, 3);
    for (int i = 0; i < 3; ++i) unit(slot_b + i, i) = 1.0;
    return Eigen::Matrix3d(covariance_cache_.llt.solve(unit).middleRows(slot_a, 3));
  }

  Result<PredictedState> predictedState(std::size_t r, double time) const;

  struct CovarianceCache {
    std::uint64_t revision = ~std::uint64_t(0);
    Layout layout;
    Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(0, 0)};
    bool ok = false;
  };

  FixedLagOptions<Scalar> options_;
  MapCentre<double> centre_;
  KnownLandmarks<double> known_;
  RobustOptions<double> fix_options_;
  double gate_ = 0.0, reset_gate_ = 0.0;
  Eigen::Vector3d repeats_sqrt_ = Eigen::Vector3d::Ones();
  bool with_biases_ = false;
  Eigen::Vector2d bias_sigma_ = Eigen::Vector2d::Ones();
  std::map<std::pair<std::size_t, LandmarkId>, Vector2<double>> biases_;
  std::map<std::pair<std::size_t, LandmarkId>, double> bias_seen_;  ///< the last frame time of each pair [s]
  std::vector<detail::LagRobot> robots_;
  std::vector<double> first_fix_;
  std::map<LandmarkId, Vector2<double>> landmarks_;
  std::vector<detail::LagSighting> sightings_, pending_sightings_;
  std::map<std::pair<std::size_t, LandmarkId>, detail::RepeatSeries> series_;
  std::map<std::size_t, detail::RepeatSeries> common_series_;
  std::map<std::pair<std::size_t, std::size_t>, detail::RepeatSeries> sighting_series_;
  // The prior: d^T H d + 2 b^T d over prior_variables_, d = x - x0; H with the repeats for covariances.
  std::vector<detail::LagVariable> prior_variables_;
  Eigen::VectorXd prior_x0_, prior_b_;
  Eigen::MatrixXd prior_h_, prior_h_repeated_;
  double now_ = -std::numeric_limits<double>::infinity();
  double odometry_now_ = -std::numeric_limits<double>::infinity();  ///< the latest odometry end of any robot
  std::uint64_t serial_ = 0, revision_ = 0;
  FixedLagStatistics statistics_;
  std::uint64_t prior_revision_ = 0;
  mutable ReducedPrior reduced_;
  mutable CovarianceCache covariance_cache_;
};

template <typename Scalar>
auto FixedLagSmoother<Scalar>::make(const KnownLandmarks<Scalar>& known, const std::vector<std::string>& robots,
                                    const FixedLagOptions<Scalar>& options) -> Result<FixedLagSmoother> {
  if (robots.empty()) return Error::kEmptyInput;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (robots[i] == robots[j]) return Error::kDuplicateId;
    }
  }
  const TrajectoryOptions<Scalar>& t = options.trajectory;
  for (const double positive : {options.lag, options.marginalization_step, options.odometry_patience, t.keyframe_interval}) {
    if (!std::isfinite(positive)) return Error::kNonFiniteInput;
    if (!(positive > 0.0)) return Error::kTimeOrder;
  }
  if (!std::isfinite(t.error_correlation_time) || !std::isfinite(options.max_extrapolation) ||
      !t.odometry_repeats.allFinite() || !std::isfinite(double(t.common_bearing_correlation))) {
    return Error::kNonFiniteInput;
  }
  if (std::isnan(options.bias_memory)) return Error::kNonFiniteInput;  // infinity: every pair kept
  if (t.error_correlation_time < 0.0 || options.max_extrapolation < 0.0 || !(options.bias_memory > 0.0)) return Error::kTimeOrder;
  if (!std::isfinite(t.fix_window) || !std::isfinite(t.initialization_gate_probability) || !std::isfinite(options.relative_cost_tolerance)) {
    return Error::kNonFiniteInput;
  }
  if (!(t.fix_window >= 0.0)) return Error::kTimeOrder;
  // Huber scales: positive, infinity turns the loss off.
  if (!(t.huber_scale > Scalar(0)) || !(t.odometry_huber_scale > Scalar(0)) || !(t.initialization_gate_probability > 0.0) ||
      !(t.initialization_gate_probability < 1.0) || !(options.relative_cost_tolerance >= 0.0)) {
    return Error::kInvalidWeight;
  }
  if (!(t.odometry_repeats.minCoeff() > Scalar(0)) || !(t.common_bearing_correlation >= Scalar(0)) ||
      !(t.common_bearing_correlation <= Scalar(1)) || options.iterations < 1) {
    return Error::kInvalidWeight;
  }
  FixedLagSmoother smoother;
  smoother.options_ = options;
  smoother.first_fix_.assign(robots.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<Vector2<double>> points;
  for (const auto& landmark : known.all()) points.push_back(landmark.p_map.template cast<double>());
  smoother.centre_ = MapCentre<double>::centroidOf(points);
  for (const auto& landmark : known.all()) {
    (void)smoother.known_.add(landmark.id, smoother.centre_.toLocal(landmark.p_map.template cast<double>()),
                              landmark.covariance.template cast<double>());
  }
  for (const auto& name : robots) {
    detail::LagRobot robot;
    robot.name = name;
    smoother.robots_.push_back(std::move(robot));
  }
  smoother.fix_options_.gate_probability = double(t.fix.gate_probability);
  smoother.fix_options_.max_exhaustive_pairs = t.fix.max_exhaustive_pairs;
  smoother.fix_options_.sampled_pairs = t.fix.sampled_pairs;
  smoother.fix_options_.confidence = t.fix.confidence;
  smoother.fix_options_.seed = t.fix.seed;
  smoother.fix_options_.min_consensus = t.fix.min_consensus;
  smoother.gate_ = -2.0 * std::log(1.0 - t.initialization_gate_probability);
  smoother.reset_gate_ = chiSquareQuantile(3, t.initialization_gate_probability);
  smoother.repeats_sqrt_ = t.odometry_repeats.template cast<double>().cwiseSqrt();
  smoother.with_biases_ = t.range_bias_sigma > Scalar(0) || t.bearing_bias_sigma > Scalar(0);
  smoother.bias_sigma_ = Eigen::Vector2d(std::max(double(t.range_bias_sigma), 1e-6), std::max(double(t.bearing_bias_sigma), 1e-6));
  return smoother;
}

template <typename Scalar>
Status FixedLagSmoother<Scalar>::addOdometry(const std::string& robot, const Odometry<Scalar>& increment) {
  const int r = indexOf(robot);
  if (r < 0) return Error::kUnknownRobot;
  const Odometry<double> wide{increment.t_begin, increment.t_end, increment.delta.template cast<double>(),
                              increment.covariance.template cast<double>()};
  if (std::isfinite(wide.t_end) && wide.t_end < now_ - options_.lag) return Error::kTooOld;
  detail::LagRobot& run = robots_[static_cast<std::size_t>(r)];
  if (const Status appended = run.odometry.append(wide); !appended) return appended;
  run.latest = std::max(run.latest, wide.t_end);
  odometry_now_ = std::max(odometry_now_, wide.t_end);
  advanceNow(wide.t_end);
  const bool changed = processPending();
  // Keyframes every keyframe_interval while only odometry comes: each one's optimum is its
  // prediction (a new variable with one factor), so no solve.
  if (run.tracking && !run.window.empty()) {
    while (run.odometry.endTime() - run.window.back().time >= double(options_.trajectory.keyframe_interval)) {
      if (!advance(static_cast<std::size_t>(r), run.window.back().time + double(options_.trajectory.keyframe_interval), nullptr)) break;
    }
  }
  if (changed) optimize();
  marginalizeIfDue();
  return {};
}

template <typename Scalar>
Status FixedLagSmoother<Scalar>::addFrame(const std::string& robot, const ObservationFrame<Scalar>& frame) {
  const int r = indexOf(robot);
  if (r < 0) return Error::kUnknownRobot;
  if (!std::isfinite(frame.time)) return Error::kNonFiniteInput;
  if (const Status valid = checkObservationList(frame.observations); !valid) return valid;
  if (const Status fresh = checkTime(static_cast<std::size_t>(r), frame.time); !fresh) return fresh;
  detail::LagRobot& run = robots_[static_cast<std::size_t>(r)];
  const auto same_time = [&](const auto& f) { return f.time == frame.time; };
  if (std::any_of(run.recent.begin(), run.recent.end(), same_time) || std::any_of(run.pending.begin(), run.pending.end(), same_time)) {
    return Error::kTimeOrder;
  }
  ObservationFrame<double> wide{frame.time, {}};
  for (const auto& observation : frame.observations) wide.observations.push_back(observation.template cast<double>());
  run.latest = std::max(run.latest, frame.time);
  advanceNow(frame.time);
  const auto at = std::upper_bound(run.pending.begin(), run.pending.end(), frame.time,
                                   [](double t, const ObservationFrame<double>& f) { return t < f.time; });
  run.pending.insert(at, std::move(wide));
  if (processPending()) optimize();
  marginalizeIfDue();
  return {};
}

template <typename Scalar>
Status FixedLagSmoother<Scalar>::addSighting(const std::string& observer, const std::string& target, double time,
                                             const Vector2<Scalar>& p_robot, const Matrix2<Scalar>& covariance) {
  const int a = indexOf(observer), b = indexOf(target);
  if (a < 0 || b < 0) return Error::kUnknownRobot;
  if (a == b) return Error::kInvalidId;
  if (!std::isfinite(time) || !p_robot.allFinite()) return Error::kNonFiniteInput;
  if (const Status valid = checkCovariance(covariance); !valid) return valid;
  for (const int r : {a, b}) {
    if (const Status fresh = checkTime(static_cast<std::size_t>(r), time); !fresh) return fresh;
  }
  detail::LagSighting sighting;
  sighting.time = time;
  sighting.observer = static_cast<std::size_t>(a);
  sighting.target = static_cast<std::size_t>(b);
  sighting.p_robot = p_robot.template cast<double>();
  sighting.covariance = covariance.template cast<double>();
  for (const std::size_t r : {sighting.observer, sighting.target}) robots_[r].latest = std::max(robots_[r].latest, time);
  advanceNow(time);
  pending_sightings_.push_back(sighting);
  if (processPending()) optimize();
  marginalizeIfDue();
  return {};
}

template <typename Scalar>
Result<TimedPose<Scalar>> FixedLagSmoother<Scalar>::poseAt(const std::string& robot, double time) const {
  const int r = indexOf(robot);
  if (r < 0) return Error::kUnknownRobot;
  if (!std::isfinite(time)) return Error::kNonFiniteInput;
  const auto state = predictedState(static_cast<std::size_t>(r), time);
  if (!state) return state.error();
  TimedPose<Scalar> pose;
  pose.time = time;
  pose.T_map_robot = centre_.toMap(state->pose).template cast<Scalar>();
  pose.covariance = state->covariance.template cast<Scalar>();
  return pose;
}

template <typename Scalar>
Result<TimedPose<Scalar>> FixedLagSmoother<Scalar>::currentPose(const std::string& robot) const {
  const int r = indexOf(robot);
  if (r < 0) return Error::kUnknownRobot;
  const auto& run = robots_[static_cast<std::size_t>(r)];
  if (run.window.empty()) return Error::kRobotNotLocalized;
  double time = run.window.back().time;
  if (!run.odometry.empty()) time = std::max(time, run.odometry.endTime());
  return poseAt(robot, time);
}

template <typename Scalar>
Result<RelativePosition<Scalar>> FixedLagSmoother<Scalar>::whereIs(const std::string& robot, const std::string& other, double time) const {
  const int a = indexOf(robot), b = indexOf(other);
  if (a < 0 || b < 0) return Error::kUnknownRobot;
  if (a == b) return Error::kInvalidId;
  if (!std::isfinite(time)) return Error::kNonFiniteInput;
  const auto state_a = predictedState(static_cast<std::size_t>(a), time);
  if (!state_a) return state_a.error();
  const auto state_b = predictedState(static_cast<std::size_t>(b), time);
  if (!state_b) return state_b.error();
  const auto cross = crossCovariance(state_a->slot, state_b->slot);
  if (!cross) return cross.error();
  const Eigen::Matrix3d c_ab = state_a->sensitivity * *cross * state_b->sensitivity.transpose();
  const Pose2d& pa = state_a->pose;
  const Vector2<double> offset = state_b->pose.translation() - pa.translation();
  const double c = std::cos(pa.heading), s = std::sin(pa.heading);
  Eigen::Matrix2d rt;  // R_a^T
  rt << c, s, -s, c;
  Eigen::Matrix<double, 2, 6> j = Eigen::Matrix<double, 2, 6>::Zero();
  j.block<2, 2>(0, 0) = -rt;
  j.col(2) = Vector2<double>(-s * offset.x() + c * offset.y(), -c * offset.x() - s * offset.y());
  j.block<2, 2>(0, 3) = rt;
  Eigen::Matrix<double, 6, 6> joint;
  joint << state_a->covariance, c_ab, c_ab.transpose(), state_b->covariance;
  RelativePosition<double> relative = relativePosition(pa, state_b->pose.translation());
  relative.covariance = j * joint * j.transpose();
  RelativePosition<Scalar> out;
  out.p_robot = relative.p_robot.template cast<Scalar>();
  out.distance = Scalar(relative.distance);
  out.bearing = Scalar(relative.bearing);
  out.map_offset = relative.map_offset.template cast<Scalar>();
  out.covariance = relative.covariance.template cast<Scalar>();
  return out;
}

template <typename Scalar>
std::vector<JointLandmark<Scalar>> FixedLagSmoother<Scalar>::landmarks() const {
  std::vector<JointLandmark<Scalar>> out;
  const bool factored = factorCovariance();
  for (const auto& entry : landmarks_) {
    JointLandmark<Scalar> landmark;
    landmark.id = entry.first;
    landmark.p_map = centre_.toMap(entry.second).template cast<Scalar>();
    landmark.component = 0;
    if (factored) {
      const int slot = covariance_cache_.layout.landmark.at(entry.first);
      landmark.covariance = marginal(slot, 2).template cast<Scalar>();
      landmark.determined = true;
    }
    out.push_back(landmark);
  }
  return out;
}

template <typename Scalar>
FixedLagStatistics FixedLagSmoother<Scalar>::statistics() const {
  FixedLagStatistics s = statistics_;
  s.window_keyframes = 0;
  s.odometry_held = 0;
  s.pending = pending_sightings_.size();
  for (const auto& run : robots_) {
    s.window_keyframes += run.window.size();
    s.odometry_held += run.odometry.increments().size();
    s.pending += run.pending.size();
  }
  s.prior_variables = static_cast<std::size_t>(prior_b_.size());
  s.landmarks = landmarks_.size();
  const auto frame_bytes = [](const ObservationFrame<double>& f) { return sizeof(f) + f.observations.size() * sizeof(Observation<double>); };
  for (const auto& run : robots_) {
    s.bytes += run.odometry.increments().size() * sizeof(Odometry<double>);
    for (const auto& k : run.window) s.bytes += sizeof(k) + k.observations.size() * sizeof(Observation<double>);
    for (const auto& f : run.recent) s.bytes += frame_bytes(f);
    for (const auto& f : run.pending) s.bytes += frame_bytes(f);
  }
  s.bytes += (sightings_.size() + pending_sightings_.size()) * sizeof(detail::LagSighting);
  s.bytes += 2 * s.prior_variables * s.prior_variables * sizeof(double) + 2 * s.prior_variables * sizeof(double);
  std::size_t series = 0;
  for (const auto& e : series_) series += e.second.entries.size();
  for (const auto& e : common_series_) series += e.second.entries.size();
  for (const auto& e : sighting_series_) series += e.second.entries.size();
  s.bytes += series * sizeof(std::pair<double, double>) + (landmarks_.size() + biases_.size()) * sizeof(Vector2<double>);
  return s;
}

template <typename Scalar>
bool FixedLagSmoother<Scalar>::processPending() {
  bool changed = false;
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    auto& run = robots_[r];
    std::size_t done = 0;
    for (; done < run.pending.size(); ++done) {
      const double t = run.pending[done].time;
      const bool reached = !run.odometry.empty() && run.odometry.endTime() >= t;
      if (!reached && run.latest - t <= options_.odometry_patience) break;
      changed = processFrame(r, run.pending[done]) || changed;
    }
    run.pending.erase(run.pending.begin(), run.pending.begin() + static_cast<std::ptrdiff_t>(done));
  }
  std::vector<detail::LagSighting> waiting;
  for (auto& s : pending_sightings_) {
    bool reached = true, waited = true;
    for (const std::size_t r : {s.observer, s.target}) {
      const auto& run = robots_[r];
      reached = reached && !run.odometry.empty() && run.odometry.endTime() >= s.time;
      waited = waited && run.latest - s.time > options_.odometry_patience;
    }
    if (!reached && !waited) {
      waiting.push_back(s);
      continue;
    }
    const auto a = keyframeFor(s.observer, s.time), b = keyframeFor(s.target, s.time);
    if (a == 0 || b == 0) {
      ++statistics_.sightings_unused;
      continue;
    }
    s.observer_serial = a;
    s.target_serial = b;
    if (tau() > 0.0) sighting_series_[{s.observer, s.target}].insert(s.time, tau());
    sightings_.push_back(s);
    ++statistics_.sightings_used;
    changed = true;
  }
  pending_sightings_ = std::move(waiting);
  return changed;
}

template <typename Scalar>
std::uint64_t FixedLagSmoother<Scalar>::keyframeFor(std::size_t r, double time) {
  auto& run = robots_[r];
  if (run.window.empty()) return 0;
  for (const auto& k : run.window) {
    if (k.time == time) return k.serial;
  }
  if (time > run.window.back().time) {
    if (!run.tracking || !run.odometry.covers(run.window.back().time, time)) return 0;
    return advance(r, time, nullptr) ? run.window.back().serial : 0;
  }
  return insert(r, time);
}

template <typename Scalar>
std::uint64_t FixedLagSmoother<Scalar>::insert(std::size_t r, double time) {
  auto& run = robots_[r];
  const auto after = std::upper_bound(run.window.begin(), run.window.end(), time,
                                      [](double t, const detail::LagKeyframe& k) { return t < k.time; });
  if (after == run.window.begin() || after == run.window.end() || !after->odometry_factor) return 0;
  const auto before = std::prev(after);
  const auto first = run.odometry.between(before->time, time), second = run.odometry.between(time, after->time);
  if (!first || !second) return 0;
  detail::LagKeyframe keyframe;
  keyframe.serial = ++serial_;
  keyframe.time = time;
  keyframe.pose = before->pose;
  keyframe.forward_covariance = before->forward_covariance;
  detail::predictWith(keyframe.pose, keyframe.forward_covariance, *first);
  if (!setOdometry(keyframe, *first)) return 0;
  detail::LagKeyframe next = *after;
  if (!setOdometry(next, *second)) return 0;
  *after = next;
  const std::uint64_t serial = keyframe.serial;
  run.window.insert(after, std::move(keyframe));
  ++revision_;
  return serial;
}

template <typename Scalar>
bool FixedLagSmoother<Scalar>::setOdometry(detail::LagKeyframe& keyframe, const Odometry<double>& odometry) const {
  keyframe.odometry = odometry;
  keyframe.root = detail::informationSqrt3(odometry.covariance);
  keyframe.repeated_root =
      detail::informationSqrt3(repeats_sqrt_.asDiagonal() * odometry.covariance * repeats_sqrt_.asDiagonal());
  keyframe.odometry_factor = !keyframe.root.isZero(0.0) && !keyframe.repeated_root.isZero(0.0);
  return keyframe.odometry_factor;
}

template <typename Scalar>
bool FixedLagSmoother<Scalar>::advance(std::size_t r, double time, const ObservationFrame<double>* frame) {
  auto& run = robots_[r];
  ++revision_;  // also when a later piece fails after earlier ones were pushed
  const double last = run.window.back().time;
  const int fill = static_cast<int>(std::ceil((time - last) / double(options_.trajectory.keyframe_interval) - 1e-9)) - 1;
  for (int f = 1; f <= fill + 1; ++f) {
    const detail::LagKeyframe& previous = run.window.back();
    detail::LagKeyframe keyframe;
    keyframe.serial = ++serial_;
    keyframe.time = f <= fill ? last + (time - last) * f / (fill + 1) : time;
    const auto odometry = run.odometry.between(previous.time, keyframe.time);
    if (!odometry || !setOdometry(keyframe, *odometry)) {
      run.tracking = false;
      return false;
    }
    keyframe.pose = previous.pose;
    keyframe.forward_covariance = previous.forward_covariance;
    detail::predictWith(keyframe.pose, keyframe.forward_covariance, keyframe.odometry);
    if (f == fill + 1 && frame != nullptr) attachFrame(r, keyframe, *frame, true);
    run.window.push_back(std::move(keyframe));
  }
  ++revision_;
  return true;
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::attachFrame(std::size_t r, detail::LagKeyframe& keyframe, const ObservationFrame<double>& frame,
                                           bool initialize) {
  keyframe.frame = true;
  keyframe.observations = frame.observations;
  ++statistics_.frames_used;
  if (initialize) {
    int rejected = 0;
    for (const auto& observation : frame.observations) {
      if (const auto* landmark = known_.find(observation.id)) {
        rejected += detail::updateWithPoint(keyframe.pose, keyframe.forward_covariance, landmark->p_map, landmark->covariance,
                                            observation, gate_) ? 0 : 1;
      }
    }
    if (rejected > 0) {
      if (const auto fix = fixAt(r, frame.time)) {
        const Eigen::Vector3d difference(fix->T_map_robot.x - keyframe.pose.x, fix->T_map_robot.y - keyframe.pose.y,
                                         wrapAngle(fix->T_map_robot.heading - keyframe.pose.heading));
        if (difference.dot((fix->cov_pose + keyframe.forward_covariance).ldlt().solve(difference)) > reset_gate_) {
          keyframe.pose = fix->T_map_robot;
          keyframe.forward_covariance = fix->cov_pose;
        }
      }
    }
  }
  for (const auto& observation : frame.observations) {
    if (!known_.contains(observation.id) && landmarks_.count(observation.id) == 0) {
      landmarks_[observation.id] = keyframe.pose * observation.p_robot;
    }
    if (with_biases_) {
      if (biases_.count({r, observation.id}) == 0) addBias(r, observation.id);
      const auto seen = bias_seen_.try_emplace({r, observation.id}, frame.time);
      seen.first->second = std::max(seen.first->second, frame.time);
    }
    if (tau() > 0.0) {
      series_[{r, observation.id}].insert(frame.time, tau());
      if (options_.trajectory.common_bearing_correlation > Scalar(0)) common_series_[r].insert(frame.time, tau());
    }
  }
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::addPriorVariable(const detail::LagVariable& v, const Eigen::Vector2d& mean, const Eigen::Vector2d& sigma) {
  prior_variables_.push_back(v);
  const Eigen::Index n = prior_b_.size();
  const auto grow = [n](Eigen::MatrixXd& h, const Eigen::Vector2d& information) {
    h.conservativeResize(n + 2, n + 2);
    h.rightCols<2>().setZero();
    h.bottomRows<2>().setZero();
    h.bottomRightCorner<2, 2>() = information.asDiagonal();
  };
  const Eigen::Vector2d information = sigma.cwiseProduct(sigma).cwiseInverse();
  grow(prior_h_, information);
  grow(prior_h_repeated_, information);
  prior_b_.conservativeResize(n + 2);
  prior_b_.tail<2>().setZero();
  prior_x0_.conservativeResize(n + 2);
  prior_x0_.tail<2>() = mean;
  ++prior_revision_;
}

template <typename Scalar>
Result<PoseEstimate<double>> FixedLagSmoother<Scalar>::fixAt(std::size_t r, double time) const {
  const auto& run = robots_[r];
  const std::vector<ObservationFrame<double>> frames(run.recent.begin(), run.recent.end());
  std::size_t k = 0;
  while (k < frames.size() && frames[k].time != time) ++k;
  if (k == frames.size()) return Error::kTooFewLandmarks;
  return detail::frameFix(known_, frames, k, run.odometry, options_.trajectory.fix_window, fix_options_);
}

template <typename Scalar>
bool FixedLagSmoother<Scalar>::processFrame(std::size_t r, const ObservationFrame<double>& frame) {
  auto& run = robots_[r];
  const auto at = std::upper_bound(run.recent.begin(), run.recent.end(), frame.time,
                                   [](double t, const ObservationFrame<double>& f) { return t < f.time; });
  run.recent.insert(at, frame);
  while (!run.recent.empty() && run.recent.back().time - run.recent.front().time > options_.trajectory.fix_window) run.recent.pop_front();
  if (!run.window.empty() && frame.time <= run.window.back().time) {
    for (auto& k : run.window) {
      if (k.time == frame.time && !k.frame) {
        attachFrame(r, k, frame, false);
        ++revision_;
        return true;
      }
    }
    if (frame.time > run.window.front().time && insert(r, frame.time) != 0) {
      for (auto& k : run.window) {
        if (k.time == frame.time) attachFrame(r, k, frame, false);
      }
      return true;
    }
    ++statistics_.frames_unused;
    return false;
  }
  if (run.tracking && !run.window.empty() && run.odometry.covers(run.window.back().time, frame.time)) {
    return advance(r, frame.time, &frame);
  }
  run.tracking = false;
  // A new start: a fix from this frame and the recent ones odometry ties to it, all of which
  // become keyframes (so the window holds what fixed it).
  const auto fix = fixAt(r, frame.time);
  if (!fix) {
    ++(std::isnan(first_fix_[r]) ? statistics_.frames_before_fix : statistics_.frames_unused);
    return false;
  }
  if (std::isnan(first_fix_[r])) first_fix_[r] = frame.time;
  std::size_t earliest = static_cast<std::size_t>(
      std::lower_bound(run.recent.begin(), run.recent.end(), frame.time,
                       [](const ObservationFrame<double>& f, double t) { return f.time < t; }) - run.recent.begin());
  while (earliest > 0 && frame.time - run.recent[earliest - 1].time <= options_.trajectory.fix_window &&
         run.odometry.covers(run.recent[earliest - 1].time, frame.time) &&
         (run.window.empty() || run.recent[earliest - 1].time > run.window.back().time)) {
    --earliest;
  }
  while (earliest + 1 < run.recent.size() && run.recent[earliest].time != frame.time &&
         associate(known_, run.recent[earliest].observations).known.empty()) {
    ++earliest;  // begin at a frame that contributed to the fix
  }
  detail::LagKeyframe start;
  start.serial = ++serial_;
  start.time = run.recent[earliest].time;
  start.pose = fix->T_map_robot;
  start.forward_covariance = fix->cov_pose;
  if (start.time < frame.time) {
    const auto motion = run.odometry.between(start.time, frame.time);
    start.pose = fix->T_map_robot * motion->delta.inverse();
  }
  run.marginalized = false;
  const ObservationFrame<double> first = run.recent[earliest];
  attachFrame(r, start, first, false);
  run.window.push_back(std::move(start));
  run.tracking = true;
  for (std::size_t j = earliest + 1; j < run.recent.size(); ++j) {
    const ObservationFrame<double> next = run.recent[j];
    if (!advance(r, next.time, &next)) break;
  }
  ++revision_;
  return true;
}

template <typename Scalar>
auto FixedLagSmoother<Scalar>::layout(bool all_biases) const -> Layout {
  Layout l;
  for (const auto& entry : landmarks_) {
    l.landmark[entry.first] = l.size;
    l.size += 2;
  }
  std::map<std::pair<std::size_t, LandmarkId>, char> used;
  if (!all_biases) {
    for (std::size_t r = 0; r < robots_.size(); ++r) {
      for (const auto& keyframe : robots_[r].window) {
        for (const auto& observation : keyframe.observations) used[{r, observation.id}] = 1;
      }
    }
  }
  for (const auto& entry : biases_) {
    if (!all_biases && used.count(entry.first) == 0) continue;
    l.bias[entry.first] = l.size;
    l.size += 2;
  }
  l.keyframe.resize(robots_.size());
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    for (std::size_t k = 0; k < robots_[r].window.size(); ++k) {
      l.keyframe[r].push_back(l.size);
      l.size += 3;
    }
  }
  return l;
}

template <typename Scalar>
Eigen::VectorXd FixedLagSmoother<Scalar>::gather(const Layout& l) const {
  Eigen::VectorXd x(l.size);
  for (const auto& entry : landmarks_) x.segment<2>(l.landmark.at(entry.first)) = entry.second;
  for (const auto& entry : l.bias) x.segment<2>(entry.second) = biases_.at(entry.first);
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    for (std::size_t k = 0; k < robots_[r].window.size(); ++k) {
      const Pose2d& p = robots_[r].window[k].pose;
      x.segment<3>(l.keyframe[r][k]) << p.x, p.y, p.heading;
    }
  }
  return x;
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::scatter(const Layout& l, const Eigen::VectorXd& x) {
  for (auto& entry : landmarks_) entry.second = x.segment<2>(l.landmark.at(entry.first));
  for (const auto& entry : l.bias) biases_[entry.first] = x.segment<2>(entry.second);
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    for (std::size_t k = 0; k < robots_[r].window.size(); ++k) {
      const int s = l.keyframe[r][k];
      robots_[r].window[k].pose = {x(s), x(s + 1), wrapAngle(x(s + 2))};
    }
  }
}

template <typename Scalar>
int FixedLagSmoother<Scalar>::slotOf(const Layout& l, const detail::LagVariable& v) const {
  if (v.kind == detail::LagVariable::kLandmark) {
    const auto found = l.landmark.find(static_cast<LandmarkId>(v.key));
    return found == l.landmark.end() ? -1 : found->second;
  }
  if (v.kind == detail::LagVariable::kBias) {
    const auto found = l.bias.find({v.robot, static_cast<LandmarkId>(v.key)});
    return found == l.bias.end() ? -1 : found->second;
  }
  const auto& window = robots_[v.robot].window;
  for (std::size_t k = 0; k < window.size(); ++k) {
    if (window[k].serial == v.key) return l.keyframe[v.robot][k];
  }
  return -1;
}

template <typename Scalar>
auto FixedLagSmoother<Scalar>::pointFactor(const Eigen::VectorXd& x, int a, int point, int point_dim, const Vector2<double>& p,
                                           const Eigen::Matrix2d& cov_map, const Vector2<double>& p_robot,
                                           const Eigen::Matrix2d& cov_robot, int bias,
                                           const Eigen::Vector2d& repeats) const -> Linear {
  const Pose2d pose = poseOf(x, a);
  const PointResidual<double> residual = pointResidual(pose, point >= 0 ? Vector2<double>(x.segment<2>(point)) : p, p_robot);
  Eigen::Matrix2d root = informationSqrt(pointResidualCovariance(pose, cov_robot, cov_map));
  Eigen::Matrix2d bias_jacobian = Eigen::Matrix2d::Zero();
  if (bias >= 0) {
    const double range = p_robot.norm();
    const Vector2<double> u = range > 0.0 ? Vector2<double>(p_robot / range) : Vector2<double>(1.0, 0.0);
    bias_jacobian << u.x(), -range * u.y(), u.y(), range * u.x();
  }
  const auto whitened = [&](const Eigen::Matrix2d& by) {
    WhitenedResidual<double> z = whiten(residual, by);
    if (bias >= 0) z.z += by * bias_jacobian * x.segment<2>(bias);
    return z;
  };
  WhitenedResidual<double> z = whitened(root);
  Linear f;
  f.rows = 2;
  const auto [weight, loss] = detail::huber(z.z.squaredNorm(), double(options_.trajectory.huber_scale));
  f.weight = weight;
  f.loss = loss;
  if (repeats != Eigen::Vector2d::Ones()) {
    root = informationSqrt(pointResidualCovariance(pose, detail::repeatedCovariance(cov_robot, p_robot, repeats), cov_map));
    z = whitened(root);
  }
  f.z.template head<2>() = z.z;
  Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
  block.template topRows<2>() = z.d_pose;
  f.add(a, 3, block);
  if (point >= 0) {
    block.setZero();
    block.template topLeftCorner<2, 2>() = z.d_point;
    f.add(point, point_dim, block);
  }
  if (bias >= 0) {
    block.setZero();
    block.template topLeftCorner<2, 2>() = root * bias_jacobian;
    f.add(bias, 2, block);
  }
  return f;
}

template <typename Scalar>
auto FixedLagSmoother<Scalar>::odometryFactor(const Eigen::VectorXd& x, int previous, int current,
                                              const detail::LagKeyframe& keyframe, bool repeated) const -> Linear {
  const OdometryResidual<double> e = odometryResidual(poseOf(x, previous), poseOf(x, current), keyframe.odometry);
  Linear f;
  f.rows = 3;
  const auto [weight, loss] = detail::huber((keyframe.root * e.error).squaredNorm(), double(options_.trajectory.odometry_huber_scale));
  f.weight = weight;
  f.loss = loss;
  const Eigen::Matrix3d& root = repeated ? keyframe.repeated_root : keyframe.root;
  f.z = root * e.error;
  f.add(previous, 3, root * e.J_a);
  f.add(current, 3, root * e.J_b);
  return f;
}

template <typename Scalar>
Eigen::Vector2d FixedLagSmoother<Scalar>::observationRepeats(std::size_t r, LandmarkId id, double time) const {
  if (!(tau() > 0.0)) return Eigen::Vector2d::Ones();
  const auto found = series_.find({r, id});
  const double n = found == series_.end() ? 1.0 : found->second.repeats(time, tau());
  Eigen::Vector2d repeats(n, n);
  const double common = double(options_.trajectory.common_bearing_correlation);
  if (common > 0.0) {
    const auto all = common_series_.find(r);
    if (all != common_series_.end()) repeats(1) += common * (all->second.repeats(time, tau()) - n);
  }
  return repeats;
}

template <typename Scalar>
template <typename Visit>
void FixedLagSmoother<Scalar>::forEachFactor(const Layout& l, const Eigen::VectorXd& x, bool repeated,
                                             const std::vector<char>* only, Visit&& visit) const {
  const auto marked = [&](int slot) { return only == nullptr || (slot >= 0 && (*only)[static_cast<std::size_t>(slot)] != 0); };
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    const auto& window = robots_[r].window;
    for (std::size_t k = 0; k < window.size(); ++k) {
      const auto& keyframe = window[k];
      const int a = l.keyframe[r][k];
      if (marked(a)) {
        for (const auto& observation : keyframe.observations) {
          Eigen::Vector2d repeats = Eigen::Vector2d::Ones();
          if (repeated) repeats = observationRepeats(r, observation.id, keyframe.time);
          const auto bias_slot = l.bias.find({r, observation.id});
          const int bias = bias_slot == l.bias.end() ? -1 : bias_slot->second;
          if (const auto* landmark = known_.find(observation.id)) {
            visit(pointFactor(x, a, -1, 0, landmark->p_map, landmark->covariance, observation.p_robot, observation.covariance, bias, repeats));
          } else {
            visit(pointFactor(x, a, l.landmark.at(observation.id), 2, Vector2<double>::Zero(), Eigen::Matrix2d::Zero(),
                              observation.p_robot, observation.covariance, bias, repeats));
          }
        }
      }
      if (k > 0 && keyframe.odometry_factor && (marked(a) || marked(l.keyframe[r][k - 1]))) {
        visit(odometryFactor(x, l.keyframe[r][k - 1], a, keyframe, repeated));
      }
    }
  }
  for (const auto& s : sightings_) {
    const int a = slotOfSerial(l, s.observer, s.observer_serial), b = slotOfSerial(l, s.target, s.target_serial);
    if (!(marked(a) || marked(b))) continue;
    Eigen::Vector2d repeats = Eigen::Vector2d::Ones();
    if (repeated && tau() > 0.0) {
      const auto found = sighting_series_.find({s.observer, s.target});
      if (found != sighting_series_.end()) repeats.setConstant(found->second.repeats(s.time, tau()));
    }
    visit(pointFactor(x, a, b, 2, Vector2<double>::Zero(), Eigen::Matrix2d::Zero(), s.p_robot, s.covariance, -1, repeats));
  }
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::accumulate(const Linear& f, Eigen::MatrixXd& h, Eigen::VectorXd& g, std::vector<char>* touched) {
  for (int i = 0; i < f.blocks; ++i) {
    const auto ji = f.j[i].topLeftCorner(f.rows, f.dim[i]);
    g.segment(f.slot[i], f.dim[i]).noalias() += f.weight * ji.transpose() * f.z.head(f.rows);
    if (touched != nullptr) std::fill_n(touched->begin() + f.slot[i], f.dim[i], char(1));
    for (int k = 0; k <= i; ++k) {
      const auto jk = f.j[k].topLeftCorner(f.rows, f.dim[k]);
      h.block(f.slot[i], f.slot[k], f.dim[i], f.dim[k]).noalias() += f.weight * ji.transpose() * jk;
      if (k < i) h.block(f.slot[k], f.slot[i], f.dim[k], f.dim[i]) = h.block(f.slot[i], f.slot[k], f.dim[i], f.dim[k]).transpose();
    }
  }
}

template <typename Scalar>
std::vector<int> FixedLagSmoother<Scalar>::priorSlots(const Layout& l) const {
  std::vector<int> slots;
  for (const auto& v : prior_variables_) {
    const int s = slotOf(l, v);
    for (int i = 0; i < v.dimension(); ++i) slots.push_back(s < 0 ? -1 : s + i);
  }
  return slots;
}

template <typename Scalar>
std::vector<char> FixedLagSmoother<Scalar>::priorHeadings() const {
  std::vector<char> headings;
  for (const auto& v : prior_variables_) {
    for (int c = 0; c < v.dimension(); ++c) headings.push_back(v.kind == detail::LagVariable::kKeyframe && c == 2 ? 1 : 0);
  }
  return headings;
}

template <typename Scalar>
auto FixedLagSmoother<Scalar>::reducePrior(const Layout& l) const -> const ReducedPrior& {
  const std::vector<int> slots = priorSlots(l);
  std::vector<int> active, inactive;
  for (std::size_t i = 0; i < slots.size(); ++i) (slots[i] >= 0 ? active : inactive).push_back(static_cast<int>(i));
  ReducedPrior& p = reduced_;
  if (p.prior_revision == prior_revision_ && p.active == active) return p;
  p.prior_revision = prior_revision_;
  p.active = active;
  p.inactive = inactive;
  const auto pick = [](const Eigen::MatrixXd& m, const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = 0; j < cols.size(); ++j) out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m(rows[i], cols[j]);
    }
    return out;
  };
  Eigen::VectorXd b_a(active.size()), b_i(inactive.size());
  for (std::size_t i = 0; i < active.size(); ++i) b_a(static_cast<Eigen::Index>(i)) = prior_b_(active[i]);
  for (std::size_t i = 0; i < inactive.size(); ++i) b_i(static_cast<Eigen::Index>(i)) = prior_b_(inactive[i]);
  p.h = pick(prior_h_, active, active);
  p.h_repeated = pick(prior_h_repeated_, active, active);
  p.b = b_a;
  if (!inactive.empty()) {
    p.h_ia = pick(prior_h_, inactive, active);
    p.ii.compute(pick(prior_h_, inactive, inactive));
    p.b_i = b_i;
    const Eigen::MatrixXd solved = p.ii.solve(p.h_ia);
    p.h -= p.h_ia.transpose() * solved;
    p.b -= solved.transpose() * b_i;
    const Eigen::MatrixXd h_ia_repeated = pick(prior_h_repeated_, inactive, active);
    const Eigen::LLT<Eigen::MatrixXd> ii_repeated(pick(prior_h_repeated_, inactive, inactive));
    p.h_repeated -= h_ia_repeated.transpose() * ii_repeated.solve(h_ia_repeated);
  }
  return p;
}

template <typename Scalar>
Eigen::VectorXd FixedLagSmoother<Scalar>::priorDeviation(const ReducedPrior& p, const std::vector<int>& slots,
                                                         const Eigen::VectorXd& x) const {
  const std::vector<char> headings = priorHeadings();
  Eigen::VectorXd d(p.active.size());
  for (std::size_t i = 0; i < p.active.size(); ++i) {
    const auto k = static_cast<std::size_t>(p.active[i]);
    const double value = x(slots[k]) - prior_x0_(p.active[i]);
    d(static_cast<Eigen::Index>(i)) = headings[k] != 0 ? wrapAngle(value) : value;
  }
  return d;
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::updateInactive(const Layout& l, const Eigen::VectorXd& x) {
  const ReducedPrior& p = reducePrior(l);
  if (p.inactive.empty()) return;
  const Eigen::VectorXd d_i = -p.ii.solve(p.b_i + p.h_ia * priorDeviation(p, priorSlots(l), x));
  std::size_t scalar = 0, i = 0;
  for (const auto& v : prior_variables_) {
    const int dim = v.dimension();
    if (i < p.inactive.size() && p.inactive[i] == static_cast<int>(scalar)) {
      Vector2<double>& bias = biases_.at({v.robot, static_cast<LandmarkId>(v.key)});
      bias = prior_x0_.segment<2>(static_cast<Eigen::Index>(scalar)) + d_i.segment<2>(static_cast<Eigen::Index>(i));
      i += 2;
    }
    scalar += static_cast<std::size_t>(dim);
  }
}

template <typename Scalar>
double FixedLagSmoother<Scalar>::assemble(const Layout& l, const Eigen::VectorXd& x, Eigen::MatrixXd* h, Eigen::VectorXd* g,
                                          bool repeated) const {
  double cost = 0.0;
  if (h != nullptr) {
    h->setZero(l.size, l.size);
    g->setZero(l.size);
  }
  forEachFactor(l, x, repeated, nullptr, [&](const Linear& f) {
    cost += f.loss;
    if (h != nullptr) accumulate(f, *h, *g, nullptr);
  });
  if (prior_b_.size() > 0) {
    const ReducedPrior& p = reducePrior(l);
    const std::vector<int> slots = priorSlots(l);
    const Eigen::VectorXd d = priorDeviation(p, slots, x);
    cost += d.dot(p.h * d) + 2.0 * p.b.dot(d);
    if (h != nullptr) {
      const Eigen::MatrixXd& hp = repeated ? p.h_repeated : p.h;
      const Eigen::VectorXd gp = repeated ? Eigen::VectorXd(hp * d) : Eigen::VectorXd(hp * d + p.b);
      for (std::size_t i = 0; i < p.active.size(); ++i) {
        const int si = slots[static_cast<std::size_t>(p.active[i])];
        (*g)(si) += gp(static_cast<Eigen::Index>(i));
        for (std::size_t j = 0; j < p.active.size(); ++j) {
          (*h)(si, slots[static_cast<std::size_t>(p.active[j])]) += hp(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        }
      }
    }
  }
  return cost;
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::optimize() {
  const Layout l = layout();
  if (l.size == 0) return;
  Eigen::VectorXd x = gather(l);
  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  double cost = assemble(l, x, nullptr, nullptr, false);
  double lambda = 1e-6;
  for (int iteration = 0; iteration < options_.iterations; ++iteration) {
    assemble(l, x, &h, &g, false);
    const Eigen::VectorXd diagonal = h.diagonal().cwiseMax(1e-9);
    bool improved = false;
    double drop = 0.0;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::MatrixXd damped = h;
      damped.diagonal() += lambda * diagonal;
      const Eigen::LLT<Eigen::MatrixXd> llt(damped);
      if (llt.info() == Eigen::Success) {
        const Eigen::VectorXd trial = x - llt.solve(g);
        const double trial_cost = assemble(l, trial, nullptr, nullptr, false);
        if (trial_cost <= cost) {
          drop = (cost - trial_cost) / std::max(cost, 1e-300);
          x = trial;
          cost = trial_cost;
          lambda = std::max(lambda / 10.0, 1e-9);
          improved = true;
          continue;
        }
      }
      lambda *= 10.0;
    }
    if (!improved || drop < options_.relative_cost_tolerance) break;
  }
  scatter(l, x);
  updateInactive(l, x);
  ++revision_;
}

template <typename Scalar>
void FixedLagSmoother<Scalar>::marginalize(double cutoff) {
  const Layout l = layout(true);
  std::vector<char> marked(static_cast<std::size_t>(l.size), 0);
  std::vector<std::vector<char>> leaving(robots_.size());
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    const auto& window = robots_[r].window;
    leaving[r].assign(window.size(), 0);
    for (std::size_t k = 0; k + 1 < window.size() && window[k].time < cutoff; ++k) {
      leaving[r][k] = 1;
      std::fill_n(marked.begin() + l.keyframe[r][k], 3, char(1));
    }
  }
  // The linearization point: x0 for the prior's variables, the estimate for the others.
  Eigen::VectorXd x = gather(l);
  const std::vector<int> slots = priorSlots(l);
  for (std::size_t i = 0; i < slots.size(); ++i) x(slots[i]) = prior_x0_(static_cast<Eigen::Index>(i));
  Eigen::MatrixXd h, h_repeated;
  Eigen::VectorXd g, g_repeated;
  h.setZero(l.size, l.size);
  g.setZero(l.size);
  h_repeated.setZero(l.size, l.size);
  g_repeated.setZero(l.size);
  std::vector<char> touched(static_cast<std::size_t>(l.size), 0);
  forEachFactor(l, x, false, &marked, [&](const Linear& f) { accumulate(f, h, g, &touched); });
  forEachFactor(l, x, true, &marked, [&](const Linear& f) { accumulate(f, h_repeated, g_repeated, nullptr); });
  for (std::size_t i = 0; i < slots.size(); ++i) {
    touched[static_cast<std::size_t>(slots[i])] = 1;
    g(slots[i]) += prior_b_(static_cast<Eigen::Index>(i));
    for (std::size_t j = 0; j < slots.size(); ++j) {
      h(slots[i], slots[j]) += prior_h_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      h_repeated(slots[i], slots[j]) += prior_h_repeated_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
  }
  // Kept: the touched variables that stay, in layout order (landmarks, then keyframes).
  std::vector<int> keep, drop;
  std::vector<detail::LagVariable> kept_variables;
  for (const auto& entry : landmarks_) {
    const int s = l.landmark.at(entry.first);
    if (touched[static_cast<std::size_t>(s)] != 0) {
      kept_variables.push_back(landmarkVariable(entry.first));
      keep.insert(keep.end(), {s, s + 1});
    }
  }
  // Biases no staying keyframe uses, their pair unseen for bias_memory, are marginalized too.
  std::map<std::pair<std::size_t, LandmarkId>, char> used_after;
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    for (std::size_t k = 0; k < robots_[r].window.size(); ++k) {
      if (leaving[r][k] != 0) continue;
      for (const auto& observation : robots_[r].window[k].observations) used_after[{r, observation.id}] = 1;
    }
  }
  std::vector<std::pair<std::size_t, LandmarkId>> retired;
  for (const auto& entry : biases_) {
    const int s = l.bias.at(entry.first);
    if (used_after.count(entry.first) == 0 && bias_seen_.at(entry.first) < now_ - options_.bias_memory) {
      retired.push_back(entry.first);
      drop.insert(drop.end(), {s, s + 1});
    } else if (touched[static_cast<std::size_t>(s)] != 0) {
      kept_variables.push_back({detail::LagVariable::kBias, entry.first.first, static_cast<std::uint64_t>(entry.first.second)});
      keep.insert(keep.end(), {s, s + 1});
    }
  }
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    for (std::size_t k = 0; k < robots_[r].window.size(); ++k) {
      const int s = l.keyframe[r][k];
      if (leaving[r][k] != 0) {
        drop.insert(drop.end(), {s, s + 1, s + 2});
      } else if (touched[static_cast<std::size_t>(s)] != 0) {
        kept_variables.push_back({detail::LagVariable::kKeyframe, r, robots_[r].window[k].serial});
        keep.insert(keep.end(), {s, s + 1, s + 2});
      }
    }
  }
  const auto pick = [](const Eigen::MatrixXd& m, const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = 0; j < cols.size(); ++j) out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m(rows[i], cols[j]);
    }
    return out;
  };
  const auto pick_vector = [](const Eigen::VectorXd& v, const std::vector<int>& rows) {
    Eigen::VectorXd out(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) out(static_cast<Eigen::Index>(i)) = v(rows[i]);
    return out;
  };
  const auto schur = [&](const Eigen::MatrixXd& full, const Eigen::VectorXd& gradient, Eigen::MatrixXd& h_out, Eigen::VectorXd& b_out) {
    const Eigen::MatrixXd h_mm = pick(full, drop, drop), h_rm = pick(full, keep, drop);
    const Eigen::MatrixXd inverse = pseudoInverse(h_mm);
    h_out = pick(full, keep, keep) - h_rm * inverse * h_rm.transpose();
    h_out = (0.5 * (h_out + h_out.transpose())).eval();
    b_out = pick_vector(gradient, keep) - h_rm * inverse * pick_vector(gradient, drop);
  };
  Eigen::VectorXd b_unused;
  schur(h, g, prior_h_, prior_b_);
  schur(h_repeated, g_repeated, prior_h_repeated_, b_unused);
  prior_x0_ = pick_vector(x, keep);
  prior_variables_ = std::move(kept_variables);
  ++prior_revision_;
  for (const auto& pair : retired) {
    biases_.erase(pair);
    bias_seen_.erase(pair);
  }
  statistics_.biases_retired += static_cast<long>(retired.size());
  // The marginalized keyframes and their factors leave the window.
  std::vector<detail::LagSighting> sightings;
  for (const auto& s : sightings_) {
    const int a = slotOfSerial(l, s.observer, s.observer_serial), b = slotOfSerial(l, s.target, s.target_serial);
    if (marked[static_cast<std::size_t>(a)] == 0 && marked[static_cast<std::size_t>(b)] == 0) sightings.push_back(s);
  }
  sightings_ = std::move(sightings);
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    auto& run = robots_[r];
    std::size_t count = 0;
    while (count < leaving[r].size() && leaving[r][count] != 0) ++count;
    if (count == 0) continue;
    run.window.erase(run.window.begin(), run.window.begin() + static_cast<std::ptrdiff_t>(count));
    run.window.front().odometry_factor = false;  // its odometry factor is in the prior now
    run.marginalized = true;
  }
  // Forget what no keyframe in the window can need (and frames too old for a fix).
  for (std::size_t r = 0; r < robots_.size(); ++r) {
    auto& run = robots_[r];
    while (!run.recent.empty() && now_ - run.recent.front().time > options_.trajectory.fix_window) run.recent.pop_front();
    double oldest = run.window.empty() ? now_ : run.window.front().time;
    if (!run.recent.empty()) oldest = std::min(oldest, run.recent.front().time);
    run.odometry.dropBefore(oldest);
    const double front = run.window.empty() ? now_ : run.window.front().time;
    for (auto& entry : series_) {
      if (entry.first.first == r) entry.second.dropBefore(front);
    }
    if (const auto found = common_series_.find(r); found != common_series_.end()) found->second.dropBefore(front);
  }
  for (auto& entry : sighting_series_) {
    const auto& a = robots_[entry.first.first].window;
    const auto& b = robots_[entry.first.second].window;
    entry.second.dropBefore(std::min(a.empty() ? now_ : a.front().time, b.empty() ? now_ : b.front().time));
  }
  ++statistics_.marginalizations;
  ++revision_;
}

template <typename Scalar>
Eigen::MatrixXd FixedLagSmoother<Scalar>::pseudoInverse(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return m;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  const Eigen::VectorXd& values = eigen.eigenvalues();
  const double floor = double(m.rows()) * std::numeric_limits<double>::epsilon() * std::max(values.maxCoeff(), 0.0);
  Eigen::VectorXd inverse(values.size());
  for (Eigen::Index i = 0; i < values.size(); ++i) inverse(i) = values(i) > floor ? 1.0 / values(i) : 0.0;
  return eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
}

template <typename Scalar>
bool FixedLagSmoother<Scalar>::factorCovariance() const {
  if (covariance_cache_.revision == revision_) return covariance_cache_.ok;
  covariance_cache_.revision = revision_;
  covariance_cache_.layout = layout();
  const Layout& l = covariance_cache_.layout;
  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  assemble(l, gather(l), &h, &g, true);
  covariance_cache_.llt.compute(h);
  covariance_cache_.ok = l.size > 0 && covariance_cache_.llt.info() == Eigen::Success;
  return covariance_cache_.ok;
}

template <typename Scalar>
Eigen::MatrixXd FixedLagSmoother<Scalar>::marginal(int slot, int dim) const {
  Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(covariance_cache_.layout.size, dim);
  for (int i = 0; i < dim; ++i) unit(slot + i, i) = 1.0;
  const Eigen::MatrixXd columns = covariance_cache_.llt.solve(unit);
  Eigen::MatrixXd block = columns.middleRows(slot, dim);
  return 0.5 * (block + block.transpose());
}

template <typename Scalar>
auto FixedLagSmoother<Scalar>::predictedState(std::size_t r, double time) const -> Result<PredictedState> {
  const auto& run = robots_[r];
  const auto after = std::upper_bound(run.window.begin(), run.window.end(), time,
                                      [](double t, const detail::LagKeyframe& k) { return t < k.time; });
  if (after == run.window.begin()) return Error::kRobotNotLocalized;
  const auto index = static_cast<std::size_t>(after - run.window.begin()) - 1;
  const detail::LagKeyframe& keyframe = run.window[index];
  if (index + 1 == run.window.size() && !run.tracking && time > keyframe.time) return Error::kRobotNotLocalized;
  if (!factorCovariance()) return Error::kDegenerateGeometry;
  PredictedState state;
  state.slot = covariance_cache_.layout.keyframe[r][index];
  state.pose = keyframe.pose;
  state.covariance = marginal(state.slot, 3);
  state.sensitivity.setIdentity();
  const auto carry = [&](const Odometry<double>& motion) {
    const Vector2<double> turned = state.pose.rotation() * motion.delta.translation();
    Eigen::Matrix3d j = Eigen::Matrix3d::Identity();
    j(0, 2) = -turned.y();
    j(1, 2) = turned.x();
    Odometry<double> repeated = motion;
    repeated.covariance = repeats_sqrt_.asDiagonal() * motion.covariance * repeats_sqrt_.asDiagonal();
    detail::predictWith(state.pose, state.covariance, repeated);
    state.sensitivity = j * state.sensitivity;
  };
  const double end = run.odometry.empty() ? keyframe.time : std::max(keyframe.time, run.odometry.endTime());
  const double reach = std::min(time, end);
  if (reach > keyframe.time) {
    const auto motion = run.odometry.between(keyframe.time, reach);
    if (!motion) return Error::kRobotNotLocalized;
    carry(*motion);
  }
  if (time > reach) {
    if (time - reach > options_.max_extrapolation || run.odometry.empty()) return Error::kRobotNotLocalized;
    const Odometry<double>& last = run.odometry.increments().back();
    Odometry<double> held = leadingFraction(last, (time - reach) / (last.t_end - last.t_begin));
    carry(held);
  }
  return state;
}

/// A measurement of a TrajectoryProblem at the time it becomes available: an odometry increment at
/// its end, a frame or a sighting at its time (at equal times frames, then sightings, then odometry).
struct TrajectoryEvent {
  enum Kind { kFrame, kSighting, kOdometry };
  double time = 0.0;
  Kind kind = kFrame;
  std::size_t robot = 0;  ///< the observer for a sighting
  std::size_t index = 0;  ///< of the frame, sighting or increment
  bool operator<(const TrajectoryEvent& o) const {
    return time != o.time ? time < o.time : kind != o.kind ? kind < o.kind : robot != o.robot ? robot < o.robot : index < o.index;
  }
};

/// @brief Every measurement of @p problem in the order it becomes available (TrajectoryEvent), to
/// replay a recorded run through a FixedLagSmoother.
template <typename Scalar> std::vector<TrajectoryEvent> trajectoryEvents(const TrajectoryProblem<Scalar>& problem) {
  std::vector<TrajectoryEvent> events;
  for (std::size_t r = 0; r < problem.robots.size(); ++r) {
    const auto& increments = problem.robots[r].odometry.increments();
    for (std::size_t i = 0; i < increments.size(); ++i) events.push_back({increments[i].t_end, TrajectoryEvent::kOdometry, r, i});
    const auto& frames = problem.robots[r].frames;
    for (std::size_t f = 0; f < frames.size(); ++f) events.push_back({frames[f].time, TrajectoryEvent::kFrame, r, f});
  }
  for (std::size_t i = 0; i < problem.sightings.size(); ++i) {
    events.push_back({problem.sightings[i].time, TrajectoryEvent::kSighting, problem.sightings[i].observer, i});
  }
  std::sort(events.begin(), events.end());
  return events;
}

/// @brief Feeds @p event of @p problem to @p smoother, robot k named @p names[k].
/// @return the smoother's add call's status
template <typename Scalar>
Status feedEvent(FixedLagSmoother<Scalar>& smoother, const TrajectoryProblem<Scalar>& problem, const TrajectoryEvent& event,
                 const std::vector<std::string>& names) {
  switch (event.kind) {
    case TrajectoryEvent::kOdometry: return smoother.addOdometry(names[event.robot], problem.robots[event.robot].odometry.increments()[event.index]);
    case TrajectoryEvent::kFrame: return smoother.addFrame(names[event.robot], problem.robots[event.robot].frames[event.index]);
    case TrajectoryEvent::kSighting: break;
  }
  const auto& s = problem.sightings[event.index];
  return smoother.addSighting(names[s.observer], names[s.target], s.time, s.p_robot, s.covariance);
}

}  // namespace comap

#ifdef COMAP_MAP_INSTANCE
namespace comap {
COMAP_MAP_INSTANCE class FixedLagSmoother<float>;
COMAP_MAP_INSTANCE class FixedLagSmoother<double>;
COMAP_MAP_INSTANCE std::vector<TrajectoryEvent> trajectoryEvents(const TrajectoryProblem<float>&);
COMAP_MAP_INSTANCE std::vector<TrajectoryEvent> trajectoryEvents(const TrajectoryProblem<double>&);
}  // namespace comap
#endif
