# Estimators, robot-agnostic: discrete contexts (HMM filtering, smoothing and Viterbi in log
# space, label matching) and linear parameters (square-root information least squares and RLS,
# the regressor from reference models, identifiability by SVD), physically consistent inertia
# (log-Cholesky parameterisation, an extended Kalman filter on it) and continuous contexts (a
# random-walk Kalman filter and its RTS smoother) and the parametric inverse-dynamics model's
# data side (alignment of conditions by k-d tree, eigen-models by SVD).
adb_add_library(estimate
  SOURCES hmm.cc labels.cc least_squares.cc reference_regressor.cc identifiability.cc kalman.cc
          inertia_param.cc consistent_estimator.cc pidm.cc
  DEPS adb::common Eigen3::Eigen)
target_link_libraries(adb_estimate PRIVATE nanoflann::nanoflann)
