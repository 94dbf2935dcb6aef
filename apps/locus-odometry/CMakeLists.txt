# locus-odometry: batch LOCUS 2.0 odometry over a rawlog -> TUM trajectory, per-scan stats, map.
locus_add_app(NAME locus-odometry SOURCES main.cpp RunOutputs.cpp InputSelection.cpp
  DEPENDS locus::odometry locus::io locus::viz mrpt::tclap)
