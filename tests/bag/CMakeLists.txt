# bag2rawlog / nebula_gt2tum: unit tests, end-to-end conversion of real ROS1 bags written by
# write_test_bags.py (Debian python3-rosbag; skipped without it, FAILS when CI=true), bad input.
if(NOT TARGET bag2rawlog)
  # The tools were not built (ROS1 bag packages missing): say so in CTest, and fail in CI, where
  # scripts/install_deps.sh must have installed them.
  add_test(NAME BagToolsBuilt COMMAND sh -c
    "if [ \"$CI\" = true ]; then echo 'bag2rawlog was not built in CI'; exit 1; fi; echo 'bag2rawlog disabled: skipped'")
  return()
endif()
locus_add_test(NAME test_bag
  SOURCES test_bag_units.cpp test_bag2rawlog.cpp test_bag_errors.cpp test_gt2tum.cpp
          test_bag_real.cpp
  DEPENDS bag2rawlog_core locus::io)
add_dependencies(test_bag bag2rawlog nebula_gt2tum)
