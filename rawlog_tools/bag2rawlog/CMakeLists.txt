# bag2rawlog: ROS1 bags -> MRPT rawlog (PointCloud2, VelodyneScan, Imu, Odometry, tf_static
# extrinsics) without a ROS installation: only Debian's rosbag_storage and message headers
# (scripts/install_deps.sh installs them). OPTIONAL: skipped when they are not found.
# The ROS CMake configs run Python scripts (ament_package) through Python3::Interpreter: use the
# Debian interpreter that has them even when another python3 comes first on PATH (pyenv, venv).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # this directory only
endif()
find_package(rosbag_storage QUIET)
find_package(roscpp_serialization QUIET)
find_package(rostime QUIET)
find_path(LOCUS_ROS_MSGS_INCLUDE_DIR
  NAMES sensor_msgs/PointCloud2.h
  PATHS /usr/include)
set(_missing "")
foreach(_p rosbag_storage roscpp_serialization rostime)
  if(NOT ${_p}_FOUND)
    list(APPEND _missing ${_p})
  endif()
endforeach()
foreach(_h sensor_msgs/PointCloud2.h sensor_msgs/Imu.h nav_msgs/Odometry.h tf2_msgs/TFMessage.h
           geometry_msgs/PoseStamped.h geometry_msgs/PoseWithCovarianceStamped.h)
  if(NOT LOCUS_ROS_MSGS_INCLUDE_DIR OR NOT EXISTS ${LOCUS_ROS_MSGS_INCLUDE_DIR}/${_h})
    list(APPEND _missing ${_h})
  endif()
endforeach()
if(_missing)
  message(STATUS "bag2rawlog: SKIPPED (not found: ${_missing}; "
                 "scripts/install_deps.sh installs them)")
  return()
endif()
message(STATUS "bag2rawlog: enabled (rosbag_storage ${rosbag_storage_VERSION})")

if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)
endif()

# The conversion library (also used by nebula_gt2tum and tests/bag).
add_library(bag2rawlog_core STATIC BagConfig.cpp FrameTree.cpp RosConversions.cpp BagConverter.cpp)
target_include_directories(bag2rawlog_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(bag2rawlog_core SYSTEM PUBLIC
  ${rosbag_storage_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS} ${rostime_INCLUDE_DIRS}
  ${LOCUS_ROS_MSGS_INCLUDE_DIR})
target_link_libraries(bag2rawlog_core
  PUBLIC locus::common locus::io mrpt::obs mrpt::maps mrpt::poses
         ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES} ${rostime_LIBRARIES}
  PRIVATE locus_warnings)

locus_add_app(NAME bag2rawlog SOURCES main.cpp DEPENDS bag2rawlog_core mrpt::tclap)
