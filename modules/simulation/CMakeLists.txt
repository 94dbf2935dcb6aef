# locus::simulation — deterministic synthetic underground runs with exact ground truth: procedural
# worlds (tunnel, cave, urban) ray-cast analytically, VLP-16 lidars that move during the sweep,
# IMU and odometry with noise, Husky / Spot robot models.
locus_add_module(NAME simulation
  SOURCES src/Random.cpp src/SmoothSteps.cpp src/CentreLine.cpp src/WorldParams.cpp
          src/TubeWorld.cpp src/Tunnel.cpp src/Cave.cpp src/UrbanWorld.cpp src/RobotMotion.cpp
          src/Vlp16.cpp src/LidarSimulator.cpp src/ImuSimulator.cpp src/OdometrySimulator.cpp
          src/RobotModel.cpp src/Simulator.cpp
  DEPENDS locus::common mrpt::obs mrpt::maps mrpt::poses)
