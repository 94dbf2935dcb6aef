locus_add_test(NAME test_simulation
  SOURCES test_geometry.cpp test_motion.cpp test_lidar.cpp test_simulator.cpp
          test_rotating_from_velodyne.cpp
  DEPENDS locus::simulation locus::io locus::preprocess locus::eval locus::viz)
# The end-to-end tests run the app binary: build it first.
add_dependencies(test_simulation locus-simulate locus-odometry)
