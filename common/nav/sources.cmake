# Sources of common/nav.
list(APPEND RECKON_MODULE_SOURCES
  nav/gait_zero_velocity_detector.cpp
  nav/gyro_bias_from_rests.cpp
  nav/gyro_bias_prior.cpp
  nav/mag_aid_gate.cpp
  nav/mag_disturbance_check.cpp
  nav/navigator.cpp
  nav/pipelines.cpp
  nav/rest_batch_mean_variance.cpp
  nav/thesis_navigator.cpp
  nav/zero_velocity_detector.cpp
)
