// Tests for learn/lwpr.cc.

#include "learn/lwpr.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <new>
#include <numeric>
#include <thread>
#include <vector>

#include "common/config_error.h"
#include "common/rng.h"
#include "learn/alloc_counter.h"
#include "learn/lwpr_internal.h"
#include "learn/synthetic.h"

namespace adb::learn {
namespace {

// problem sizes: the same in every build (the sanitizer build runs the suite in about 30 s)
constexpr int kCrossSeeds = 10;
constexpr long kArmSamples = 6000;

// trains `epochs` passes over `d` in a seeded shuffled order
void Train(const LwprConfig& cfg, LwprModel* model, const Dataset& d, int epochs,
           std::uint64_t seed) {
  LwprWorkspace ws(*model);
  std::vector<long> order(static_cast<std::size_t>(d.size()));
  std::iota(order.begin(), order.end(), 0L);
  Rng rng(seed, "order");
  for (int e = 0; e < epochs; ++e) {
    std::shuffle(order.begin(), order.end(), rng.engine());
    for (long i : order) Update(cfg, model, &ws, d.x.col(i), d.y.col(i));
  }
}

// nMSE per output: MSE over the variance of the targets
Eigen::VectorXd Nmse(const LwprModel& model, const Dataset& d) {
  LwprWorkspace ws(model);
  Eigen::VectorXd yp(model.n_out());
  Eigen::VectorXd se = Eigen::VectorXd::Zero(model.n_out());
  for (long i = 0; i < d.size(); ++i) {
    Predict(model, &ws, d.x.col(i), yp);
    se += (yp - d.y.col(i)).cwiseAbs2();
  }
  const Eigen::VectorXd mean = d.y.rowwise().mean();
  const Eigen::VectorXd var = (d.y.colwise() - mean).cwiseAbs2().rowwise().mean();
  return (se / static_cast<double>(d.size())).cwiseQuotient(var);
}

// all predictions over `d`, one column per sample
Eigen::MatrixXd PredictAll(const LwprModel& model, const Dataset& d) {
  LwprWorkspace ws(model);
  Eigen::MatrixXd out(model.n_out(), d.size());
  for (long i = 0; i < d.size(); ++i) {
    Eigen::VectorXd yp(model.n_out());
    Predict(model, &ws, d.x.col(i), yp);
    out.col(i) = yp;
  }
  return out;
}

bool BitIdentical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// the cross settings: init_D = 25 I, init_alpha = 250, w_gen = 0.2, full D, meta
LwprConfig CrossConfig() {
  LwprConfig c = DefaultLwprConfig(2, 1);
  c.init_D = 25.0 * Eigen::MatrixXd::Identity(2, 2);
  c.init_alpha = Eigen::MatrixXd::Constant(2, 2, 250.0);
  c.w_gen = 0.2;
  c.diag_only = false;
  c.meta = true;
  c.meta_rate = 250.0;
  ValidateLwprConfig(c);
  return c;
}

// a trained cross model (20 epochs of 500 noisy points)
LwprModel TrainedCross(const LwprConfig& cfg, std::uint64_t seed) {
  LwprModel model(cfg);
  Train(cfg, &model, MakeCrossData(500, 0.1, seed), 20, seed);
  return model;
}

// the 21-input, 7-output problem with normalised inputs and diagonal D
LwprConfig ArmConfig(const Dataset& d) {
  LwprConfig c = DefaultLwprConfig(21, 7);
  c.init_D = 0.05 * Eigen::MatrixXd::Identity(21, 21);
  const Eigen::VectorXd mean = d.x.rowwise().mean();
  c.norm_in = (d.x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  const Eigen::VectorXd ymean = d.y.rowwise().mean();
  c.norm_out = (d.y.colwise() - ymean).cwiseAbs2().rowwise().mean().cwiseSqrt();
  ValidateLwprConfig(c);
  return c;
}

TEST(LwprTest, FitsSine) {
  LwprConfig cfg = DefaultLwprConfig(1, 1);
  cfg.init_D(0, 0) = 20.0;
  LwprModel model(cfg);
  Dataset d{Eigen::MatrixXd(1, 400), Eigen::MatrixXd(1, 400)};
  Rng rng(3, "sin");
  for (long i = 0; i < d.size(); ++i) {
    d.x(0, i) = rng.Uniform(-3.0, 3.0);
    d.y(0, i) = std::sin(d.x(0, i)) + 0.05 * rng.Gaussian();
  }
  Train(cfg, &model, d, 20, 1);
  Dataset test{Eigen::MatrixXd(1, 201), Eigen::MatrixXd(1, 201)};
  for (long i = 0; i < test.size(); ++i) {
    test.x(0, i) = -2.9 + 5.8 * static_cast<double>(i) / 200.0;
    test.y(0, i) = std::sin(test.x(0, i));
  }
  const double nmse = Nmse(model, test)(0);
  std::printf("sin: nMSE %.5f with %d fields\n", nmse, model.n_rf(0));
  EXPECT_LT(nmse, 0.01);
}

TEST(LwprTest, FitsCrossLikeTheReference) {
  const LwprConfig cfg = CrossConfig();
  const Dataset grid = MakeCrossGrid();
  double sum = 0.0;
  for (int seed = 1; seed <= kCrossSeeds; ++seed) {
    const LwprModel model = TrainedCross(cfg, static_cast<std::uint64_t>(seed));
    const double nmse = Nmse(model, grid)(0);
    std::printf("cross seed %d: nMSE %.4f with %d fields\n", seed, nmse, model.n_rf(0));
    EXPECT_LE(nmse, 0.06) << "seed " << seed;
    EXPECT_GE(model.n_rf(0), 10);
    sum += nmse;
  }
  const double mean = sum / kCrossSeeds;
  std::printf("cross: mean nMSE %.4f over %d seeds\n", mean, kCrossSeeds);
  EXPECT_LE(mean, 0.05);
}

TEST(LwprTest, ConfidenceBoundsCoverHeldOutNoisyTargets) {
  const LwprConfig cfg = CrossConfig();
  const LwprModel model = TrainedCross(cfg, 4);
  const Dataset held_out = MakeCrossData(2000, 0.1, 99);
  LwprWorkspace ws(model);
  Eigen::VectorXd yp(1), conf(1);
  long inside = 0;
  for (long i = 0; i < held_out.size(); ++i) {
    Predict(model, &ws, held_out.x.col(i), yp, conf);
    ASSERT_TRUE(std::isfinite(conf(0)) && conf(0) > 0.0) << "at sample " << i;
    if (std::abs(held_out.y(0, i) - yp(0)) <= 2.0 * conf(0)) ++inside;
  }
  const double share = static_cast<double>(inside) / static_cast<double>(held_out.size());
  std::printf("confidence: %.1f %% of held-out targets within 2 sigma\n", 100.0 * share);
  EXPECT_GE(share, 0.85);
  EXPECT_LE(share, 0.99);
}

TEST(LwprTest, ConfidenceIsInfiniteWhereNoFieldIsActive) {
  const LwprModel model = TrainedCross(CrossConfig(), 5);
  LwprWorkspace ws(model);
  Eigen::VectorXd yp(1), conf(1);
  Predict(model, &ws, Eigen::Vector2d(30.0, 30.0), yp, conf);
  EXPECT_EQ(yp(0), 0.0);
  EXPECT_TRUE(std::isinf(conf(0)));
}

TEST(LwprTest, SaveLoadRoundTripIsBitIdentical) {
  const LwprConfig cfg = CrossConfig();
  LwprModel model = TrainedCross(cfg, 6);
  const auto path = std::filesystem::temp_directory_path() / "adb_lwpr_roundtrip.json";
  SaveLwprModel(model, path);
  LwprModel loaded = LoadLwprModel(path);
  std::filesystem::remove(path);
  EXPECT_EQ(LwprModelToJson(loaded).dump(), LwprModelToJson(model).dump());
  const Dataset grid = MakeCrossGrid();
  EXPECT_TRUE(BitIdentical(PredictAll(loaded, grid), PredictAll(model, grid)));
  // both continue learning identically
  const Dataset more = MakeCrossData(300, 0.1, 60);
  Train(cfg, &model, more, 1, 7);
  Train(cfg, &loaded, more, 1, 7);
  EXPECT_TRUE(BitIdentical(PredictAll(loaded, grid), PredictAll(model, grid)));
}

TEST(LwprTest, SaveLoadRoundTripOfDiagonalMultiOutputModel) {
  const Dataset d = MakeArm21Data(800, 0.05, 3);
  const LwprConfig cfg = ArmConfig(d);
  LwprModel model(cfg);
  Train(cfg, &model, d, 1, 3);
  const LwprModel loaded = LwprModelFromJson(nlohmann::json::parse(LwprModelToJson(model).dump()));
  EXPECT_TRUE(BitIdentical(PredictAll(loaded, d), PredictAll(model, d)));
}

TEST(LwprTest, LoadRejectsAnotherFormatVersion) {
  nlohmann::json j = LwprModelToJson(LwprModel(CrossConfig()));
  j["format_version"] = kLwprFormatVersion + 1;
  EXPECT_THROW(LwprModelFromJson(j), ConfigError);
  j = LwprModelToJson(TrainedCross(CrossConfig(), 1));
  nlohmann::json wrong_type = j;
  wrong_type["outputs"][0]["n_pruned"] = "many";
  EXPECT_THROW(LwprModelFromJson(wrong_type), ConfigError);
  j["outputs"][0]["fields"][0]["U"] = nlohmann::json::array({1.0});
  try {
    LwprModelFromJson(j, "m.json");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("outputs[0].fields[0].U"), std::string::npos) << e.what();
  }
}

TEST(LwprTest, SameSeedSameModel) {
  const LwprConfig cfg = CrossConfig();
  EXPECT_EQ(LwprModelToJson(TrainedCross(cfg, 8)).dump(),
            LwprModelToJson(TrainedCross(cfg, 8)).dump());
  EXPECT_NE(LwprModelToJson(TrainedCross(cfg, 8)).dump(),
            LwprModelToJson(TrainedCross(cfg, 9)).dump());
}

TEST(LwprTest, NonFiniteSamplesAreRejectedAndLeaveTheModelUnchanged) {
  LwprConfig cfg = CrossConfig();
  LwprModel model = TrainedCross(cfg, 10);
  LwprWorkspace ws(model);
  const std::string before = LwprModelToJson(model).dump();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(
      Update(cfg, &model, &ws, Eigen::Vector2d(0.1, nan), Eigen::VectorXd::Constant(1, 0.5)),
      std::invalid_argument);
  EXPECT_THROW(
      Update(cfg, &model, &ws, Eigen::Vector2d(0.1, 0.2), Eigen::VectorXd::Constant(1, nan)),
      std::invalid_argument);
  EXPECT_THROW(
      Update(cfg, &model, &ws, Eigen::Vector2d(inf, 0.2), Eigen::VectorXd::Constant(1, 0.5)),
      std::invalid_argument);
  EXPECT_EQ(LwprModelToJson(model).dump(), before);
  // skip mode counts instead
  cfg.nonfinite = LwprNonFinite::kSkip;
  EXPECT_FALSE(
      Update(cfg, &model, &ws, Eigen::Vector2d(0.1, 0.2), Eigen::VectorXd::Constant(1, nan)));
  EXPECT_FALSE(
      Update(cfg, &model, &ws, Eigen::Vector2d(nan, nan), Eigen::VectorXd::Constant(1, 0.5)));
  EXPECT_EQ(model.n_rejected, 2);
  model.n_rejected = 0;
  EXPECT_EQ(LwprModelToJson(model).dump(), before);
  // a non-finite query predicts 0 with an infinite bound
  Eigen::VectorXd yq(1), cq(1);
  Predict(model, &ws, Eigen::Vector2d(nan, 0.1), yq, cq);
  EXPECT_EQ(yq(0), 0.0);
  EXPECT_TRUE(std::isinf(cq(0)));
  // and it keeps learning and predicting finite values everywhere
  Train(cfg, &model, MakeCrossData(500, 0.1, 11), 2, 11);
  const Eigen::MatrixXd yp = PredictAll(model, MakeCrossGrid());
  EXPECT_TRUE(yp.allFinite());
  for (const LwprSubModel& sub : model.sub) {
    for (double c : sub.centre) EXPECT_TRUE(std::isfinite(c));
  }
}

// fields of a 1-D model: centre and D (the blocked arrays are in field order for one input)
double Centre(const LwprModel& m, int k) { return m.sub[0].centre[static_cast<std::size_t>(k)]; }
double MetricD(const LwprModel& m, int k) { return m.sub[0].metric[static_cast<std::size_t>(k)]; }

TEST(LwprTest, PruningRemovesTheNarrowerOfTwoOverlappingFields) {
  // a narrow field at 0, then a wide one at 0.3, then a sample where both exceed w_prune
  LwprConfig narrow = DefaultLwprConfig(1, 1);
  narrow.init_D(0, 0) = 400.0;
  narrow.update_D = false;
  narrow.w_gen = 0.1;
  narrow.w_prune = 0.5;
  LwprConfig wide = narrow;
  wide.init_D(0, 0) = 1.0;
  LwprModel model(narrow);
  LwprWorkspace ws(model);
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 1.0);
  Update(narrow, &model, &ws, Eigen::VectorXd::Constant(1, 0.0), y);
  Update(wide, &model, &ws, Eigen::VectorXd::Constant(1, 0.3), y);
  ASSERT_EQ(model.n_rf(0), 2);
  EXPECT_EQ(MetricD(model, 0), 400.0);
  EXPECT_EQ(MetricD(model, 1), 1.0);
  Update(narrow, &model, &ws, Eigen::VectorXd::Constant(1, 0.02), y);
  ASSERT_EQ(model.n_rf(0), 1);
  EXPECT_EQ(model.sub[0].n_pruned, 1);
  EXPECT_EQ(Centre(model, 0), 0.3);  // the wide field stays
  EXPECT_EQ(MetricD(model, 0), 1.0);
}

TEST(LwprTest, PruningRemovesTheNarrowerFieldWhicheverCameFirst) {
  // a wide field at 0, then (with a high w_gen) a narrow one at 0.2, then prune
  LwprConfig wide = DefaultLwprConfig(1, 1);
  wide.init_D(0, 0) = 1.0;
  wide.update_D = false;
  wide.w_gen = 0.99;
  wide.w_prune = 0.995;
  LwprConfig narrow = wide;
  narrow.init_D(0, 0) = 400.0;
  LwprModel model(wide);
  LwprWorkspace ws(model);
  const Eigen::VectorXd y = Eigen::VectorXd::Constant(1, 1.0);
  Update(wide, &model, &ws, Eigen::VectorXd::Constant(1, 0.0), y);
  Update(narrow, &model, &ws, Eigen::VectorXd::Constant(1, 0.2), y);  // w = 0.98 <= w_gen
  ASSERT_EQ(model.n_rf(0), 2);
  narrow.w_gen = 0.1;
  narrow.w_prune = 0.5;
  Update(narrow, &model, &ws, Eigen::VectorXd::Constant(1, 0.2), y);
  ASSERT_EQ(model.n_rf(0), 1);
  EXPECT_EQ(Centre(model, 0), 0.0);
  EXPECT_EQ(MetricD(model, 0), 1.0);
}

TEST(LwprTest, DefaultWPruneNeverPrunesButALowerOneDoes) {
  LwprConfig cfg = CrossConfig();
  const LwprModel plain = TrainedCross(cfg, 12);
  EXPECT_EQ(plain.sub[0].n_pruned, 0);
  cfg.w_prune = 0.5;
  const LwprModel pruned = TrainedCross(cfg, 12);
  std::printf("pruning: %d fields with w_prune = 1, %d with 0.5 (%ld pruned)\n", plain.n_rf(0),
              pruned.n_rf(0), pruned.sub[0].n_pruned);
  EXPECT_GT(pruned.sub[0].n_pruned, 0);
  EXPECT_LT(Nmse(pruned, MakeCrossGrid())(0), 0.1);
}

TEST(LwprTest, MaxFieldsCapsTheModel) {
  LwprConfig cfg = CrossConfig();
  cfg.max_fields = 6;
  const LwprModel model = TrainedCross(cfg, 13);
  EXPECT_EQ(model.n_rf(0), 6);
  EXPECT_GT(model.sub[0].n_capped, 0);
  EXPECT_TRUE(PredictAll(model, MakeCrossGrid()).allFinite());
}

TEST(LwprTest, ScanBoundDoesNotChangeTheModel) {
  // full D (cross) and diagonal D (21 inputs, 7 outputs): bit-identical with and without
  LwprConfig cfg = CrossConfig();
  const std::string fast = LwprModelToJson(TrainedCross(cfg, 14)).dump();
  cfg.scan_bound = false;
  LwprModel slow = TrainedCross(cfg, 14);
  slow.config.scan_bound = true;  // the only difference in the file
  EXPECT_EQ(LwprModelToJson(slow).dump(), fast);

  const Dataset d = MakeArm21Data(kArmSamples / 3, 0.05, 5);
  LwprConfig arm = ArmConfig(d);
  LwprModel a(arm);
  Train(arm, &a, d, 1, 5);
  arm.scan_bound = false;
  LwprModel b(arm);
  Train(arm, &b, d, 1, 5);
  b.config.scan_bound = true;
  EXPECT_EQ(LwprModelToJson(a).dump(), LwprModelToJson(b).dump());
}

TEST(LwprTest, ScanBoundDoesNotChangeFullDOrGenericSizeModels) {
  // full D at 9 inputs (a compile-time size), and 4 inputs (the generic loop), diag and full
  const Dataset arm9 = MakeArmLikeData(3, kArmSamples / 4, 0.05, 7);
  const Dataset arm4{arm9.x.topRows(4), arm9.y.topRows(2)};
  for (const Dataset* d : {&arm9, &arm4}) {
    for (bool diag : {true, false}) {
      LwprConfig cfg =
          DefaultLwprConfig(static_cast<int>(d->x.rows()), static_cast<int>(d->y.rows()));
      const Eigen::VectorXd mean = d->x.rowwise().mean();
      cfg.norm_in = (d->x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
      cfg.init_D = 2.0 * Eigen::MatrixXd::Identity(cfg.n_in, cfg.n_in);
      cfg.diag_only = diag;
      cfg.meta = !diag;
      LwprModel a(cfg);
      Train(cfg, &a, *d, 1, 7);
      cfg.scan_bound = false;
      LwprModel b(cfg);
      Train(cfg, &b, *d, 1, 7);
      b.config.scan_bound = true;
      EXPECT_EQ(LwprModelToJson(a).dump(), LwprModelToJson(b).dump())
          << "n_in " << cfg.n_in << " diag " << diag;
      EXPECT_TRUE(PredictAll(a, *d).allFinite());
      EXPECT_GT(a.n_rf(0), 1);
    }
  }
}

// the data of the specialisation test for `n_in` inputs: sin (1), cross (2), the arm-like
// problem (3, 9 and 21 inputs; at most two outputs)
Dataset SpecialisationData(int n_in, long n, std::uint64_t seed) {
  if (n_in == 1) {
    Dataset d{Eigen::MatrixXd(1, n), Eigen::MatrixXd(1, n)};
    Rng rng(seed, "sin");
    for (long i = 0; i < n; ++i) {
      d.x(0, i) = rng.Uniform(-3.0, 3.0);
      d.y(0, i) = std::sin(d.x(0, i)) + 0.05 * rng.Gaussian();
    }
    return d;
  }
  if (n_in == 2) return MakeCrossData(n, 0.1, seed);
  const Dataset d = MakeArmLikeData(n_in / 3, n, 0.05, seed);
  return Dataset{d.x, d.y.topRows(std::min<Eigen::Index>(2, d.y.rows()))};
}

TEST(LwprTest, SpecialisedCodePathsGiveTheGenericModel) {
  // every compile-time input dimension x diagonal and full D x initial projection counts 1-3
  // (fields grow more with the high add_threshold), with meta learning for full D: the
  // specialised Update and Predict give the generic code's model and predictions bit for bit
  for (int n_in : {1, 2, 3, 9, 21}) {
    const long n_samples = n_in == 21 ? 500 : n_in == 9 ? 800 : 1500;
    const Dataset d = SpecialisationData(n_in, n_samples, static_cast<std::uint64_t>(30 + n_in));
    for (bool diag : {true, false}) {
      for (int n_reg = 1; n_reg <= std::min(3, n_in); ++n_reg) {
        LwprConfig cfg = DefaultLwprConfig(n_in, static_cast<int>(d.y.rows()));
        const Eigen::VectorXd mean = d.x.rowwise().mean();
        cfg.norm_in = (d.x.colwise() - mean).cwiseAbs2().rowwise().mean().cwiseSqrt();
        cfg.init_D = (n_in <= 2 ? 25.0 : 2.0) * Eigen::MatrixXd::Identity(n_in, n_in);
        cfg.diag_only = diag;
        cfg.meta = !diag;
        cfg.n_reg = n_reg;
        cfg.add_threshold = 0.9;
        ValidateLwprConfig(cfg);
        LwprModel special(cfg), generic(cfg);
        LwprWorkspace ws_s(special), ws_g(generic);
        for (long i = 0; i < d.size(); ++i) {
          Update(cfg, &special, &ws_s, d.x.col(i), d.y.col(i));
          internal::UpdateGeneric(cfg, &generic, &ws_g, d.x.col(i), d.y.col(i));
        }
        const std::string what = "n_in " + std::to_string(n_in) + " diag " + std::to_string(diag) +
                                 " n_reg " + std::to_string(n_reg);
        // (compared as strings without printing them: a model is large)
        EXPECT_TRUE(LwprModelToJson(special).dump() == LwprModelToJson(generic).dump()) << what;
        // the models learned something with several fields of the intended projection counts
        int max_reg = 0;
        for (const LwprField& f : special.sub[0].rfs) max_reg = std::max(max_reg, f.n_reg);
        std::printf("specialised = generic: %s: %d fields, up to %d projections\n", what.c_str(),
                    special.n_rf(0), max_reg);
        EXPECT_GT(special.n_rf(0), 1) << what;
        EXPECT_GE(max_reg, n_reg) << what;
        Eigen::MatrixXd ys(d.y.rows(), d.size()), yg(d.y.rows(), d.size());
        Eigen::MatrixXd cs(d.y.rows(), d.size()), cg(d.y.rows(), d.size());
        Eigen::VectorXd y(d.y.rows()), c(d.y.rows());
        for (long i = 0; i < d.size(); ++i) {
          Predict(special, &ws_s, d.x.col(i), y, c);
          ys.col(i) = y;
          cs.col(i) = c;
          internal::PredictGeneric(special, &ws_g, d.x.col(i), y, c);
          yg.col(i) = y;
          cg.col(i) = c;
        }
        EXPECT_TRUE(BitIdentical(ys, yg)) << what;
        EXPECT_TRUE(BitIdentical(cs, cg)) << what;
        EXPECT_TRUE(ys.allFinite()) << what;
      }
    }
  }
}

TEST(LwprTest, FitsSineWithTheBiSquareKernel) {
  LwprConfig cfg = DefaultLwprConfig(1, 1);
  cfg.init_D(0, 0) = 20.0;
  cfg.kernel = LwprKernel::kBiSquare;
  cfg.w_cutoff = 0.001;
  LwprModel model(cfg);
  Dataset d{Eigen::MatrixXd(1, 400), Eigen::MatrixXd(1, 400)};
  Rng rng(4, "sin");
  for (long i = 0; i < d.size(); ++i) {
    d.x(0, i) = rng.Uniform(-3.0, 3.0);
    d.y(0, i) = std::sin(d.x(0, i)) + 0.05 * rng.Gaussian();
  }
  Train(cfg, &model, d, 20, 2);
  Dataset test{Eigen::MatrixXd(1, 201), Eigen::MatrixXd(1, 201)};
  for (long i = 0; i < test.size(); ++i) {
    test.x(0, i) = -2.9 + 5.8 * static_cast<double>(i) / 200.0;
    test.y(0, i) = std::sin(test.x(0, i));
  }
  const double nmse = Nmse(model, test)(0);
  std::printf("sin (BiSquare): nMSE %.5f with %d fields\n", nmse, model.n_rf(0));
  EXPECT_LT(nmse, 0.01);
}

TEST(LwprTest, LearnsTheArmLikeProblem) {
  const Dataset train = MakeArm21Data(kArmSamples, 0.05, 21);
  const Dataset test = MakeArm21Data(1000, 0.0, 22);
  const LwprConfig cfg = ArmConfig(train);
  LwprModel model(cfg);
  Train(cfg, &model, train, 2, 21);
  const Eigen::VectorXd nmse = Nmse(model, test);
  std::printf("arm21: nMSE");
  for (int o = 0; o < 7; ++o) std::printf(" %.4f", nmse(o));
  std::printf("; fields");
  for (int o = 0; o < 7; ++o) std::printf(" %d", model.n_rf(o));
  std::printf("\n");
  EXPECT_LT(nmse.maxCoeff(), 0.05);
}

TEST(LwprTest, PredictsFromTwoThreadsAtOnce) {
  const LwprModel model = TrainedCross(CrossConfig(), 15);
  const Dataset grid = MakeCrossGrid();
  const Eigen::MatrixXd expected = PredictAll(model, grid);
  Eigen::MatrixXd got[2] = {Eigen::MatrixXd(1, grid.size()), Eigen::MatrixXd(1, grid.size())};
  const auto worker = [&](int t) {
    LwprWorkspace ws(model);
    Eigen::VectorXd yp(1), conf(1);
    for (int rep = 0; rep < 5; ++rep) {
      for (long i = 0; i < grid.size(); ++i) {
        Predict(model, &ws, grid.x.col(i), yp, conf);
        got[t](0, i) = yp(0);
      }
    }
  };
  std::thread a(worker, 0), b(worker, 1);
  a.join();
  b.join();
  EXPECT_TRUE(BitIdentical(got[0], expected));
  EXPECT_TRUE(BitIdentical(got[1], expected));
}

TEST(LwprTest, UpdateAndPredictDoNotAllocateOnceFieldsExist) {
  const LwprConfig cfg = CrossConfig();
  LwprModel model = TrainedCross(cfg, 16);
  // a data seed under which no field or projection is added (common/rng.h's draws)
  const Dataset d = MakeCrossData(500, 0.1, 58);
  const auto structure = [](const LwprModel& m) {
    long n = 0;
    for (const LwprField& f : m.sub[0].rfs) n += 1000 * f.n_reg + 1;
    return n;
  };
  const long before = structure(model);
  LwprWorkspace ws(model);
  Eigen::VectorXd yp(1), conf(1);
  test::StartCountingAllocations();
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (long i = 0; i < d.size(); ++i) {
    Update(cfg, &model, &ws, d.x.col(i), d.y.col(i));
    Predict(model, &ws, d.x.col(i), yp, conf);
  }
#ifdef ADB_CHECK_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  const long allocations = test::StopCountingAllocations();
  ASSERT_EQ(structure(model), before) << "a field or projection was added: pick another seed";
  if (test::AllocationsAreCounted()) {
    EXPECT_EQ(allocations, 0);
  }
}

TEST(LwprTest, RejectsMismatchedSizesAndStructure) {
  LwprConfig cfg = CrossConfig();
  LwprModel model(cfg);
  LwprWorkspace ws(model);
  EXPECT_THROW(Update(cfg, &model, &ws, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1)),
               std::exception);
  Eigen::VectorXd y(2);
  EXPECT_THROW(Predict(model, &ws, Eigen::Vector2d(0, 0), y), std::exception);
  cfg.diag_only = true;
  cfg.init_D = 25.0 * Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(Update(cfg, &model, &ws, Eigen::Vector2d(0, 0), Eigen::VectorXd::Zero(1)),
               std::exception);
}

}  // namespace
}  // namespace adb::learn
