# locus::odometry — the LOCUS 2.0 pipeline as one class a robot program links (LidarOdometry), a thin
# sequence of stages: ScanAssembler (preprocess) -> MotionPrior -> ScanMatcher (scan-to-scan, scan-to-submap,
# recovery, degeneracy) -> KeyframeMap (keyframes, sliding map).
# OdometryParamsYaml.cpp is the only place that reads YAML (validated at the edge).
locus_add_module(NAME odometry
  SOURCES src/LidarOdometry.cpp src/OdometryParamsYaml.cpp src/MotionModel.cpp src/SensorPriors.cpp
          src/MotionPrior.cpp src/ScanMatcher.cpp src/KeyframeMap.cpp src/PosePdf.cpp
  DEPENDS locus::common locus::preprocess locus::registration locus::maps mrpt::obs mrpt::poses)
