# Libraries, one purpose each (see README.md "Layout").
add_subdirectory(common)        # point cloud type, errors, TUM trajectories, YAML validation helpers
add_subdirectory(io)            # scan file readers (KITTI .bin, PCD, PLY) and rawlog streaming
add_subdirectory(eval)          # trajectory association, alignment, APE / relative error
add_subdirectory(preprocess)    # observation processors: range filter, adaptive voxel grid, normals
add_subdirectory(registration)  # GICP-from-normals / classic GICP / point-to-plane on Ceres
add_subdirectory(maps)          # sliding-window local maps
add_subdirectory(odometry)      # LOCUS 2.0 pipeline: LidarOdometry, parameters
add_subdirectory(simulation)    # synthetic SubT runs: procedural worlds, moving VLP-16s, IMU, odometry
add_subdirectory(viz)           # off-screen map snapshots, plots (PNG) and run reports
add_subdirectory(interop)       # MRPT-facing API: CICP-like registration of CPointsMaps, map views
